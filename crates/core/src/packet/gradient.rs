//! ∇f at a row's hits, a lane of hits at a time: [`Polynomial::eval_with_gradient`] with the
//! hits in the lanes. Every term is the same for every hit, so the power tables are lane
//! vectors and a term is a few lane multiplies; each lane does the scalar version's
//! operations in its order, none fused (they are one function), so the gradients are the
//! same bits.

use super::lanes::{LaneKernel, SimdLevel};
use crate::poly::Polynomial;

/// ∇f at each of `points`, into `out` (of the same length).
pub(crate) struct Gradients<'a> {
    pub f: &'a Polynomial,
    pub points: &'a [[f64; 3]],
    pub out: &'a mut [[f64; 3]],
}

/// [`Gradients`] of a polynomial of degree N − 1: the power tables N rows long and their
/// loops unrolled. Against tables sized for degree 16 with loops to the degree at run time,
/// the shading stage took 10% less for the Barth sextic and 3% less for the Sarti dodecic.
struct GradientsOf<'a, const N: usize>(Gradients<'a>);

impl<const N: usize> LaneKernel for GradientsOf<'_, N> {
    type Output = ();
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        // Twice the f64 lanes (two vector registers per array): each term's exponents and
        // coefficient are read once for twice the hits, and each component's sum runs two
        // independent chains. With one register the Sarti dodecic's frame took 4–5% longer;
        // with four it was within the noise of two.
        gradients::<N, L32>(self.0);
    }
}

/// Runs [`Gradients`] at `level` (the polynomial of degree 1 to 16).
pub(crate) fn gradients_at(level: SimdLevel, k: Gradients<'_>) {
    let n = k.f.degree() as usize + 1;
    dispatch_by_degree!(level, n, N => GradientsOf::<N>(k))
}

#[inline(always)]
fn gradients<const N: usize, const L: usize>(k: Gradients<'_>) {
    for (points, out) in k.points.chunks(L).zip(k.out.chunks_mut(L)) {
        // The hits' coordinates with the lanes inner; a short chunk's spare lanes are 0.
        let mut q = [[0.0f64; L]; 3];
        for (l, p) in points.iter().enumerate() {
            for axis in 0..3 {
                q[axis][l] = p[axis];
            }
        }
        let (_, grad) = k.f.eval_with_gradient_lanes::<L, N, false>(&q, N - 1);
        for (l, o) in out.iter_mut().enumerate() {
            *o = [grad[0][l], grad[1][l], grad[2][l]];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same bits as `eval_with_gradient` at every level, for chunks that fill the lanes
    /// and one that does not.
    #[test]
    fn lane_gradients_are_the_scalar_ones() {
        for name in ["barth_sextic", "sarti_dodecic", "chmutov_octic", "torus"] {
            let scene = crate::gallery::scene(name).expect("gallery scene");
            let f = &scene.polynomial;
            let points: Vec<[f64; 3]> = (0..37)
                .map(|i| {
                    let t = f64::from(i) * 0.173;
                    [t.sin() * 1.3, (1.7 * t).cos() - 0.2, 0.9 * (0.5 * t).sin()]
                })
                .collect();
            for level in SimdLevel::available() {
                let mut out = vec![[f64::NAN; 3]; points.len()];
                gradients_at(
                    level,
                    Gradients {
                        f,
                        points: &points,
                        out: &mut out,
                    },
                );
                for (p, g) in points.iter().zip(&out) {
                    let (_, expected) = f.eval_with_gradient(*p);
                    assert_eq!(
                        g.map(f64::to_bits),
                        expected.map(f64::to_bits),
                        "{name} {level:?} at {p:?}"
                    );
                }
            }
        }
    }
}

//! ∇f at a row's hits, a lane of hits at a time: [`Polynomial::eval_with_gradient`] with the
//! hits in the lanes. Every term is the same for every hit, so the power tables are lane
//! vectors and a term is a few lane multiplies; each lane does the scalar version's
//! operations in its order, none fused, so the gradients are the same bits.

use super::lanes::LaneKernel;
use crate::poly::{MAX_DEGREE, Polynomial};

/// ∇f at each of `points`, into `out` (of the same length).
pub(crate) struct Gradients<'a> {
    pub f: &'a Polynomial,
    pub points: &'a [[f64; 3]],
    pub out: &'a mut [[f64; 3]],
}

impl LaneKernel for Gradients<'_> {
    type Output = ();
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        // Twice the f64 lanes (two vector registers per array): each term's exponents and
        // coefficient are read once for twice the hits, and each component's sum runs two
        // independent chains. With one register the Sarti dodecic's frame took 4–5% longer;
        // with four it was within the noise of two.
        gradients::<L32>(self);
    }
}

const POWERS: usize = MAX_DEGREE as usize + 1;

#[inline(always)]
fn gradients<const L: usize>(k: Gradients<'_>) {
    let degree = k.f.degree().min(MAX_DEGREE) as usize;
    for (points, out) in k.points.chunks(L).zip(k.out.chunks_mut(L)) {
        // x^e, y^e, z^e per lane, as `Powers::new` builds them (e·1 = e exactly for e = 0).
        let mut powers = [[[1.0f64; L]; POWERS]; 3];
        for (axis, table) in powers.iter_mut().enumerate() {
            let mut q = [0.0; L];
            for (l, p) in points.iter().enumerate() {
                q[l] = p[axis];
            }
            for e in 1..=degree {
                for l in 0..L {
                    table[e][l] = table[e - 1][l] * q[l];
                }
            }
        }
        let mut grad = [[0.0f64; L]; 3];
        for t in k.f.terms() {
            let [i, j, e] = t.exponents.map(|x| x as usize);
            let (x, y, z) = (&powers[0], &powers[1], &powers[2]);
            // c · i · x^(i-1) · y^j · z^k, multiplied left to right as the scalar version.
            if i > 0 {
                let ci = t.coefficient * i as f64;
                for l in 0..L {
                    grad[0][l] += ci * x[i - 1][l] * y[j][l] * z[e][l];
                }
            }
            if j > 0 {
                let cj = t.coefficient * j as f64;
                for l in 0..L {
                    grad[1][l] += cj * x[i][l] * y[j - 1][l] * z[e][l];
                }
            }
            if e > 0 {
                let ck = t.coefficient * e as f64;
                for l in 0..L {
                    grad[2][l] += ck * x[i][l] * y[j][l] * z[e - 1][l];
                }
            }
        }
        for (l, o) in out.iter_mut().enumerate() {
            *o = [grad[0][l], grad[1][l], grad[2][l]];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packet::lanes::{SimdLevel, dispatch};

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
                dispatch(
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

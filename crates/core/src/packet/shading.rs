//! Two-sided Blinn-Phong at a row's hits, a lane of hits at a time: [`super::shade_hit`]
//! (the hit's geometry, then [`crate::shade::blinn_phong_on`], then the sRGB code by table)
//! with the hits in f64 lanes. Each lane does the one-hit version's operations in its order,
//! none fused, with selects where that one takes a branch or an `Option`, so a lane's colour,
//! normal and depth are the same bits; the test `lane_shading_is_the_one_hit_shading` checks
//! it at every instruction set. The specular power is [`shade::specular_power`]: for a whole
//! shininess shared by both sides (the default 40) its square-and-multiply runs on all lanes
//! at once; any other shininess takes it lane by lane, `powf` being a libm call per lane.

use super::lanes::LaneKernel;
use crate::camera::Frustum;
use crate::render::ShadedHit;
use crate::shade::{self, LightSource, Material, ResolvedLight};
use crate::vec3::Vec3;

/// The hits of one image row: for hit i, its column, w, the point L(u, v, w) and ∇f there;
/// the shaded hit goes to `out[i]`.
pub(crate) struct ShadeHits<'a> {
    pub frustum: &'a Frustum,
    pub lights: &'a [ResolvedLight],
    /// Front and back, with their linear base colours.
    pub materials: [(&'a Material, [f64; 3]); 2],
    pub v: f64,
    pub columns: &'a [u32],
    pub w: &'a [f64],
    pub points: &'a [[f64; 3]],
    pub gradients: &'a [[f64; 3]],
    pub out: &'a mut [ShadedHit],
}

impl LaneKernel for ShadeHits<'_> {
    type Output = ();
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        // Twice the f64 lanes (two vector registers per array), so that each hit's chains
        // of square roots and divisions overlap another's: the Barth sextic and Kummer
        // quartic frames took 2.5% less, the Sarti dodecic's 1%, the Chmutov octic's 1% more.
        shade_lanes::<L32>(self);
    }
}

/// Three lane arrays, x, y and z.
#[derive(Clone, Copy)]
struct Lanes3<const L: usize>([[f64; L]; 3]);

impl<const L: usize> Lanes3<L> {
    fn splat(v: Vec3) -> Self {
        Lanes3([[v.x; L], [v.y; L], [v.z; L]])
    }

    #[inline(always)]
    fn dot(&self, o: &Self) -> [f64; L] {
        let mut out = [0.0; L];
        for l in 0..L {
            out[l] = self.0[0][l] * o.0[0][l] + self.0[1][l] * o.0[1][l] + self.0[2][l] * o.0[2][l];
        }
        out
    }

    #[inline(always)]
    fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        self.zip(self, |x, _| f(x))
    }

    #[inline(always)]
    fn zip(&self, o: &Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = *self;
        for a in 0..3 {
            for l in 0..L {
                out.0[a][l] = f(self.0[a][l], o.0[a][l]);
            }
        }
        out
    }

    /// `Vec3::try_normalize` per lane: the unit vector, and whether there was one.
    #[inline(always)]
    fn try_normalize(&self) -> (Self, [bool; L]) {
        let squared = self.dot(self);
        let mut out = *self;
        let mut ok = [false; L];
        for l in 0..L {
            let len = squared[l].sqrt();
            ok[l] = len > 0.0 && len.is_finite();
            let inv = 1.0 / len;
            for a in 0..3 {
                out.0[a][l] = self.0[a][l] * inv;
            }
        }
        (out, ok)
    }

    /// `if c { a } else { b }` per lane.
    #[inline(always)]
    fn pick(c: &[bool; L], a: &Self, b: &Self) -> Self {
        let mut out = *b;
        for ax in 0..3 {
            for l in 0..L {
                out.0[ax][l] = if c[l] { a.0[ax][l] } else { b.0[ax][l] };
            }
        }
        out
    }
}

#[inline(always)]
fn shade_lanes<const L: usize>(k: ShadeHits<'_>) {
    let f = k.frustum;
    let s2 = (2.0 * k.v - 1.0) * f.ty;
    let [(front, front_base), (back, back_base)] = k.materials;
    let shared_power = shade::whole_shininess(front.shininess)
        .filter(|_| front.shininess.to_bits() == back.shininess.to_bits());
    let hits = k.columns.len();
    let mut start = 0;
    while start < hits {
        let count = L.min(hits - start);
        // Padding lanes repeat the first hit of the chunk.
        let at = |l: usize| start + if l < count { l } else { 0 };
        let mut d = Lanes3([[0.0; L]; 3]);
        let mut point = d;
        let mut grad = d;
        let mut w = [0.0; L];
        let mut u = [0.0; L];
        for l in 0..L {
            u[l] = f.u_of_column(k.columns[at(l)]);
        }
        // `Frustum::direction` (fwd + right s1 + up s2, added left to right) with the lanes
        // inner, so that it is vector operations.
        for l in 0..L {
            let s1 = (2.0 * u[l] - 1.0) * f.tx;
            d.0[0][l] = f.fwd.x + f.right.x * s1 + f.up.x * s2;
            d.0[1][l] = f.fwd.y + f.right.y * s1 + f.up.y * s2;
            d.0[2][l] = f.fwd.z + f.right.z * s1 + f.up.z * s2;
        }
        for l in 0..L {
            let i = at(l);
            for a in 0..3 {
                point.0[a][l] = k.points[i][a];
                grad.0[a][l] = k.gradients[i][a];
            }
            w[l] = k.w[i];
        }
        // `hit_geometry_from_gradient`.
        let minus_d = d.map(|x| -x);
        let (to_eye, eye_ok) = minus_d.try_normalize();
        let to_eye = Lanes3::pick(&eye_ok, &to_eye, &Lanes3::splat(-f.fwd));
        let (n, grad_ok) = grad.try_normalize();
        let facing = n.dot(&to_eye);
        let mut is_back = [false; L];
        let mut normal = n;
        for l in 0..L {
            is_back[l] = grad_ok[l] && (facing[l] < 0.0 || facing[l].is_nan());
            for a in 0..3 {
                normal.0[a][l] = if !grad_ok[l] {
                    to_eye.0[a][l]
                } else if is_back[l] {
                    -n.0[a][l]
                } else {
                    n.0[a][l]
                };
            }
        }
        // `blinn_phong_on` with the side's material.
        let side = |l: usize| if is_back[l] { back } else { front };
        let mut base = [[0.0; L]; 3];
        let mut colour = [[0.0; L]; 3];
        for l in 0..L {
            let b = if is_back[l] { back_base } else { front_base };
            for c in 0..3 {
                base[c][l] = b[c];
                colour[c][l] = side(l).ambient * b[c];
            }
        }
        for light in k.lights {
            let (l_dir, l_ok) = match light.source {
                LightSource::Directional(dir) => (Lanes3::splat(dir), [true; L]),
                LightSource::Point(p) => Lanes3::splat(p).zip(&point, |a, b| a - b).try_normalize(),
            };
            let ndl = normal.dot(&l_dir);
            let (h, h_ok) = l_dir.zip(&to_eye, |a, b| a + b).try_normalize();
            let h = Lanes3::pick(&h_ok, &h, &normal);
            let ndh = normal.dot(&h);
            // x^shininess: with one whole shininess on both sides, square-and-multiply on
            // all lanes at once (`shade::specular_power` takes the same products per lane).
            let x = ndh.map(|x| x.max(0.0));
            let power = match shared_power {
                Some(n) => shade::pow_int_lanes(x, n),
                None => std::array::from_fn(|l| shade::specular_power(x[l], side(l).shininess)),
            };
            for l in 0..L {
                // `continue` in the one-hit version: no point-light direction, or n·l ≤ 0.
                let lit = l_ok[l] && (ndl[l] > 0.0 || ndl[l].is_nan());
                let m = side(l);
                let spec = m.specular * power[l];
                for c in 0..3 {
                    let lit_colour =
                        colour[c][l] + light.radiance[c] * (m.diffuse * base[c][l] * ndl[l] + spec);
                    colour[c][l] = if lit { lit_colour } else { colour[c][l] };
                }
            }
        }
        for l in 0..count {
            k.out[start + l] = ShadedHit {
                depth: f.depth(w[l]),
                normal: Vec3::new(normal.0[0][l], normal.0[1][l], normal.0[2][l]),
                back: is_back[l],
                rgba: shade::linear_to_srgb8([colour[0][l], colour[1][l], colour[2][l]]),
            };
        }
        start += count;
    }
}

#[cfg(test)]
mod tests {
    use super::super::shade_hit;
    use super::*;
    use crate::packet::lanes::{SimdLevel, dispatch};

    /// The same depth, normal, side and bytes as the one-hit shading at every level, on
    /// hits of every kind: front and back sides, a zero gradient, a point light (also one
    /// at a hit point), chunks that fill the lanes and one that does not; and with every
    /// kind of specular power: one whole shininess on both sides (the lanes' shared
    /// square-and-multiply), two whole ones, a fractional one on one side or both (`powf`).
    #[test]
    fn lane_shading_is_the_one_hit_shading() {
        let shininess = [
            None,
            Some((12.0, 40.0)),
            Some((40.0, 7.5)),
            Some((2.5, 2.5)),
        ];
        for (name, shininess) in ["barth_sextic", "torus", "sarti_dodecic"]
            .into_iter()
            .flat_map(|name| shininess.map(|s| (name, s)))
        {
            let mut scene = crate::gallery::scene(name).expect("gallery scene");
            if let Some((front, back)) = shininess {
                scene.front.shininess = front;
                scene.back.shininess = back;
            }
            let frustum = scene.frustum().expect("view");
            let mut lights: Vec<ResolvedLight> =
                scene.lights.iter().map(|l| l.resolve(&frustum)).collect();
            let v = frustum.v_of_row(frustum.height / 3);
            let columns: Vec<u32> = (0..frustum.width).step_by(7).collect();
            let w: Vec<f64> = columns
                .iter()
                .map(|&p| 0.2 + 0.6 * f64::from(p) / f64::from(frustum.width))
                .collect();
            let points: Vec<[f64; 3]> = columns
                .iter()
                .zip(&w)
                .map(|(&p, &w)| frustum.map(frustum.u_of_column(p), v, w).to_array())
                .collect();
            let mut gradients: Vec<[f64; 3]> = points
                .iter()
                .map(|&x| scene.polynomial.eval_with_gradient(x).1)
                .collect();
            gradients[3] = [0.0; 3];
            gradients[4] = gradients[4].map(|g| -g);
            // Highlights: normals tilted off light 0's half vector, n·h from 1 to about 0.9,
            // where the specular power makes most of the colour.
            for (i, gradient) in gradients.iter_mut().enumerate().skip(6).take(10) {
                let u = frustum.u_of_column(columns[i]);
                let to_eye = -frustum
                    .direction(u, v)
                    .try_normalize()
                    .expect("a direction");
                let (l, _) = lights[0]
                    .towards(Vec3::from_array(points[i]))
                    .expect("light 0 reaches the hit");
                let h = (l + to_eye).try_normalize().expect("a half vector");
                let across = to_eye
                    .cross(h)
                    .try_normalize()
                    .unwrap_or(Vec3::new(0.0, 0.0, 1.0));
                *gradient = ((h + across * (0.05 * (i - 6) as f64)) * 3.0).to_array();
            }
            lights.push(ResolvedLight {
                source: LightSource::Point(Vec3::from_array(points[5])),
                ..lights[0]
            });
            lights.push(ResolvedLight {
                source: LightSource::Point(Vec3::new(0.3, 4.0, 2.0)),
                radiance: [0.4, 0.5, 0.6],
                ..lights[0]
            });
            let bases = [&scene.front, &scene.back].map(|m| shade::srgb_to_linear(m.color));
            let expected: Vec<ShadedHit> = (0..columns.len())
                .map(|i| {
                    shade_hit(
                        &scene,
                        &frustum,
                        &lights,
                        &bases,
                        frustum.u_of_column(columns[i]),
                        v,
                        w[i],
                        Vec3::from_array(points[i]),
                        gradients[i],
                    )
                })
                .collect();
            assert!(expected.iter().any(|h| h.back) && expected.iter().any(|h| !h.back));
            for level in SimdLevel::available() {
                let mut out = vec![super::super::NO_HIT; columns.len()];
                dispatch(
                    level,
                    ShadeHits {
                        frustum: &frustum,
                        lights: &lights,
                        materials: [(&scene.front, bases[0]), (&scene.back, bases[1])],
                        v,
                        columns: &columns,
                        w: &w,
                        points: &points,
                        gradients: &gradients,
                        out: &mut out,
                    },
                );
                for (i, (a, b)) in expected.iter().zip(&out).enumerate() {
                    let same = a.depth.to_bits() == b.depth.to_bits()
                        && a.normal.to_array().map(f64::to_bits)
                            == b.normal.to_array().map(f64::to_bits)
                        && a.back == b.back
                        && a.rgba == b.rgba;
                    assert!(
                        same,
                        "{name} {shininess:?} {level:?} hit {i}: {a:?} against {b:?}"
                    );
                }
            }
        }
    }
}

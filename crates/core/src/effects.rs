//! Post-processing effects (DESIGN §1.7), run only when a scene enables them. So far: singular
//! points, on the CPU (the GPU pass and silhouette antialiasing are still to come).
//!
//! **Singular points.** Write g(u, v, w) = f(L(u, v, w)) and ∇g = (g_u, g_v, g_w) for its
//! gradient in frustum coordinates, obtained from ∇f through L's Jacobian: g_u = ∇f · L_u with
//! L_u = 2 tx z(w) right, g_v = ∇f · 2 ty z(w) up, g_w = ∇f · (z_far - z_near) D(u, v). A pixel
//! is flagged when
//!
//! ```text
//! (|g(u, v, w0)| + ‖∇g(u, v, w0)‖) / max|g_ijk| < ε,   ε = ε_px / (max(W, H) - 1)
//! ```
//!
//! at w0 = the hit, or, for a ray that misses, the place along the ray where |g| is
//! smallest. Dividing by the size of the view frustum form makes the test scale invariant:
//! multiplying f by any λ ≠ 0 multiplies g, ∇g and every g_ijk by |λ|. ε is given per pixel
//! (`singular_epsilon` = ε_px): near a node ‖∇g‖ grows linearly with the distance, so a
//! threshold proportional to the pixel size in frustum coordinates lights up the same few
//! pixels around a node at every resolution. (A local normaliser, Σ|g_ijk| B_i B_j B_k at the
//! point, was tried and behaved no better: the Kummer quartic's central chamber, a small
//! piece of surface between four nodes, passes either test as a whole.)
//!
//! The minimum of |g| along a missing ray is found by a bounded search, not by knot
//! insertion: knot insertion finds sign changes, and a ray that grazes a singular line (the
//! Whitney umbrella's handle) or passes an isolated real point has none to find. |p| is
//! sampled at 4(d + 1) + 1 points of the clip interval — a polynomial of degree d has at most
//! d - 1 turning points, so this resolves each dip — and the best sample's bracket is refined
//! by golden-section search. A miss is tested only if that smallest |g| is below ε² (see
//! [`ray_is_singular`]), and only then is the gradient evaluated.

use serde::{Deserialize, Serialize};

use crate::bernstein;
use crate::camera::Frustum;
use crate::poly::Polynomial;
use crate::vec3::Vec3;

/// Which effects a scene asks for, and their settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effects {
    pub singularities: bool,
    /// ε_px of the singularity test: relative to max|g_ijk| and per pixel (see the module
    /// documentation).
    pub singular_epsilon: f64,
    /// sRGB highlight of flagged pixels.
    pub singular_color: [f64; 3],
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            singularities: false,
            singular_epsilon: DEFAULT_SINGULAR_EPSILON,
            singular_color: [0.9, 0.1, 0.45],
        }
    }
}

/// Default ε_px: with it each visible node of the Cayley cubic lights up one to three pixels
/// (tests in the tests package).
pub const DEFAULT_SINGULAR_EPSILON: f64 = 0.75;

/// ε of the test for a frame: ε_px / (max(W, H) - 1).
pub fn frame_epsilon(effects: &Effects, frustum: &Frustum) -> f64 {
    effects.singular_epsilon / f64::from(frustum.width.max(frustum.height) - 1)
}

/// The `[effects]` section of a scene file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffectsSection {
    pub singularities: Option<bool>,
    pub singular_epsilon: Option<f64>,
    pub singular_color: Option<[f64; 3]>,
}

impl EffectsSection {
    pub fn apply(&self, base: Effects) -> Effects {
        Effects {
            singularities: self.singularities.unwrap_or(base.singularities),
            singular_epsilon: self.singular_epsilon.unwrap_or(base.singular_epsilon),
            singular_color: self.singular_color.unwrap_or(base.singular_color),
        }
    }
}

/// Samples of |p| along a ray before refinement: 4(d + 1) + 1.
pub fn min_abs_samples(degree: usize) -> usize {
    4 * (degree + 1) + 1
}

/// Golden-section steps after sampling: each shrinks the bracket by 0.618, so 24 steps take
/// the bracket of width 2/(4(d+1)) below 1e-5 of it.
pub const GOLDEN_STEPS: u32 = 24;

/// t in [0, 1] where |p(t)| = |Σ c_i B_i(t)| is smallest, by sampling then golden section.
pub fn min_abs_along_ray(c: &[f64]) -> f64 {
    let samples = min_abs_samples(c.len() - 1);
    let step = 1.0 / (samples - 1) as f64;
    let (mut best, mut best_value) = (0.0, f64::INFINITY);
    for i in 0..samples {
        let t = i as f64 * step;
        let value = bernstein::eval(c, t).abs();
        if value < best_value {
            (best, best_value) = (t, value);
        }
    }
    let (mut lo, mut hi) = ((best - step).max(0.0), (best + step).min(1.0));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - ratio * (hi - lo);
    let mut x2 = lo + ratio * (hi - lo);
    let (mut f1, mut f2) = (bernstein::eval(c, x1).abs(), bernstein::eval(c, x2).abs());
    for _ in 0..GOLDEN_STEPS {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - ratio * (hi - lo);
            f1 = bernstein::eval(c, x1).abs();
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + ratio * (hi - lo);
            f2 = bernstein::eval(c, x2).abs();
        }
    }
    let refined = if f1 <= f2 { x1 } else { x2 };
    if f1.min(f2) < best_value {
        refined
    } else {
        best
    }
}

/// (g, ∇g) at frustum coordinates (u, v, w), from f and ∇f at L(u, v, w).
pub fn frustum_gradient(f: &Polynomial, frustum: &Frustum, u: f64, v: f64, w: f64) -> (f64, Vec3) {
    let z = frustum.depth(w);
    let (value, grad) = f.eval_with_gradient(frustum.map(u, v, w).to_array());
    let grad = Vec3::from_array(grad);
    let g_u = grad.dot(frustum.right) * 2.0 * frustum.tx * z;
    let g_v = grad.dot(frustum.up) * 2.0 * frustum.ty * z;
    let g_w = grad.dot(frustum.direction(u, v)) * (frustum.z_far - frustum.z_near);
    (value, Vec3::new(g_u, g_v, g_w))
}

/// The singularity test at (u, v, w): (|g| + ‖∇g‖) / scale < epsilon, scale = max|g_ijk|.
pub fn is_singular(
    f: &Polynomial,
    frustum: &Frustum,
    scale: f64,
    epsilon: f64,
    u: f64,
    v: f64,
    w: f64,
) -> bool {
    let (g, grad) = frustum_gradient(f, frustum, u, v, w);
    g.abs() + grad.length() < epsilon * scale
}

/// The singular pass's twin for one searched ray: its restricted coefficients `c` on the clip
/// interval [a, b] and its hit, if any. Misses are tested at the smallest |g| along the ray,
/// and only if that |g| is below ε²·scale: within a distance h of a singular point g = O(h²)
/// while ∇g = O(h), so a ray that passes within about a pixel of one has |g| of order ε²,
/// whereas a ray past a mere dip of |g| (a critical point of f off the surface, as inside the
/// Kummer quartic) has not.
#[allow(clippy::too_many_arguments)]
pub fn ray_is_singular(
    f: &Polynomial,
    frustum: &Frustum,
    scale: f64,
    epsilon: f64,
    u: f64,
    v: f64,
    c: &[f64],
    (a, b): (f64, f64),
    hit: Option<f64>,
) -> bool {
    let w = match hit {
        Some(w) => w,
        None => {
            // Convex hull: with coefficients of one sign, |p| ≥ min|c_k| on the whole ray, so
            // most misses are settled without the search.
            let one_sign = c.iter().all(|&x| x > 0.0) || c.iter().all(|&x| x < 0.0);
            let floor = c.iter().fold(f64::INFINITY, |m, x| m.min(x.abs()));
            if one_sign && floor >= epsilon * epsilon * scale {
                return false;
            }
            let t = min_abs_along_ray(c);
            let w = a + t * (b - a);
            if bernstein::eval(c, t).abs() >= epsilon * epsilon * scale {
                return false;
            }
            w
        }
    };
    is_singular(f, frustum, scale, epsilon, u, v, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_abs_finds_a_double_root_and_an_interior_dip() {
        // (t - 0.37)^2 + 1e-4: no sign change, smallest |p| at 0.37.
        let c = bernstein::from_power(&[0.37 * 0.37 + 1e-4, -0.74, 1.0]);
        assert!((min_abs_along_ray(&c) - 0.37).abs() < 1e-6);
        // A cubic with its smallest |p| at the right end.
        let c = [3.0, 2.0, 1.5, 0.2];
        assert!((min_abs_along_ray(&c) - 1.0).abs() < 1e-6);
    }
}

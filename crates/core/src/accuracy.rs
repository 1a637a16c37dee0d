//! What accuracy costs: the error of a frame against a high-accuracy reference, an
//! independent cross-check of that reference, and per-pixel images of iterations and error
//! (the viewer's overlays).
//!
//! The reference is the CPU renderer in f64 with knot insertion at [`REFERENCE_TOLERANCE`]
//! in w and a generous iteration cap. It is checked, ray by ray on a subset, by a method that
//! shares nothing with it but the camera: f itself (not the Bernstein form, not G) evaluated
//! in double-double arithmetic along the ray, scanned for its first sign change, and bisected
//! ([`cross_check`]).

use crate::camera::Frustum;
use crate::frame::Frame;
pub use crate::frame::heat_color;
use crate::poly::Polynomial;
use crate::roots::{RootFinder, RootSettings};
use crate::scene::Scene;

/// Tolerance in w of the reference renders: near the f64 rounding of w itself.
pub const REFERENCE_TOLERANCE: f64 = 1e-14;

/// The root settings of the reference: knot insertion, [`REFERENCE_TOLERANCE`], 10 000
/// iterations.
pub fn reference_settings() -> RootSettings {
    RootSettings {
        finder: RootFinder::KnotInsertion,
        tolerance: REFERENCE_TOLERANCE,
        max_iterations: 10_000,
        ..RootSettings::default()
    }
}

/// The scene with the reference's root settings.
pub fn reference_scene(scene: &Scene) -> Scene {
    scene.with_root_settings(reference_settings())
}

/// How a frame differs from a reference frame of the same view.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    /// Pixels hit by exactly one of the two, in % of all pixels.
    pub mask_percent: f64,
    /// |ΔZ| / (z_far − z_near) over the pixels both hit: median, 99th percentile, maximum.
    pub depth_p50: f64,
    pub depth_p99: f64,
    pub depth_max: f64,
    /// Root-finder iterations of the frame over its searched rays: mean and 99th percentile.
    pub iterations_mean: f64,
    pub iterations_p99: u32,
}

fn percentile<T: Copy + PartialOrd>(sorted: &[T], q: f64) -> Option<T> {
    if sorted.is_empty() {
        return None;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    Some(sorted[i.min(sorted.len() - 1)])
}

/// Per-pixel depth error |ΔZ| / (z_far − z_near) where both frames hit, else `None`.
pub fn depth_errors(frame: &Frame, reference: &Frame, frustum: &Frustum) -> Vec<Option<f64>> {
    let span = frustum.z_far - frustum.z_near;
    (0..frame.pixel_count())
        .map(|i| {
            (frame.flags[i].hit() && reference.flags[i].hit())
                .then(|| (f64::from(frame.depth[i]) - f64::from(reference.depth[i])).abs() / span)
        })
        .collect()
}

/// The error of `frame` against `reference` (same view).
pub fn compare(frame: &Frame, reference: &Frame, frustum: &Frustum) -> ErrorStats {
    let n = frame.pixel_count();
    let mismatches = (0..n)
        .filter(|&i| frame.flags[i].hit() != reference.flags[i].hit())
        .count();
    let mut errors: Vec<f64> = depth_errors(frame, reference, frustum)
        .into_iter()
        .flatten()
        .collect();
    errors.sort_by(f64::total_cmp);
    let mut iterations: Vec<u32> = frame
        .iterations
        .iter()
        .copied()
        .filter(|&k| k > 0)
        .collect();
    iterations.sort_unstable();
    let stats = frame.stats;
    ErrorStats {
        mask_percent: 100.0 * mismatches as f64 / n as f64,
        depth_p50: percentile(&errors, 0.5).unwrap_or(0.0),
        depth_p99: percentile(&errors, 0.99).unwrap_or(0.0),
        depth_max: errors.last().copied().unwrap_or(0.0),
        iterations_mean: stats.mean(),
        iterations_p99: percentile(&iterations, 0.99).unwrap_or(0),
    }
}

/// A double-double number hi + lo, |lo| ≤ ulp(hi)/2: about 106 bits (Dekker 1971, Knuth's
/// TwoSum and an FMA-based TwoProduct).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd {
            hi: s,
            lo: (a - (s - bb)) + (b - bb),
        }
    }

    fn add(self, o: Dd) -> Dd {
        let s = Dd::two_sum(self.hi, o.hi);
        let t = Dd::two_sum(self.lo, o.lo);
        let v = Dd::two_sum(s.hi, s.lo + t.hi);
        Dd::two_sum(v.hi, v.lo + t.lo)
    }

    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        Dd::two_sum(p, e + (self.hi * o.lo + self.lo * o.hi))
    }

    fn signum(self) -> f64 {
        if self.hi != 0.0 {
            self.hi.signum()
        } else {
            self.lo.signum() * f64::from(u8::from(self.lo != 0.0))
        }
    }
}

/// sign f(L(u, v, w)) with L and f evaluated in double-double from the f64 camera.
fn sign_along_ray(f: &Polynomial, frustum: &Frustum, u: f64, v: f64, w: f64) -> f64 {
    let d = frustum.direction(u, v).to_array();
    let e = frustum.eye.to_array();
    let depth =
        Dd::from(frustum.z_near).add(Dd::from(w).mul(Dd::from(frustum.z_far - frustum.z_near)));
    let q: [Dd; 3] = [0, 1, 2].map(|k| Dd::from(e[k]).add(depth.mul(Dd::from(d[k]))));
    let mut sum = Dd::ZERO;
    for t in f.terms() {
        let mut m = Dd::from(t.coefficient);
        for (axis, &p) in t.exponents.iter().enumerate() {
            for _ in 0..p {
                m = m.mul(q[axis]);
            }
        }
        sum = sum.add(m);
    }
    sum.signum()
}

/// The independent root of one ray: the first sign change of f (double-double) among
/// `samples` + 1 equally spaced points of the clip interval, bisected to 1e-15 in w.
pub fn independent_root(
    f: &Polynomial,
    frustum: &Frustum,
    u: f64,
    v: f64,
    samples: usize,
) -> Option<f64> {
    let (a, b) = frustum.clip_interval(u, v)?;
    let sign = |w: f64| sign_along_ray(f, frustum, u, v, w);
    let mut lo = a;
    let mut s_lo = sign(a);
    if s_lo == 0.0 {
        return Some(a);
    }
    for i in 1..=samples {
        let w = a + (b - a) * i as f64 / samples as f64;
        let s = sign(w);
        if s == 0.0 {
            return Some(w);
        }
        if s != s_lo {
            let mut hi = w;
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                let sm = sign(mid);
                if sm == 0.0 {
                    return Some(mid);
                }
                if sm == s_lo {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        lo = w;
        s_lo = s;
    }
    None
}

/// How the reference compares with [`independent_root`] on a subset of rays.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CrossCheck {
    pub rays: usize,
    /// Rays where both find a root, and the largest |Δw| among them.
    pub both_hit: usize,
    pub max_dw: f64,
    /// Rays where both find none.
    pub both_miss: usize,
    /// Rays where the scan found no sign change but the reference has a root, and f
    /// (double-double) does change sign within ±1e-12 of it, with no sign change at the scan's
    /// samples before it: roots closer together than a sample step, which the scan cannot
    /// separate but the reference's root is confirmed to be the first.
    pub confirmed_by_bracket: usize,
    /// Rays where the two disagree otherwise (tangent rays).
    pub disagree: usize,
}

/// The reference's root of the ray of (u, v) in f64 (the frame stores depth in f32, which
/// alone costs up to about 6e-8 of the depth range).
pub fn reference_root(
    form: &crate::vff::FrustumForm,
    frustum: &Frustum,
    u: f64,
    v: f64,
) -> Option<f64> {
    let (a, b) = frustum.clip_interval(u, v)?;
    let mut c = crate::ray::ray_coefficients_direct(form, u, v);
    crate::ray::restrict_to_clip(&mut c, a, b);
    let mut scratch = crate::roots::RootScratch::default();
    crate::roots::smallest_root(&c, a, b, &reference_settings(), &mut scratch).root
}

/// Compares the reference's f64 roots ([`reference_root`]) with [`independent_root`] (4096
/// samples per ray) on every `stride`-th pixel in each direction.
pub fn cross_check(scene: &Scene, stride: u32) -> CrossCheck {
    let Ok(frustum) = scene.frustum() else {
        return CrossCheck::default();
    };
    let form = crate::vff::FrustumForm::by_interpolation(&scene.polynomial, &frustum);
    let mut out = CrossCheck::default();
    for r in (0..frustum.height).step_by(stride as usize) {
        for p in (0..frustum.width).step_by(stride as usize) {
            let (u, v) = (frustum.u_of_column(p), frustum.v_of_row(r));
            if frustum.clip_interval(u, v).is_none() {
                continue;
            }
            out.rays += 1;
            let ours = reference_root(&form, &frustum, u, v);
            match (
                ours,
                independent_root(&scene.polynomial, &frustum, u, v, 4096),
            ) {
                (Some(a), Some(b)) => {
                    out.both_hit += 1;
                    out.max_dw = out.max_dw.max((a - b).abs());
                }
                (None, None) => out.both_miss += 1,
                (Some(w), None) => {
                    let sign = |x: f64| sign_along_ray(&scene.polynomial, &frustum, u, v, x);
                    let (lo, hi) = (sign(w - 1e-12), sign(w + 1e-12));
                    if lo != 0.0 && hi != 0.0 && lo != hi {
                        out.confirmed_by_bracket += 1;
                    } else {
                        out.disagree += 1;
                    }
                }
                (None, Some(_)) => out.disagree += 1,
            }
        }
    }
    out
}

/// Per-pixel root-finder iterations as an RGBA8 image: black where nothing was searched, else
/// the heat map of iterations / max(iterations).
pub fn iteration_image(frame: &Frame) -> Vec<u8> {
    let max = frame.iterations.iter().copied().max().unwrap_or(0).max(1);
    frame
        .iterations
        .iter()
        .flat_map(|&k| {
            if k == 0 {
                [0, 0, 0, 255]
            } else {
                heat_color(f64::from(k) / f64::from(max))
            }
        })
        .collect()
}

/// Per-pixel error against a reference as an RGBA8 image: magenta where the hit masks differ,
/// black where neither hits, else the heat map of log10(|ΔZ|/(z_far − z_near)) from 1e-8
/// (dark) to 1e-2 (white).
pub fn error_image(frame: &Frame, reference: &Frame, frustum: &Frustum) -> Vec<u8> {
    depth_errors(frame, reference, frustum)
        .into_iter()
        .enumerate()
        .flat_map(|(i, e)| match e {
            Some(e) => heat_color((e.max(1e-8).log10() + 8.0) / 6.0),
            None if frame.flags[i].hit() != reference.flags[i].hit() => [255, 0, 255, 255],
            None => [0, 0, 0, 255],
        })
        .collect()
}

/// max |G rounded from f64 − G computed in f32| / max |g_ijk|: what computing the view frustum
/// form on the GPU in f32 would cost against computing it in f64 and rounding.
pub fn form_f32_difference(f: &Polynomial, frustum: &Frustum) -> f64 {
    let g64 = crate::vff::FrustumForm::by_interpolation(f, frustum);
    let g32 = crate::vff::FrustumForm::by_interpolation_in_f32(f, frustum);
    let scale = g64.max_abs();
    if scale == 0.0 {
        return 0.0;
    }
    g64.coefficients()
        .iter()
        .zip(&g32)
        .map(|(&a, &b)| (f64::from(a as f32) - f64::from(b)).abs())
        .fold(0.0, f64::max)
        / scale
}

/// Chebyshev against equispaced interpolation nodes for the view frustum form of degree d:
/// the condition numbers κ∞(Ω) and the errors max|G − G_power| / max|G_power| against the
/// independent power-basis composition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeStudy {
    pub chebyshev_condition: f64,
    pub equispaced_condition: f64,
    pub chebyshev_error: f64,
    pub equispaced_error: f64,
}

pub fn node_study(f: &Polynomial, frustum: &Frustum) -> NodeStudy {
    use crate::vff::{FrustumForm, chebyshev_nodes, condition_at, equispaced_nodes};
    let d = f.degree() as usize;
    let exact = FrustumForm::by_power_composition(f, frustum);
    let scale = exact.max_abs().max(f64::MIN_POSITIVE);
    let error = |g: &FrustumForm| {
        g.coefficients()
            .iter()
            .zip(exact.coefficients())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale
    };
    let (cheb, equi) = (chebyshev_nodes(d), equispaced_nodes(d));
    NodeStudy {
        chebyshev_condition: condition_at(&cheb),
        equispaced_condition: condition_at(&equi),
        chebyshev_error: error(&FrustumForm::by_interpolation_at(f, frustum, &cheb)),
        equispaced_error: error(&FrustumForm::by_interpolation_at(f, frustum, &equi)),
    }
}

/// How a view's rays fare in f32, estimated on a sample of them from G in f64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct F32Risk {
    pub sampled_rays: usize,
    /// Sampled rays whose hit or miss the f32 rounding of their coefficients can flip, or
    /// whose first root it moves beyond the polish's search radius (no polish can repair
    /// these).
    pub hit_ambiguous: usize,
    /// Sampled rays whose first root that rounding moves by more than [`F32_ROOT_SLACK`] in w
    /// (the f64 polish repairs these).
    pub depth_ambiguous: usize,
}

/// A root whose f32 position is uncertain by more than this (in w) counts as ambiguous: the
/// GPU's depth bound (1e-4 of the depth range).
pub const F32_ROOT_SLACK: f64 = 1e-4;

/// Share of ambiguous sampled rays above which a view needs f64: 1%, twice the GPU's hit-mask
/// bound of 0.5%, because the estimate is pessimistic (on the gallery at 128² it calls 0.54%
/// of the Chmutov octic's rays ambiguous where the GPU's f32 mask differs on 0.04%, and 2.7%
/// of the Barth decic's where it differs on 0.93%).
pub const F32_AMBIGUOUS_SHARE: f64 = 0.01;

/// Samples per side of the ray grid of [`f32_risk`].
pub const RISK_GRID: u32 = 24;

impl F32Risk {
    /// Whether f32 falls short for the view: more than [`F32_AMBIGUOUS_SHARE`] of the sampled
    /// rays have an ambiguous hit, or, without an f64 polish (`polished` false), an ambiguous
    /// depth.
    pub fn needs_f64(&self, polished: bool) -> bool {
        let limit = F32_AMBIGUOUS_SHARE * self.sampled_rays as f64;
        self.hit_ambiguous as f64 > limit || (!polished && self.depth_ambiguous as f64 > limit)
    }
}

/// The f32 rounding of a ray's coefficients, in units of ε32 · (max_k Σ_ij |g_ijk| B_i B_j +
/// |c_k|): the worst the twin tests measured for the ray-coefficient passes (about 2.1).
pub const F32_NOISE_ULPS: f64 = 2.0;

/// A per-frame conditioning estimate from G, by perturbation: on a [`RISK_GRID`]² grid of
/// rays, the f64 ray polynomial on its clip interval is searched as it is and with each
/// coefficient moved by the rounding the GPU's f32 passes add, δ_k = [`F32_NOISE_ULPS`] ε32
/// (max_k Σ_ij |g_ijk| B_i(u) B_j(v) + |c_k|), with two sign patterns (alternating, and a
/// fixed pseudo-random one). A ray's hit is ambiguous when a perturbed search disagrees on
/// hit or miss; its depth, when one moves the first root by more than [`F32_ROOT_SLACK`]. Cost: 3 f64 searches and
/// two (d + 1)³ coefficient evaluations per sampled ray, about a millisecond at degree 6.
pub fn f32_risk(form: &crate::vff::FrustumForm, frustum: &Frustum) -> F32Risk {
    use crate::{ray, roots};
    let eps32 = f64::from(f32::EPSILON);
    let mut out = F32Risk::default();
    let Some(size) = crate::vff::FrustumForm::from_coefficients(
        form.degree(),
        form.coefficients().iter().map(|g| g.abs()).collect(),
    ) else {
        return out;
    };
    let settings = RootSettings {
        tolerance: 1e-12,
        ..RootSettings::default()
    };
    // One ray of the grid: None outside the clip region, else (hit, depth) ambiguous.
    let sample = |i: u32, j: u32, scratch: &mut roots::RootScratch| -> Option<(bool, bool)> {
        let u = (f64::from(i) + 0.5) / f64::from(RISK_GRID);
        let v = (f64::from(j) + 0.5) / f64::from(RISK_GRID);
        let (a, b) = frustum.clip_interval(u, v)?;
        let raw = ray::ray_coefficients_direct(form, u, v);
        let scale = ray::ray_coefficients_direct(&size, u, v)
            .into_iter()
            .fold(0.0, f64::max);
        let search = |c: &[f64], scratch: &mut roots::RootScratch| {
            let mut c = c.to_vec();
            ray::restrict_to_clip(&mut c, a, b);
            roots::smallest_root(&c, a, b, &settings, scratch).root
        };
        let exact = search(&raw, scratch);
        let (mut hit, mut depth) = (false, false);
        for pattern in 0..2u64 {
            let perturbed: Vec<f64> = raw
                .iter()
                .enumerate()
                .map(|(k, &c)| {
                    let sign = if pattern == 0 {
                        if k % 2 == 0 { 1.0 } else { -1.0 }
                    } else {
                        let h = (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 63;
                        if h == 0 { 1.0 } else { -1.0 }
                    };
                    c + sign * F32_NOISE_ULPS * eps32 * (scale + c.abs())
                })
                .collect();
            match (exact, search(&perturbed, scratch)) {
                // Beyond the polish's reach the f32 root is a different root: as bad as
                // a wrong hit.
                (Some(x), Some(y)) if (x - y).abs() > crate::render::POLISH_RADIUS => hit = true,
                (Some(x), Some(y)) => depth |= (x - y).abs() > F32_ROOT_SLACK,
                (None, None) => {}
                _ => hit = true,
            }
        }
        Some((hit, depth))
    };
    // The grid's columns in parallel (it runs before every frame of the fast path); the
    // counts are sums, so the result does not depend on the split.
    use rayon::prelude::*;
    let (sampled, hits, depths) = (0..RISK_GRID)
        .into_par_iter()
        .map_init(roots::RootScratch::default, |scratch, i| {
            (0..RISK_GRID)
                .filter_map(|j| sample(i, j, scratch))
                .fold((0, 0, 0), |(n, h, d), (hit, depth)| {
                    (n + 1, h + usize::from(hit), d + usize::from(depth))
                })
        })
        .reduce(|| (0, 0, 0), |x, y| (x.0 + y.0, x.1 + y.1, x.2 + y.2));
    out.sampled_rays = sampled;
    out.hit_ambiguous = hits;
    out.depth_ambiguous = depths;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gallery;

    #[test]
    fn double_double_keeps_what_f64_loses() {
        // (1 + 2^-60) - 1 is lost in f64, kept in double-double.
        let x = Dd::from(1.0).add(Dd::from(2f64.powi(-60)));
        let y = x.add(Dd::from(-1.0));
        assert_eq!(y.hi, 2f64.powi(-60));
        let p = Dd::from(1.0 + 2f64.powi(-30)).mul(Dd::from(1.0 - 2f64.powi(-30)));
        assert_eq!(p.add(Dd::from(-1.0)).hi, -(2f64.powi(-60)));
    }

    /// The reference agrees with the independent double-double scan on every sampled ray of
    /// three gallery scenes where both find a root, to 1e-9 in w.
    #[test]
    fn reference_agrees_with_the_independent_root() {
        for name in ["torus", "cayley_cubic", "barth_sextic"] {
            let mut d = gallery::description(name).expect("gallery");
            d.image.width = Some(40);
            d.image.height = Some(40);
            let s = reference_scene(&Scene::new(d, name).expect("valid"));
            let check = cross_check(&s, 4);
            assert!(check.both_hit > 10, "{name}: {check:?}");
            assert!(check.max_dw < 1e-9, "{name}: {check:?}");
            assert!(check.disagree * 20 <= check.rays, "{name}: {check:?}");
        }
    }

    #[test]
    fn the_risk_estimate_flags_a_thin_shell_and_not_a_torus() {
        let shell = |delta: f64| {
            let d = crate::scene::SceneDescription::from_toml(
                &format!("[surface]\nequation = \"(x^2+y^2+z^2-1)*(x^2+y^2+z^2-{})\"\n[camera]\neye = [0, 0, 3]\n[clip]\nradius = 1.2\n[image]\nwidth = 32\nheight = 32\n", (1.0 + delta) * (1.0 + delta)),
                "shell",
            )
            .expect("toml");
            Scene::new(d, "shell").expect("valid")
        };
        let risk = |s: &Scene| {
            let fr = s.frustum().expect("view");
            f32_risk(
                &crate::vff::FrustumForm::by_interpolation(&s.polynomial, &fr),
                &fr,
            )
        };
        for name in gallery::names() {
            let r = risk(&gallery::scene(name).expect("gallery"));
            println!("{name}: {r:?}");
        }
        for delta in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
            println!("shell {delta:e}: {:?}", risk(&shell(delta)));
        }
        for name in ["torus", "barth_sextic", "cayley_cubic", "chmutov_octic"] {
            let r = risk(&gallery::scene(name).expect("gallery"));
            assert!(!r.needs_f64(true), "{name}: {r:?}");
        }
        // The Barth decic, where the GPU's f32 mask differs on 0.93% of the pixels, is flagged.
        assert!(risk(&gallery::scene("barth_decic").expect("gallery")).needs_f64(true));
        let thin = risk(&shell(1e-5));
        assert!(thin.needs_f64(true), "{thin:?}");
        let thick = risk(&shell(1e-1));
        assert!(!thick.needs_f64(true), "{thick:?}");
    }

    #[test]
    fn chebyshev_nodes_condition_better_than_equispaced() {
        let s = gallery::scene("chmutov_octic").expect("gallery");
        let fr = s.frustum().expect("view");
        let study = node_study(&s.polynomial, &fr);
        assert!(
            study.chebyshev_condition < study.equispaced_condition,
            "{study:?}"
        );
        assert!(study.chebyshev_error < 1e-10, "{study:?}");
        // Computing G in f32 loses far more than rounding the f64 G (at most 2^-24 of each
        // coefficient): for the Chmutov octic about 1.6e-3 of max|g| (cancellation in Ω^-1
        // products and f's terms), which is why G stays on the CPU in f64.
        let f32_gap = form_f32_difference(&s.polynomial, &fr);
        assert!(f32_gap > 1e-6 && f32_gap < 1e-1, "{f32_gap}");
    }
}

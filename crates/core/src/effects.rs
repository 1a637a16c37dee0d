//! Post-processing effects (DESIGN §1.7), run only when a scene enables them: singular points,
//! depth cueing (fog) and silhouette antialiasing, the CPU twins of the GPU passes
//! `shaders/singular.wgsl`, `shaders/fog.wgsl` and `shaders/edges.wgsl` +
//! `shaders/antialias.wgsl`.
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
    pub antialias: bool,
    /// Neighbouring hits whose unit normals have n1·n2 below this are an edge (a crease).
    pub crease_cos: f64,
    /// Depth cueing: hits fade towards `fog_color` with depth.
    pub fog: bool,
    /// sRGB; `None` fades towards the background.
    pub fog_color: Option<[f64; 3]>,
    /// Fraction of the fog colour at the far plane (see [`fog_weight`]).
    pub fog_density: f64,
    /// Every surface layer along a ray inside the clip region, blended with its side's alpha
    /// (see [`crate::layers`]).
    pub transparency: bool,
    /// Most layers blended per pixel.
    pub layers: u32,
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            singularities: false,
            singular_epsilon: DEFAULT_SINGULAR_EPSILON,
            singular_color: [0.9, 0.1, 0.45],
            antialias: false,
            crease_cos: 0.5,
            fog: false,
            fog_color: None,
            fog_density: 0.7,
            transparency: false,
            layers: DEFAULT_LAYERS,
        }
    }
}

/// Default cap on transparency layers: enough for the self-intersections of the gallery's
/// surfaces seen through (a ray meets a surface of degree d at most d times; d ≤ 8 for all but
/// three), few enough to bound the cost per pixel.
pub const DEFAULT_LAYERS: u32 = 8;

/// Default ε_px: with it each visible node of the Cayley cubic lights up one to three pixels
/// (tests in the tests package).
pub const DEFAULT_SINGULAR_EPSILON: f64 = 0.75;

/// ε of the test for a frame: ε_px / (max(W, H) - 1).
pub fn frame_epsilon(effects: &Effects, frustum: &Frustum) -> f64 {
    effects.singular_epsilon / f64::from(frustum.width.max(frustum.height) - 1)
}

/// The `[effects]` section of a scene file. With the `cli` feature each key is also a flag
/// of the `surfcast` command (an on/off key is `--fog`, `--fog=false` or `--no-fog`, the last
/// one given winning), with the doc comment as its help.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct EffectsSection {
    /// Flag singular points and highlight them (default: off).
    #[cfg_attr(
        feature = "cli",
        arg(long, num_args = 0..=1, require_equals = true, default_missing_value = "true", value_name = "BOOL", overrides_with = "singularities")
    )]
    pub singularities: Option<bool>,
    /// ε_px of the singularity test, relative to the size of the view frustum form and per
    /// pixel (default: 0.75).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "EPS", allow_negative_numbers = true)
    )]
    pub singular_epsilon: Option<f64>,
    /// sRGB highlight of singular pixels, in [0, 1] (default: 0.9,0.1,0.45).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "R,G,B", value_parser = crate::triple::parse_triple)
    )]
    pub singular_color: Option<[f64; 3]>,
    /// Antialias silhouettes and creases (default: off).
    #[cfg_attr(
        feature = "cli",
        arg(long, num_args = 0..=1, require_equals = true, default_missing_value = "true", value_name = "BOOL", overrides_with = "antialias")
    )]
    pub antialias: Option<bool>,
    /// Neighbouring hits whose unit normals have n1·n2 below this are a crease, for
    /// antialiasing (default: 0.5).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "COS", allow_negative_numbers = true)
    )]
    pub crease_cos: Option<f64>,
    /// Depth cueing: hits fade towards the fog colour with depth (default: off).
    #[cfg_attr(
        feature = "cli",
        arg(long, num_args = 0..=1, require_equals = true, default_missing_value = "true", value_name = "BOOL", overrides_with = "fog")
    )]
    pub fog: Option<bool>,
    /// The colour hits fade towards with depth, sRGB in [0, 1] (default: the background).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "R,G,B", value_parser = crate::triple::parse_triple)
    )]
    pub fog_color: Option<[f64; 3]>,
    /// Fraction of the fog colour at the far plane (default: 0.7).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "F", allow_negative_numbers = true)
    )]
    pub fog_density: Option<f64>,
    /// Blend every surface layer along each ray with its side's alpha (default: off).
    #[cfg_attr(
        feature = "cli",
        arg(long, num_args = 0..=1, require_equals = true, default_missing_value = "true", value_name = "BOOL", overrides_with = "transparency")
    )]
    pub transparency: Option<bool>,
    /// Most surface layers blended per pixel with transparency (default: 8).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub layers: Option<u32>,
}

impl EffectsSection {
    pub fn apply(&self, base: Effects) -> Effects {
        Effects {
            singularities: self.singularities.unwrap_or(base.singularities),
            singular_epsilon: self.singular_epsilon.unwrap_or(base.singular_epsilon),
            singular_color: self.singular_color.unwrap_or(base.singular_color),
            antialias: self.antialias.unwrap_or(base.antialias),
            crease_cos: self.crease_cos.unwrap_or(base.crease_cos),
            fog: self.fog.unwrap_or(base.fog),
            fog_color: self.fog_color.or(base.fog_color),
            fog_density: self.fog_density.unwrap_or(base.fog_density),
            transparency: self.transparency.unwrap_or(base.transparency),
            layers: self.layers.unwrap_or(base.layers),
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

/// Neighbour bits of an edge pixel: left, right, up, down.
pub const EDGE_LEFT: u8 = 1;
pub const EDGE_RIGHT: u8 = 2;
pub const EDGE_UP: u8 = 4;
pub const EDGE_DOWN: u8 = 8;

/// (bit, column step, row step) of the four neighbours.
pub const NEIGHBOURS: [(u8, i64, i64); 4] = [
    (EDGE_LEFT, -1, 0),
    (EDGE_RIGHT, 1, 0),
    (EDGE_UP, 0, -1),
    (EDGE_DOWN, 0, 1),
];

/// Whether pixels i and j straddle an edge: one hits and one misses, or both hit with
/// different sides (front/back) or with unit normals n_i·n_j < `crease_cos`.
pub fn is_edge(frame: &crate::Frame, i: usize, j: usize, crease_cos: f64) -> bool {
    let (a, b) = (frame.flags[i], frame.flags[j]);
    if a.hit() != b.hit() {
        return true;
    }
    if !a.hit() {
        return false;
    }
    let dot: f64 = (0..3)
        .map(|k| f64::from(frame.normal[i][k]) * f64::from(frame.normal[j][k]))
        .sum();
    a.back() != b.back() || dot < crease_cos
}

/// The edge-detection pass's twin: every pixel with at least one edge neighbour, with the
/// mask of those neighbours, in row-major order (the GPU's list is in any order).
pub fn detect_edges(frame: &crate::Frame, crease_cos: f64) -> Vec<(usize, u8)> {
    let (w, h) = (i64::from(frame.width), i64::from(frame.height));
    let mut out = Vec::new();
    for r in 0..h {
        for c in 0..w {
            let i = (r * w + c) as usize;
            let mut mask = 0;
            for (bit, dc, dr) in NEIGHBOURS {
                let (nc, nr) = (c + dc, r + dr);
                if nc >= 0
                    && nc < w
                    && nr >= 0
                    && nr < h
                    && is_edge(frame, i, (nr * w + nc) as usize, crease_cos)
                {
                    mask |= bit;
                }
            }
            if mask != 0 {
                out.push((i, mask));
            }
        }
    }
    out
}

/// Newton steps of the silhouette search.
pub const SILHOUETTE_STEPS: u32 = 12;
/// Steps below this in σ (pixels) and in w end the search as converged; 1e-5 is well above
/// f32 resolution, so the GPU twin converges too.
pub const SILHOUETTE_CONVERGED: f64 = 1e-5;

/// Where the silhouette crosses the segment from pixel F (a hit at frustum depth w_f, the
/// nearer one of an edge pair) to its neighbour O, as σ ∈ [0, 1] along the segment.
///
/// On the segment (u, v)(σ) = F + σ (O − F), the silhouette is a zero of h(σ, w) = (g, g_w):
/// the ray through it touches the surface. Newton on h starts at (0, w_f), with g_σ = z ∇f·ΔD,
/// g_w = span ∇f·D, g_ww = span² DᵀHD, g_wσ = span (z DᵀHΔD + ∇f·ΔD) (ΔD = D(O) − D(F), H
/// the Hessian of f). Iterates are projected back onto [0, 1]² (the first step often
/// overshoots). Without convergence in [`SILHOUETTE_STEPS`] steps, or with a singular
/// Jacobian: if O is a hit too (at depth `wo`), the place where the two sheets' tangent
/// planes meet along the segment; else σ = 1/2, no blend. (DESIGN §1.7 falls back to g = 0 alone along the segment, but
/// at the hit's depth that zero is the hit itself, σ = 0, which blended half the background
/// into interior pixels; measured, it made the edge error worse.)
pub fn silhouette_position(
    f: &Polynomial,
    frustum: &Frustum,
    (uf, vf, wf): (f64, f64, f64),
    (uo, vo): (f64, f64),
    wo: Option<f64>,
) -> f64 {
    let delta = frustum.direction(uo, vo) - frustum.direction(uf, vf);
    let span = frustum.z_far - frustum.z_near;
    let (mut s, mut w) = (0.0, wf);
    for _ in 0..SILHOUETTE_STEPS {
        let (u, v) = (uf + s * (uo - uf), vf + s * (vo - vf));
        let d = frustum.direction(u, v);
        let z = frustum.depth(w);
        let q = frustum.map(u, v, w).to_array();
        let (g, grad) = f.eval_with_gradient(q);
        let grad = Vec3::from_array(grad);
        let h = f.hessian(q);
        let hv = |a: Vec3, b: Vec3| {
            let (a, b) = (a.to_array(), b.to_array());
            (0..3)
                .map(|i| (0..3).map(|j| a[i] * h[i][j] * b[j]).sum::<f64>())
                .sum::<f64>()
        };
        let g_s = z * grad.dot(delta);
        let g_w = span * grad.dot(d);
        let g_ww = span * span * hv(d, d);
        let g_ws = span * (z * hv(d, delta) + grad.dot(delta));
        let det = g_s * g_ww - g_w * g_ws;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let ds = (g * g_ww - g_w * g_w) / det;
        let dw = (g_s * g_w - g_ws * g) / det;
        // Projected Newton: iterates are kept in the domain; the first steps often overshoot.
        s = (s - ds).clamp(0.0, 1.0);
        w = (w - dw).clamp(0.0, 1.0);
        if ds.abs() < SILHOUETTE_CONVERGED && dw.abs() < SILHOUETTE_CONVERGED {
            return s;
        }
    }
    // No silhouette between the pixels. If both hit, the edge is where the two sheets cross:
    // each sheet's depth along the segment to first order, w_F + σ a and w_O + (σ − 1) b with
    // slopes dw/dσ = −g_σ / g_w at either pixel, meet at σ = (w_O − b − w_F) / (a − b).
    if let Some(wo) = wo {
        let slope = |u: f64, v: f64, w: f64| {
            let (_, grad) = f.eval_with_gradient(frustum.map(u, v, w).to_array());
            let grad = Vec3::from_array(grad);
            let g_w = span * grad.dot(frustum.direction(u, v));
            -frustum.depth(w) * grad.dot(delta) / g_w
        };
        let (a, b) = (slope(uf, vf, wf), slope(uo, vo, wo));
        let sigma = (wo - b - wf) / (a - b);
        if sigma.is_finite() && (0.0..=1.0).contains(&sigma) {
            return sigma;
        }
    }
    // Otherwise split the pair evenly, which blends nothing.
    0.5
}

/// The share of pixel P's footprint that belongs to its neighbour Q's side, given the
/// silhouette at σ along the segment from the nearer pixel F to the other: P spans
/// σ ∈ [−1/2, 1/2] around F's centre and [1/2, 3/2] around the other's.
pub fn neighbour_share(sigma: f64, p_is_front: bool) -> f64 {
    if p_is_front {
        (0.5 - sigma).clamp(0.0, 1.0)
    } else {
        (sigma - 0.5).clamp(0.0, 1.0)
    }
}

/// Frustum coordinates of a pixel index.
fn uv_of(frustum: &Frustum, i: usize) -> (f64, f64) {
    let w = frustum.width as usize;
    (
        frustum.u_of_column((i % w) as u32),
        frustum.v_of_row((i / w) as u32),
    )
}

/// The antialiasing pass's twin: blends each edge pixel with its edge neighbours by the
/// shares β_q their sides own of its footprint ([`neighbour_share`]). Along each axis the
/// shares add (capped at 1), β_x and β_y combine as β = β_x + β_y − β_x β_y, and
/// c = (1 − β) c_p + Σ β_q (β / Σβ_q) c_q, in 8-bit sRGB like the image. Returns the number
/// of edge pixels worked on.
pub fn antialias(
    f: &Polynomial,
    frustum: &Frustum,
    frame: &mut crate::Frame,
    crease_cos: f64,
) -> usize {
    let edges = detect_edges(frame, crease_cos);
    let width = frame.width as i64;
    let span = frustum.z_far - frustum.z_near;
    let w_of = |frame: &crate::Frame, i: usize| (f64::from(frame.depth[i]) - frustum.z_near) / span;
    let blended: Vec<(usize, [u8; 4])> = edges
        .iter()
        .map(|&(i, mask)| {
            let mut shares = Vec::new();
            for (bit, dc, dr) in NEIGHBOURS {
                if mask & bit == 0 {
                    continue;
                }
                let j = (i as i64 + dr * width + dc) as usize;
                // The nearer hit of the pair leads.
                let p_is_front = frame.flags[i].hit()
                    && (!frame.flags[j].hit() || frame.depth[i] <= frame.depth[j]);
                let (front, other) = if p_is_front { (i, j) } else { (j, i) };
                let (uf, vf) = uv_of(frustum, front);
                let wo = frame.flags[other].hit().then(|| w_of(frame, other));
                let sigma = silhouette_position(
                    f,
                    frustum,
                    (uf, vf, w_of(frame, front)),
                    uv_of(frustum, other),
                    wo,
                );
                shares.push((j, neighbour_share(sigma, p_is_front), bit));
            }
            // Shares along x and along y combine like independent coverages, so a corner
            // crossed by edges in both directions is not counted twice; the combined share
            // is split among the neighbours in proportion to their own shares.
            let axis = |bits: u8| {
                let sum: f64 = shares.iter().filter(|s| s.2 & bits != 0).map(|s| s.1).sum();
                sum.min(1.0)
            };
            let (bx, by) = (axis(EDGE_LEFT | EDGE_RIGHT), axis(EDGE_UP | EDGE_DOWN));
            let other = bx + by - bx * by;
            let sum: f64 = shares.iter().map(|s| s.1).sum();
            let scale = if sum > 0.0 { other / sum } else { 0.0 };
            let mut c = [0.0f64; 3];
            for ch in 0..3 {
                let mine = (1.0 - other) * f64::from(frame.rgba[4 * i + ch]);
                let theirs: f64 = shares
                    .iter()
                    .map(|&(j, b, _)| b * scale * f64::from(frame.rgba[4 * j + ch]))
                    .sum();
                c[ch] = mine + theirs;
            }
            (
                i,
                [
                    c[0].round() as u8,
                    c[1].round() as u8,
                    c[2].round() as u8,
                    255,
                ],
            )
        })
        .collect();
    for (i, c) in &blended {
        frame.rgba[4 * i..4 * i + 4].copy_from_slice(c);
    }
    edges.len()
}

/// Depth cueing's weight of the fog colour at forward depth z: density · (z − z_near) /
/// (z_far − z_near), clamped to [0, 1] — linear in depth across the clip sphere, so the
/// nearest point of the sphere keeps its colour and the farthest gets `density` of the fog.
pub fn fog_weight(frustum: &Frustum, density: f64, z: f64) -> f64 {
    (density * (z - frustum.z_near) / (frustum.z_far - frustum.z_near)).clamp(0.0, 1.0)
}

/// The fog pass's twin: every hit pixel's colour mixed with the fog colour in linear light,
/// c = (1 − t) c + t c_fog with t = [`fog_weight`].
pub fn apply_fog(
    frustum: &Frustum,
    effects: &Effects,
    background: [f64; 3],
    frame: &mut crate::Frame,
) {
    use crate::shade::{linear_to_srgb, srgb_to_linear, to_rgba8};
    let fog = srgb_to_linear(effects.fog_color.unwrap_or(background));
    for i in 0..frame.pixel_count() {
        if !frame.flags[i].hit() {
            continue;
        }
        let t = fog_weight(frustum, effects.fog_density, f64::from(frame.depth[i]));
        let rgb = [0, 1, 2].map(|k| f64::from(frame.rgba[4 * i + k]) / 255.0);
        let lin = srgb_to_linear(rgb);
        let mixed = [0, 1, 2].map(|k| (1.0 - t) * lin[k] + t * fog[k]);
        frame.rgba[4 * i..4 * i + 4].copy_from_slice(&to_rgba8(linear_to_srgb(mixed)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fog_weight_is_linear_in_depth_across_the_clip_sphere() {
        let camera = crate::Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 40.0,
        };
        let clip = crate::ClipSphere {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        let fr = Frustum::new(&camera, &clip, 8, 8).expect("view");
        assert_eq!(fog_weight(&fr, 0.7, fr.z_near), 0.0);
        assert!((fog_weight(&fr, 0.7, fr.z_far) - 0.7).abs() < 1e-15);
        assert!((fog_weight(&fr, 0.7, 0.5 * (fr.z_near + fr.z_far)) - 0.35).abs() < 1e-15);
        assert_eq!(fog_weight(&fr, 1.0, 100.0), 1.0);
    }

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

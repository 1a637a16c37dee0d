//! Smallest root of a univariate Bernstein polynomial on an interval [a, b].
//!
//! Four CPU (f64) finders, each the twin of a GPU kernel and each reporting its iteration
//! count:
//! - [`knot_insertion`]: Mørken & Reimers, "An unconditionally convergent method for computing
//!   zeros of splines and polynomials", Math. Comp. 76 (2007), as stated in DESIGN §1.5;
//! - [`bezier_subdivision`]: the classical method, de Casteljau subdivision at the control
//!   polygon's first zero (equivalent to inserting that knot d times);
//! - [`hybrid`]: isolation by the sign-variation count (Descartes' rule of signs in the
//!   Bernstein basis), finished on an isolating bracket by Illinois regula falsi;
//! - [`sign_marching`]: the fixed-step baseline most GPU implicit renderers use (Shadertoy
//!   style): N equal steps, the first sign change, one secant step. Not exact: it misses
//!   pairs of roots closer than a step.
//!
//! The exact finders find a zero only where the control polygon changes sign. A root of even
//! multiplicity with no sign change nearby (a ray tangent to the surface) is invisible to
//! them, by design of every sign-based method.

use serde::{Deserialize, Serialize};

use crate::bernstein;

/// Which root finder to run.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum RootFinder {
    /// Mørken–Reimers knot insertion: exact, converges quadratically.
    #[default]
    KnotInsertion,
    /// Bézier subdivision at the control polygon's first zero: exact, fewest steps.
    BezierSubdivision,
    /// Sign-variation isolation, then Illinois regula falsi: exact.
    Hybrid,
    /// `marching_steps` equal steps looking for a sign change: the baseline, not exact
    /// (misses roots without a sign change between steps).
    SignMarching,
}

impl RootFinder {
    pub const ALL: [RootFinder; 4] = [
        RootFinder::KnotInsertion,
        RootFinder::BezierSubdivision,
        RootFinder::Hybrid,
        RootFinder::SignMarching,
    ];
    /// The finders that converge to the smallest sign-changing zero at any tolerance.
    pub const EXACT: [RootFinder; 3] = [
        RootFinder::KnotInsertion,
        RootFinder::BezierSubdivision,
        RootFinder::Hybrid,
    ];

    pub fn name(self) -> &'static str {
        match self {
            RootFinder::KnotInsertion => "knot_insertion",
            RootFinder::BezierSubdivision => "bezier_subdivision",
            RootFinder::Hybrid => "hybrid",
            RootFinder::SignMarching => "sign_marching",
        }
    }
}

/// The accuracy dials of a root search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootSettings {
    pub finder: RootFinder,
    /// Stop when two successive estimates differ by less than this (in the units of [a, b]).
    pub tolerance: f64,
    /// Stop after this many knot insertions (or subdivisions) even if not converged.
    pub max_iterations: u32,
    /// Steps of [`RootFinder::SignMarching`].
    pub marching_steps: u32,
}

/// Default steps of sign marching: a common Shadertoy choice.
pub const DEFAULT_MARCHING_STEPS: u32 = 64;

impl Default for RootSettings {
    fn default() -> Self {
        RootSettings {
            finder: RootFinder::KnotInsertion,
            tolerance: 1e-9,
            max_iterations: 200,
            marching_steps: DEFAULT_MARCHING_STEPS,
        }
    }
}

/// What a root search found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootResult {
    /// The smallest zero in [a, b], or `None` when the control polygon has no sign change.
    pub root: Option<f64>,
    /// Knot insertions (or subdivisions) performed.
    pub iterations: u32,
    /// False when the iteration cap stopped the search (then `root` is the last estimate).
    pub converged: bool,
}

impl RootResult {
    fn miss(iterations: u32) -> RootResult {
        RootResult {
            root: None,
            iterations,
            converged: true,
        }
    }
}

/// Reusable buffers, so that per-pixel searches do not allocate.
#[derive(Clone, Debug, Default)]
pub struct RootScratch {
    knots: Vec<f64>,
    coeffs: Vec<f64>,
    next: Vec<f64>,
    /// The sequence of estimates, recorded only when `record_trace` is set.
    pub trace: Vec<f64>,
    pub record_trace: bool,
    /// Restarts of the last knot-insertion search on a piece (see [`knot_insertion`]).
    pub restarts: u32,
}

/// Runs the finder chosen in `settings`.
pub fn smallest_root(
    c: &[f64],
    a: f64,
    b: f64,
    settings: &RootSettings,
    scratch: &mut RootScratch,
) -> RootResult {
    match settings.finder {
        RootFinder::KnotInsertion => knot_insertion(c, a, b, settings, scratch),
        RootFinder::BezierSubdivision => bezier_subdivision(c, a, b, settings, scratch),
        RootFinder::Hybrid => hybrid(c, a, b, settings, scratch),
        RootFinder::SignMarching => sign_marching(c, a, b, settings.marching_steps),
    }
}

fn opposite(p: f64, q: f64) -> bool {
    (p > 0.0 && q < 0.0) || (p < 0.0 && q > 0.0)
}

/// Whether the estimate x of a zero of p(t) = Σ c_i B_i((t-a)/(b-a)) can be accepted: p
/// changes sign on [x - tol, x + tol] (a zero is bracketed within the tolerance), or |p(x)|
/// is at the rounding level of its evaluation, 64 eps Σ|c_i| (an even-multiplicity zero,
/// which no bracket can show).
///
/// Needed because two successive estimates can agree to within the tolerance while both
/// are still off the zero: knots inserted close together make the polygon's zero move
/// little for a step or two (seen on real ray polynomials, e.g. an error of 1.3e-6 in w with
/// successive estimates 9e-12 apart).
fn accept(c: &[f64], a: f64, b: f64, x: f64, tol: f64) -> bool {
    let to_t = |y: f64| ((y - a) / (b - a)).clamp(0.0, 1.0);
    let (lo, hi) = (
        bernstein::eval(c, to_t(x - tol)),
        bernstein::eval(c, to_t(x + tol)),
    );
    if lo == 0.0 || hi == 0.0 || opposite(lo, hi) {
        return true;
    }
    let noise = 64.0 * f64::EPSILON * c.iter().map(|v| v.abs()).sum::<f64>();
    bernstein::eval(c, to_t(x)).abs() <= noise
}

/// The first zero of the control polygon through (τ_k, c_k): the smallest k with c_k = 0
/// (x = τ_k) or with c_{k-1}, c_k of opposite signs (x = τ_k - c_k (τ_k - τ_{k-1}) /
/// (c_k - c_{k-1})). Returns (k, x), or `None` without a sign change.
fn first_polygon_zero(c: &[f64], tau: impl Fn(usize) -> f64) -> Option<(usize, f64)> {
    for k in 0..c.len() {
        if c[k] == 0.0 {
            return Some((k, tau(k)));
        }
        if k > 0 && opposite(c[k - 1], c[k]) {
            let (t0, t1) = (tau(k - 1), tau(k));
            let x = t1 - c[k] * (t1 - t0) / (c[k] - c[k - 1]);
            // Rounding can push x a hair outside [τ_{k-1}, τ_k].
            return Some((k, x.clamp(t0, t1)));
        }
    }
    None
}

/// Mørken–Reimers knot insertion for the smallest zero of p(t) = Σ c_i B_i^d((t-a)/(b-a)) on
/// [a, b] (DESIGN §1.5).
///
/// p is a spline of degree d with knots T = (a ×(d+1), b ×(d+1)). Each step inserts the first
/// zero x of the control polygon (knot averages τ_k = (T_{k+1} + … + T_{k+d}) / d) by Boehm's
/// rule: with T_μ ≤ x < T_{μ+1}, c'_i = λ_i c_i + (1 - λ_i) c_{i-1} for i = μ-d+1..μ,
/// λ_i = (x - T_i) / (T_{i+d} - T_i). Every step is a convex combination. The inserted knots
/// converge to the smallest zero, quadratically for a simple zero once knots crowd it; they are
/// not monotone, so the coefficient vector grows by one per step.
///
/// Safe left drop: if c_0..c_{k-1} share a sign (k the first sign change), the spline has no
/// zero on [T_d, T_k] by the convex hull property, so c_0..c_{k-d-1} and their knots go.
///
/// Safe right drop: if moreover c_k..c_{k+d} share the sign of c_k, then f(T_{k+d}) has that
/// sign too (at T_{k+d} only B-splines with indices in k..k+d are non-zero, since no interior
/// knot has multiplicity above d), so the smallest zero lies in [T_d, T_{k+d}]. The
/// coefficients c_0..c_{k+d} with knots T_0..T_{2d+k+1} describe the same spline on
/// [T_d, T_{k+d+1}], so everything right of them goes. The finder tries this only when the
/// window would outgrow [`window_capacity`] coefficients; together with the left drop it
/// keeps the window within that capacity, which is what lets the GPU kernel hold it in fixed
/// arrays. Neither drop changes the sequence of estimates.
///
/// Restart: if the window is full and cannot be cut (sign changes crowd the zero, as when an
/// estimate overshot far past it and the knots since pile up right of it), or after a right
/// drop the estimate x leaves the window, the search starts again on the piece [T_d, x] from
/// p's Bézier coefficients there (two de Casteljau triangles of the input), with [x, b] as
/// the remainder. By the left drop's guarantee p has no zero on [a, T_d), so the smallest zero
/// is the piece's, if it has one; a piece whose polygon has no sign change holds none (convex
/// hull), and the search goes on with the remainder, as exact Bézier subdivision does. Each
/// restart counts as an iteration. (Found by the planted-zero property test: zeros at 0.308
/// and 0.377 behind a complex pair 0.1999 ± 1e-4 i; the first estimate on the remainder of
/// the pair overshoots to 0.54, and the 3(d + 1) window fills before it comes back.)
///
/// Stops when successive estimates differ by less than `tolerance` and the estimate passes
/// the acceptance test (a sign change within `tolerance`, or |p| at rounding level), or at
/// `max_iterations`.
pub fn knot_insertion(
    c: &[f64],
    a: f64,
    b: f64,
    settings: &RootSettings,
    scratch: &mut RootScratch,
) -> RootResult {
    let d = c.len() - 1;
    if let Some(r) = start(c, a, scratch) {
        return r;
    }
    let knots = &mut scratch.knots;
    let coeffs = &mut scratch.coeffs;
    knots.clear();
    knots.extend(std::iter::repeat_n(a, d + 1));
    knots.extend(std::iter::repeat_n(b, d + 1));
    coeffs.clear();
    coeffs.extend_from_slice(c);
    let inv_d = 1.0 / d as f64;
    let mut previous: Option<f64> = None;
    let mut iterations = 0;
    let mut truncated = false;
    // The piece [a, hi] the window started from, and the remainder [rest, b] still to search
    // (none while rest = b).
    let mut hi = b;
    let mut rest = b;
    loop {
        let tau = |k: usize| knots[k + 1..=k + d].iter().sum::<f64>() * inv_d;
        let Some((k, x)) = first_polygon_zero(coeffs, tau) else {
            if rest < b {
                // No zero on the piece: on with the remainder.
                (hi, previous, truncated) = (b, None, false);
                restart_on(c, a, b, rest, b, coeffs, knots);
                rest = b;
                iterations += 1;
                scratch.restarts += 1;
                continue;
            }
            return RootResult::miss(iterations);
        };
        if scratch.record_trace {
            scratch.trace.push(x);
        }
        if previous.is_some_and(|p| (x - p).abs() < settings.tolerance)
            && accept(c, a, b, x, settings.tolerance)
        {
            return found(x, iterations, true);
        }
        // Until a right drop, the right end's knots are in place, so c_last = p(hi).
        if (!truncated && k == coeffs.len() - 1 && coeffs[k] == 0.0) || x >= hi {
            return found(hi, iterations, true);
        }
        if iterations >= settings.max_iterations {
            return found(x, iterations, false);
        }
        previous = Some(x);
        // Safe left drop.
        let mut k = k;
        if k > d {
            let drop = k - d;
            coeffs.drain(..drop);
            knots.drain(..drop);
            k = d;
        }
        // Safe right drop, when the window is full.
        let mut stuck = false;
        if coeffs.len() >= window_capacity(d) {
            let keep = k + d + 1;
            let run_shares_sign = keep <= coeffs.len()
                && coeffs[k..keep]
                    .iter()
                    .all(|&v| (v > 0.0) == (coeffs[k] > 0.0) && v != 0.0);
            if run_shares_sign {
                coeffs.truncate(keep);
                knots.truncate(keep + d + 1);
                truncated = true;
            } else {
                stuck = true;
            }
        }
        // After a right drop the spline is known on [T_d, T_n] only.
        if stuck || x >= knots[coeffs.len()] {
            let lo = knots[d];
            if lo >= x {
                return found(x, iterations, false);
            }
            // Restart on the piece [lo, x], with [x, b] left to search.
            (hi, rest, previous, truncated) = (x, x, None, false);
            restart_on(c, a, b, lo, x, coeffs, knots);
            iterations += 1;
            scratch.restarts += 1;
            continue;
        }
        // Boehm insertion of x: the largest μ with T_μ ≤ x, below the right end block.
        let n = coeffs.len();
        let mut mu = d;
        while mu + 1 < n && knots[mu + 1] <= x {
            mu += 1;
        }
        let next = &mut scratch.next;
        next.clear();
        next.extend_from_slice(&coeffs[..=mu - d]);
        for i in mu + 1 - d..=mu {
            let lambda = (x - knots[i]) / (knots[i + d] - knots[i]);
            next.push(lambda * coeffs[i] + (1.0 - lambda) * coeffs[i - 1]);
        }
        next.extend_from_slice(&coeffs[mu..]);
        std::mem::swap(coeffs, next);
        knots.insert(mu + 1, x);
        iterations += 1;
    }
}

/// Sets the knot-insertion window to p on [lo, hi] ⊆ [a, b]: the Bézier coefficients there
/// (p's coefficients `c` are on [a, b]) with knots lo and hi, each d + 1 times.
fn restart_on(
    c: &[f64],
    a: f64,
    b: f64,
    lo: f64,
    hi: f64,
    coeffs: &mut Vec<f64>,
    knots: &mut Vec<f64>,
) {
    let n = c.len();
    coeffs.clear();
    coeffs.extend_from_slice(c);
    bernstein::restrict_in_place(coeffs, (lo - a) / (b - a), (hi - a) / (b - a));
    knots.clear();
    knots.extend(std::iter::repeat_n(lo, n));
    knots.extend(std::iter::repeat_n(hi, n));
}

/// The most coefficients the knot-insertion window holds for degree d: 3(d + 1). A right
/// drop leaves at most 2d + 1 (d + 1 up to the first sign change after a left drop, d right
/// of it); the rest is room for the knots that overshoot to the right of the zero before the
/// run of like signs right of it is long enough to cut. 2(d + 1) proved too tight on random
/// quartics with a second zero close by.
pub const fn window_capacity(d: usize) -> usize {
    3 * (d + 1)
}

/// The cases both finders settle before iterating: a constant (no zero to find) and p(a) =
/// c_0 = 0 (the zero is the left end). Also clears the trace.
fn start(c: &[f64], a: f64, scratch: &mut RootScratch) -> Option<RootResult> {
    scratch.trace.clear();
    scratch.restarts = 0;
    if c.len() < 2 {
        return Some(RootResult::miss(0));
    }
    if c[0] == 0.0 {
        if scratch.record_trace {
            scratch.trace.push(a);
        }
        return Some(found(a, 0, true));
    }
    None
}

fn found(x: f64, iterations: u32, converged: bool) -> RootResult {
    RootResult {
        root: Some(x),
        iterations,
        converged,
    }
}

/// Bézier subdivision for the smallest zero on [a, b]: subdivide the current Bézier piece
/// [lo, hi] at its control polygon's first zero x; keep [lo, x] if its polygon still changes
/// sign, else [x, hi]. Each step costs a de Casteljau pass, O(d^2), against knot insertion's
/// O(d).
///
/// A piece whose polygon has no sign change holds no zero (convex hull), but a sign change
/// does not prove one: two variations can belong to a complex pair. So when the current
/// piece proves empty, the search goes on with the remainder [hi, b] (the original
/// polynomial restricted to it: everything left of `lo` was proved empty on the way, as the
/// search moves right only past empty pieces). It misses only when [lo, b] itself proves
/// empty, so it finds the smallest zero wherever p changes sign on [a, b]. A restart counts
/// as an iteration.
///
/// Stops like [`knot_insertion`].
pub fn bezier_subdivision(
    c: &[f64],
    a: f64,
    b: f64,
    settings: &RootSettings,
    scratch: &mut RootScratch,
) -> RootResult {
    let d = c.len() - 1;
    if let Some(r) = start(c, a, scratch) {
        return r;
    }
    let piece = &mut scratch.coeffs;
    let right = &mut scratch.next;
    piece.clear();
    piece.extend_from_slice(c);
    let (mut lo, mut hi) = (a, b);
    let mut previous: Option<f64> = None;
    let mut iterations = 0;
    loop {
        let width = hi - lo;
        let tau = |k: usize| lo + width * k as f64 / d as f64;
        let Some((k, x)) = first_polygon_zero(piece, tau) else {
            // [lo, hi] holds no zero: go on with [hi, b], unless that is where we are.
            if hi >= b {
                return RootResult::miss(iterations);
            }
            if iterations >= settings.max_iterations {
                return RootResult {
                    converged: false,
                    ..RootResult::miss(iterations)
                };
            }
            piece.clear();
            piece.extend_from_slice(c);
            bernstein::keep_right_in_place(piece, ((hi - a) / (b - a)).clamp(0.0, 1.0));
            (lo, hi) = (hi, b);
            previous = None;
            iterations += 1;
            if piece[0] == 0.0 {
                return found(lo, iterations, true);
            }
            continue;
        };
        if scratch.record_trace {
            scratch.trace.push(x);
        }
        if previous.is_some_and(|p| (x - p).abs() < settings.tolerance)
            || width < settings.tolerance
        {
            return found(x, iterations, true);
        }
        if k == 0 {
            // c_0 = p(lo) = 0.
            return found(lo, iterations, true);
        }
        if k == d && piece[d] == 0.0 {
            return found(hi, iterations, true);
        }
        if iterations >= settings.max_iterations {
            return found(x, iterations, false);
        }
        previous = Some(x);
        // Split exactly at x: the right piece's first polygon leg is then the tangent at x, so
        // continuing there is a Newton step (quadratic convergence). Moving the split point
        // would make the next estimate repeat the last one and stop the search early.
        let s = ((x - lo) / width).clamp(f64::EPSILON, 1.0 - f64::EPSILON);
        right.clear();
        right.extend_from_slice(piece);
        bernstein::keep_right_in_place(right, s);
        bernstein::keep_left_in_place(piece, s);
        let split = lo + s * width;
        iterations += 1;
        if bernstein::sign_variations(piece) > 0 || piece[d] == 0.0 {
            hi = split;
        } else {
            std::mem::swap(piece, right);
            lo = split;
        }
    }
}

/// Most pieces the hybrid finder keeps waiting (its depth-first stack); the GPU kernel holds
/// as many. Each level halves the piece, so 40 levels reach 2^-40 of the interval.
pub const HYBRID_STACK: usize = 40;

/// Isolate, then refine: the smallest zero on [a, b] of p(t) = Σ c_i B_i((t - a)/(b - a)).
///
/// The number V of sign variations of the Bernstein coefficients bounds the number of zeros
/// in the interval, and the two differ by an even number (Descartes' rule of signs in the
/// Bernstein basis). The finder keeps a stack of pieces [lo, hi] and examines the leftmost:
/// - V = 0: no zero; the piece is dropped;
/// - V = 1 with c_0 c_d < 0: exactly one simple zero, bracketed by the end values c_0 = p(lo)
///   and c_d = p(hi). Illinois regula falsi (the retained end's value halved when the same
///   end is kept twice) converges superlinearly inside the bracket and never leaves it. It
///   stops when the bracket is narrower than the tolerance, or when two estimates agree to it
///   and p changes sign within the tolerance of the estimate;
/// - V ≥ 2: the piece is split at its midpoint by de Casteljau and both halves are pushed,
///   the left on top. A piece narrower than the tolerance with V ≥ 2 (a cluster or an even
///   zero) is reported at its midpoint.
///
/// Each piece's coefficients are recomputed from `c` by restriction (O(d²)), so the stack
/// holds only intervals; the GPU kernel does the same. Iterations count subdivisions and
/// regula falsi steps.
pub fn hybrid(
    c: &[f64],
    a: f64,
    b: f64,
    settings: &RootSettings,
    scratch: &mut RootScratch,
) -> RootResult {
    if let Some(r) = start(c, a, scratch) {
        return r;
    }
    let d = c.len() - 1;
    let mut stack = [(0.0f64, 1.0f64); HYBRID_STACK];
    let mut top = 1;
    let mut iterations = 0;
    let piece = &mut scratch.coeffs;
    let to_x = |s: f64| a + s * (b - a);
    let tol = settings.tolerance / (b - a);
    while top > 0 {
        top -= 1;
        let (lo, hi) = stack[top];
        piece.clear();
        piece.extend_from_slice(c);
        bernstein::restrict_in_place(piece, lo, hi);
        let v = bernstein::sign_variations(piece);
        if v == 0 {
            if piece[d] == 0.0 {
                return found(to_x(hi), iterations, true);
            }
            continue;
        }
        if piece[0] == 0.0 {
            return found(to_x(lo), iterations, true);
        }
        if v == 1 && (piece[0] > 0.0) != (piece[d] > 0.0) && piece[d] != 0.0 {
            let (x, steps, converged) = illinois(
                piece,
                lo,
                hi,
                tol,
                settings.max_iterations - iterations.min(settings.max_iterations),
            );
            return found(to_x(x), iterations + steps, converged);
        }
        if hi - lo < tol {
            return found(to_x(0.5 * (lo + hi)), iterations, true);
        }
        if iterations >= settings.max_iterations || top + 2 > HYBRID_STACK {
            return found(to_x(lo), iterations, false);
        }
        let mid = 0.5 * (lo + hi);
        stack[top] = (mid, hi);
        stack[top + 1] = (lo, mid);
        top += 2;
        iterations += 1;
    }
    RootResult::miss(iterations)
}

/// Illinois regula falsi for the zero of the Bernstein piece `c` on [lo, hi] (parameters in
/// [0, 1]), with c_0 = p(lo) and c_d = p(hi) of opposite signs. Returns the estimate, the
/// steps taken and whether it converged within `cap` steps.
fn illinois(c: &[f64], lo: f64, hi: f64, tol: f64, cap: u32) -> (f64, u32, bool) {
    let d = c.len() - 1;
    let p = |s: f64| bernstein::eval(c, ((s - lo) / (hi - lo)).clamp(0.0, 1.0));
    let (mut l, mut h) = (lo, hi);
    let (mut fl, mut fh) = (c[0], c[d]);
    let mut previous = f64::NAN;
    let mut side = 0i8;
    for step in 0..cap {
        let x = (l - fl * (h - l) / (fh - fl)).clamp(l, h);
        if h - l < tol {
            return (x, step, true);
        }
        // Successive estimates can agree while one end of the bracket lags far behind, so
        // agreement counts only with a sign change within ±tol of x.
        if (x - previous).abs() < tol {
            let (a, b) = ((x - tol).max(l), (x + tol).min(h));
            let (fa, fb) = (
                if a == l { fl } else { p(a) },
                if b == h { fh } else { p(b) },
            );
            if fa == 0.0 || fb == 0.0 || opposite(fa, fb) {
                return (x, step, true);
            }
        }
        previous = x;
        let fx = p(x);
        if fx == 0.0 {
            return (x, step + 1, true);
        }
        if (fx > 0.0) == (fl > 0.0) {
            l = x;
            fl = fx;
            if side == -1 {
                fh *= 0.5;
            }
            side = -1;
        } else {
            h = x;
            fh = fx;
            if side == 1 {
                fl *= 0.5;
            }
            side = 1;
        }
    }
    (l - fl * (h - l) / (fh - fl), cap, false)
}

/// Fixed-step sign marching, the baseline: p sampled at a + k (b - a)/N, k = 0..=N; at the
/// first sign change (or zero sample) one secant step between the two samples gives the
/// estimate. Iterations are the steps taken. Zeros closer together than a step, and even
/// zeros, are missed; the error of a simple zero is O(step²) once the step resolves it.
pub fn sign_marching(c: &[f64], a: f64, b: f64, steps: u32) -> RootResult {
    let n = steps.max(1);
    let mut previous = c[0];
    if previous == 0.0 {
        return found(a, 0, true);
    }
    let mut s0 = 0.0;
    for k in 1..=n {
        let s = f64::from(k) / f64::from(n);
        let value = bernstein::eval(c, s);
        if value == 0.0 {
            return found(a + s * (b - a), k, true);
        }
        if (value > 0.0) != (previous > 0.0) {
            let x = s0 - previous * (s - s0) / (value - previous);
            return found(a + x * (b - a), k, true);
        }
        previous = value;
        s0 = s;
    }
    RootResult::miss(n)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Bernstein coefficients on [0, 1] of lead · Π (t - r_i) · Π ((t - re)^2 + im^2).
    pub(crate) fn planted(roots: &[f64], complex: &[(f64, f64)], lead: f64) -> Vec<f64> {
        let mut a = vec![lead];
        let mul = |a: &Vec<f64>, f: &[f64]| {
            let mut out = vec![0.0; a.len() + f.len() - 1];
            for (i, x) in a.iter().enumerate() {
                for (j, y) in f.iter().enumerate() {
                    out[i + j] += x * y;
                }
            }
            out
        };
        for &r in roots {
            a = mul(&a, &[-r, 1.0]);
        }
        for &(re, im) in complex {
            a = mul(&a, &[re * re + im * im, -2.0 * re, 1.0]);
        }
        bernstein::from_power(&a)
    }

    fn settings(finder: RootFinder) -> RootSettings {
        RootSettings {
            finder,
            tolerance: 1e-12,
            max_iterations: 2000,
            ..Default::default()
        }
    }

    fn solve(finder: RootFinder, c: &[f64]) -> RootResult {
        smallest_root(c, 0.0, 1.0, &settings(finder), &mut RootScratch::default())
    }

    fn assert_root(finder: RootFinder, c: &[f64], expected: f64, tol: f64, what: &str) {
        let r = solve(finder, c);
        let x = r
            .root
            .unwrap_or_else(|| panic!("{what} ({finder:?}): no root found"));
        assert!(
            (x - expected).abs() <= tol,
            "{what} ({finder:?}): {x} vs {expected} after {} iterations",
            r.iterations
        );
    }

    #[test]
    fn sign_marching_is_coarse_and_misses_close_pairs() {
        // A simple root: found, to O(step²) by the final secant step.
        let c = planted(&[0.3137, 0.8], &[(0.5, 0.4)], 1.0);
        let r = sign_marching(&c, 0.0, 1.0, 64);
        let x = r.root.expect("found");
        assert!(
            (x - 0.3137).abs() < 1e-3 && (x - 0.3137).abs() > 1e-12,
            "{x}"
        );
        assert_eq!(r.iterations, 21, "stops at the step past the root");
        // Two roots 0.004 apart between samples: no sign change between any two samples, so
        // marching sees nothing while the exact finders find the first.
        let pair = planted(&[0.5031, 0.5071], &[(0.2, 0.3)], 1.0);
        assert_eq!(sign_marching(&pair, 0.0, 1.0, 64).root, None);
        for finder in RootFinder::EXACT {
            assert_root(finder, &pair, 0.5031, 1e-10, "close pair");
        }
        // With steps finer than the gap it is found.
        let fine = sign_marching(&pair, 0.0, 1.0, 1024).root.expect("resolved");
        assert!((fine - 0.5031).abs() < 1e-4);
    }

    #[test]
    fn hybrid_counts_its_work_and_respects_the_cap() {
        let c = planted(&[0.2, 0.21, 0.6], &[(0.4, 0.1)], 1.0);
        let mut scratch = RootScratch::default();
        let r = hybrid(&c, 0.0, 1.0, &settings(RootFinder::Hybrid), &mut scratch);
        assert!((r.root.expect("root") - 0.2).abs() < 1e-10 && r.converged);
        assert!(
            r.iterations > 3,
            "isolation needs subdivisions: {}",
            r.iterations
        );
        let capped = RootSettings {
            max_iterations: 2,
            ..settings(RootFinder::Hybrid)
        };
        let r = hybrid(&c, 0.0, 1.0, &capped, &mut scratch);
        assert!(!r.converged && r.iterations <= 2);
    }

    #[test]
    fn planted_roots() {
        for finder in RootFinder::EXACT {
            // Simple roots: the smallest is found to the tolerance (plus rounding ~1e-15).
            assert_root(
                finder,
                &planted(&[0.3, 0.6, 0.9], &[], 1.0),
                0.3,
                1e-11,
                "simple",
            );
            assert_root(
                finder,
                &planted(&[0.71], &[(1.5, 0.5)], -2.0),
                0.71,
                1e-11,
                "simple+complex",
            );
            // A triple root: p ≈ (t - r)^3 is below eps·|c| for |t - r| < 1e-5, so only
            // that much accuracy is attainable in f64.
            assert_root(
                finder,
                &planted(&[0.4, 0.4, 0.4, 0.8], &[], 1.0),
                0.4,
                2e-5,
                "triple",
            );
            // A double root has no sign change: sign-based finders may see it (the polygon
            // changes sign near it until refinement removes that) or miss it, as a ray that
            // touches a surface tangentially (DESIGN §1.5). Either is acceptable; any other
            // answer is wrong.
            let r = solve(finder, &planted(&[0.5, 0.5, 0.8], &[], 1.0));
            let x = r.root.expect("at least the simple root at 0.8");
            assert!(
                (x - 0.5).abs() < 1e-6 || (x - 0.8).abs() < 1e-11,
                "double ({finder:?}): {x}"
            );
            let r = solve(finder, &planted(&[0.5, 0.5], &[(2.0, 1.0)], 1.0));
            assert!(
                r.root.is_none_or(|x| (x - 0.5).abs() < 1e-6),
                "double alone ({finder:?}): {r:?}"
            );
            // Clustered: 0.5 and 0.5 + 1e-6, the smaller one must come first.
            assert_root(
                finder,
                &planted(&[0.5, 0.500001, 0.9], &[], 1.0),
                0.5,
                1e-10,
                "clustered",
            );
            // Roots at either end of the interval.
            assert_root(
                finder,
                &planted(&[0.0, 0.6], &[(0.2, 0.3)], 1.0),
                0.0,
                0.0,
                "left end",
            );
            assert_root(
                finder,
                &planted(&[1.0], &[(0.4, 0.2)], 1.0),
                1.0,
                1e-12,
                "right end",
            );
            // (t - 1)(t - 1.5): p(1) rounds to exactly 0, so this tests the end rule itself.
            assert_root(
                finder,
                &planted(&[1.0, 1.5], &[], 1.0),
                1.0,
                1e-12,
                "right end, no sign change before",
            );
            // No root in [0, 1].
            assert_eq!(
                solve(finder, &planted(&[-0.2, 1.4], &[], 1.0)).root,
                None,
                "no root"
            );
            assert_eq!(
                solve(finder, &planted(&[], &[(0.5, 0.3), (0.2, 0.4)], 1.0)).root,
                None
            );
            // A complex pair close to the real axis before a real root: the early polygon
            // changes sign near 0.3, later refinement must remove that and find 0.7.
            assert_root(
                finder,
                &planted(&[0.7], &[(0.3, 1e-3)], 1.0),
                0.7,
                1e-11,
                "near-real complex pair",
            );
            assert_eq!(
                solve(finder, &planted(&[], &[(0.3, 1e-3)], 1.0)).root,
                None,
                "complex pair alone"
            );
        }
    }

    #[test]
    fn close_successive_estimates_off_the_zero_are_not_accepted() {
        // A Kummer-quartic ray polynomial (gallery view, 40x40, pixel (11, 7)) on which two
        // successive knots agreed to 9e-12 while 1.3e-6 (in w) from the zero.
        let c = [
            13.937342633681414,
            3.5599715147150026,
            -1.502402409372819,
            -11.257068276076845,
            -10.554700777436752,
        ];
        let (a, b) = (0.19, 0.64);
        // Reference zero by bisection on de Casteljau values.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if bernstein::eval(&c, mid) > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        let z = a + lo * (b - a);
        for finder in RootFinder::EXACT {
            let s = RootSettings {
                finder,
                tolerance: 1e-9,
                max_iterations: 200,
                ..Default::default()
            };
            let r = smallest_root(&c, a, b, &s, &mut RootScratch::default());
            let x = r.root.expect("root");
            assert!((x - z).abs() < 2e-9, "{finder:?}: {x} vs {z}");
        }
    }

    #[test]
    fn root_on_a_subinterval() {
        // Same polynomial, interval [2, 3]: the root 0.25 in [0, 1] maps to 2.25.
        let c = planted(&[0.25, 0.75], &[], 1.0);
        for finder in RootFinder::EXACT {
            let r = smallest_root(&c, 2.0, 3.0, &settings(finder), &mut RootScratch::default());
            assert!((r.root.expect("root") - 2.25).abs() < 1e-11);
        }
    }

    #[test]
    fn iteration_cap_is_reported() {
        let c = planted(&[0.37, 0.8], &[(0.1, 0.5)], 1.0);
        let s = RootSettings {
            finder: RootFinder::KnotInsertion,
            tolerance: 1e-15,
            max_iterations: 2,
            ..Default::default()
        };
        let r = knot_insertion(&c, 0.0, 1.0, &s, &mut RootScratch::default());
        assert!(!r.converged && r.iterations == 2 && r.root.is_some());
    }

    /// Mean convergence order over the asymptotic phase of a trace of estimates of z: with
    /// e_j = |x_j - z|, first = the step after which every error is below 1e-2 and last = the
    /// last step with error above 1e-12 (the f64 rounding floor is near 1e-16), the per-step
    /// order p solves e_last = e_first^(p^(last - first)).
    fn per_step_order(trace: &[f64], z: f64) -> Option<f64> {
        let e: Vec<f64> = trace.iter().map(|x| (x - z).abs()).collect();
        let first = (0..e.len()).find(|&i| e[i..].iter().all(|&x| x < 1e-2))?;
        let last = (first..e.len()).rev().find(|&i| e[i] > 1e-12)?;
        (last >= first + 2)
            .then(|| (e[last].ln() / e[first].ln()).powf(1.0 / (last - first) as f64))
    }

    /// Random monic polynomials of degree d with real roots in [-1, 2] and at least one in
    /// [0, 1], from a fixed-seed generator; yields (Bernstein coefficients, smallest root in [0, 1]).
    fn random_simple_root_cases(d: usize, count: usize, seed: u64) -> Vec<(Vec<f64>, f64)> {
        let mut state = seed;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut cases = Vec::new();
        while cases.len() < count {
            let roots: Vec<f64> = (0..d).map(|_| uniform() * 3.0 - 1.0).collect();
            let z = roots
                .iter()
                .copied()
                .filter(|r| (0.0..=1.0).contains(r))
                .fold(f64::INFINITY, f64::min);
            if z.is_finite() {
                cases.push((planted(&roots, &[], 1.0), z));
            }
        }
        cases
    }

    /// Mørken–Reimers: for a simple zero the error is squared once the d - 1 knots that the
    /// zero's polygon leg averages over have all been replaced by knots near the zero, i.e.
    /// every d - 1 insertions. So the order per cycle of d - 1 insertions is 2, and per
    /// insertion 2^(1/(d-1)). The test measures the median order over 25 random polynomials
    /// per degree and asserts that the cycle order p^(d-1) is at least 1.8.
    #[test]
    fn knot_insertion_converges_quadratically_on_simple_roots() {
        let s = RootSettings {
            finder: RootFinder::KnotInsertion,
            tolerance: 1e-15,
            max_iterations: 500,
            ..Default::default()
        };
        let mut report = Vec::new();
        for d in [2usize, 3, 4, 6, 8, 12] {
            let mut orders: Vec<f64> = random_simple_root_cases(d, 25, 7 + d as u64)
                .iter()
                .filter_map(|(c, z)| {
                    let mut scratch = RootScratch {
                        record_trace: true,
                        ..Default::default()
                    };
                    let r = knot_insertion(c, 0.0, 1.0, &s, &mut scratch);
                    let x = r.root.expect("a simple root in [0, 1]");
                    assert!((x - z).abs() < 1e-11, "d = {d}: {x} vs {z}");
                    per_step_order(&scratch.trace, *z)
                })
                .collect();
            assert!(
                orders.len() >= 15,
                "d = {d}: too few traces long enough to measure"
            );
            orders.sort_by(f64::total_cmp);
            let median = orders[orders.len() / 2];
            let cycle = median.powi(d as i32 - 1);
            report.push(format!(
                "d={d}: per insertion {median:.2}, per {} insertions {cycle:.2}",
                d - 1
            ));
            assert!(cycle >= 1.8, "{report:?}");
        }
        println!("{}", report.join("\n"));
    }
    /// A zero right after a root-free piece with two sign variations: a complex pair close
    /// to the real axis left of the real zero. Subdivision keeps the pair's piece (its
    /// polygon changes sign twice) until it proves empty, and must then go on with the rest.
    #[test]
    fn bezier_goes_on_after_a_root_free_piece() {
        // The last case is ill conditioned (p' at the zero is about 1e-7 of p's scale): f64
        // rounding alone moves its zero by about 1e-9.
        for (re, im, root, tol) in [
            (0.3, 1e-3, 0.35, 1e-10),
            (0.2, 1e-2, 0.25, 1e-10),
            (0.5, 1e-4, 0.5003, 1e-8),
        ] {
            let c = planted(&[root, 0.9], &[(re, im)], 1.0);
            for finder in RootFinder::EXACT {
                assert_root(finder, &c, root, tol, "after a complex pair");
            }
        }
        // Found by the property test below: subdivision without the restart misses here.
        let c = planted(
            &[0.8350107835740282, 1.206653583843894],
            &[(0.3782033310490714, 1e-4), (0.5034362154646297, 1e-4)],
            1.0,
        );
        for finder in RootFinder::EXACT {
            assert_root(finder, &c, 0.8350107835740282, 1e-10, "after two pairs");
        }
        // Found by the property test too: knot insertion overshoots past the zero at 0.308
        // once it is past the pair 0.1999 ± 1e-4 i, its window fills, and it restarts.
        let c = planted(
            &[0.3769490508364802, 0.30787144721065896],
            &[
                (0.1952753179342908, 0.03327176327788897),
                (0.1998896613694694, 1e-4),
            ],
            1.0,
        );
        for finder in RootFinder::EXACT {
            assert_root(
                finder,
                &c,
                0.30787144721065896,
                1e-10,
                "after a near-double pair",
            );
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]

        /// Planted real zeros with complex pairs anywhere: every exact finder returns the
        /// smallest zero in [0, 1] (to 1e-9; clusters and double zeros below).
        #[test]
        fn exact_finders_find_the_smallest_planted_zero(
            roots in proptest::collection::vec(-0.5f64..1.5, 1..6),
            pairs in proptest::collection::vec((0.0f64..1.0, 1e-4f64..0.3), 0..3),
        ) {
            let z = roots.iter().copied().filter(|r| (0.0..=1.0).contains(r)).fold(f64::INFINITY, f64::min);
            // Keep zeros apart (clusters are the next test) and off the ends by 1e-3.
            let mut sorted = roots.clone();
            sorted.sort_by(f64::total_cmp);
            proptest::prop_assume!(sorted.windows(2).all(|w| w[1] - w[0] > 1e-3));
            proptest::prop_assume!(roots.iter().all(|r| (r.abs() > 1e-3) && ((r - 1.0).abs() > 1e-3)));
            let c = planted(&roots, &pairs, 1.0);
            for finder in RootFinder::EXACT {
                let r = solve(finder, &c);
                if z.is_finite() {
                    let x = r.root.unwrap_or(f64::NAN);
                    // f64 rounding of the coefficients alone moves z by up to about
                    // ε Σ|c_k| / |p'(z)|: the bound allows that (×1e3) beyond 1e-9.
                    let slope = bernstein::eval(&bernstein::derivative(&c), z).abs();
                    let bound = 1e-9 + 1e3 * f64::EPSILON * c.iter().map(|v| v.abs()).sum::<f64>() / slope;
                    proptest::prop_assert!((x - z).abs() < bound, "{finder:?}: {x} vs {z} ({r:?})");
                } else {
                    proptest::prop_assert!(r.root.is_none(), "{finder:?}: {r:?} without a zero");
                }
            }
        }

        /// Two zeros 1e-6 apart, and a double zero before a simple one: the first of the pair
        /// is found (to 1e-7: with p' there about 1e-6 of p's scale, f64 rounding moves the
        /// zero by about 1e-9, and the finders stop within their tolerance of a point where p
        /// changes sign); the double zero is found or passed (no sign change there), never
        /// anything else.
        #[test]
        fn exact_finders_on_pairs_and_double_zeros(a in 0.05f64..0.9, gap in 0.02f64..0.09) {
            let pair = planted(&[a, a + 1e-6, 0.97], &[], 1.0);
            let double = planted(&[a, a, a + gap], &[(0.5, 0.2)], 1.0);
            for finder in RootFinder::EXACT {
                let x = solve(finder, &pair).root.unwrap_or(f64::NAN);
                proptest::prop_assert!((x - a).abs() < 1e-7, "{finder:?} pair: {x} vs {a}");
                let x = solve(finder, &double).root.unwrap_or(f64::NAN);
                proptest::prop_assert!(
                    (x - a).abs() < 1e-5 || (x - a - gap).abs() < 1e-9,
                    "{finder:?} double: {x} vs {a} or {}", a + gap
                );
            }
        }
    }
}

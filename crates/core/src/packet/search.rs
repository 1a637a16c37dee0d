//! The packet root search: exact Bézier subdivision on L rays at once, each ray's
//! coefficients in lane arrays with constant indices, masks instead of branches.
//!
//! Per lane it is [`crate::roots::bezier_subdivision`] on [0, 1] (the ray's clip interval,
//! reparametrised): split the current piece [lo, hi] at its control polygon's first zero x by
//! one de Casteljau triangle (which yields both halves); keep the left half if its polygon
//! changes sign, else the right (after a step right whose split was on the polygon's first
//! leg, the next such split goes 7/4 of the way: see [`search_packet`]); stop when successive
//! estimates agree to the tolerance. A
//! piece whose polygon has no sign change holds no zero (convex hull), and the search goes on
//! with the remainder [hi, 1], the ray's coefficients restricted to it by the same triangle,
//! so a lane misses only when [lo, 1] proves empty.
//!
//! Rounding: the coefficients arrive normalised (max |c_k| = 1), so every piece's coefficients
//! stay within 1 in magnitude (de Casteljau takes convex combinations). One lerp
//! a + t (b − a) rounds the difference and the FMA, at most ε/2 · 2M + ε/2 · M for a piece
//! whose coefficients are at most M in magnitude, and a triangle's N − 1 levels carry every
//! earlier level's error through convex combinations, so a triangle adds at most
//! 1.5 (N − 1) ε M < 2N ε M to each coefficient. A lane tracks that bound with the M of each
//! piece it subdivides (near a zero the pieces are small: with M = 1 throughout, 8,656 of
//! the Sarti dodecic's rays at 512² ended unsure, against 5,554); a piece counts as empty only
//! if its coefficients share a sign by more than the bound. When one does not, the lane
//! reports [`LaneStatus::Unsure`] and the caller searches that ray in f64; so an f32 search
//! never turns a sign change of the f64 polynomial into a miss by rounding.

use super::lanes::{Real, Wide, blend_rows, is_set as on, mask as m, pick, wide};

/// How a lane's search ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u8)]
pub enum LaneStatus {
    /// Not a ray (padding of the last packet).
    #[default]
    Idle,
    /// [0, 1] proved empty.
    Miss,
    /// A zero near `x`: within `radius` of it, and right of `lo`.
    Hit,
    /// Rounding could have hidden a zero, or the iteration cap stopped the search: the
    /// caller decides in f64.
    Unsure,
}

/// One lane's answer, in the ray's local parameter s ∈ [0, 1].
#[derive(Clone, Copy, Debug)]
pub struct LaneResult {
    pub status: LaneStatus,
    pub x: f64,
    /// Everything left of `lo` proved empty, except right of `doubt` where it is a number.
    pub lo: f64,
    /// Where the first piece the search declared empty although rounding could not rule a
    /// zero out began (NaN for none). With `defer_doubt` the lane goes on as if such pieces
    /// were empty, and the caller must prove everything from `doubt` on free of zeros in f64
    /// (for a hit, up to its polish bracket) before it takes the answer: not just the doubtful
    /// pieces, because the piece after one starts at a coefficient rounding may have given the
    /// wrong sign, and a zero next to it is then invisible to the rest of the search.
    pub doubt: f64,
    /// How far the zero may be from `x`: the last step, at least the tolerance.
    pub radius: f64,
    pub iterations: u32,
}

impl Default for LaneResult {
    fn default() -> LaneResult {
        LaneResult {
            status: LaneStatus::Idle,
            x: 0.0,
            lo: 0.0,
            doubt: f64::NAN,
            radius: 0.0,
            iterations: 0,
        }
    }
}

impl LaneResult {
    /// Everything left of this proved empty: `lo`, or `doubt` where the search had one.
    pub fn proved_empty_below(&self) -> f64 {
        if self.doubt.is_nan() {
            self.lo
        } else {
            self.doubt.min(self.lo)
        }
    }
}

#[inline(always)]
fn lerp<T: Real, const FMA: bool>(a: T, b: T, t: T) -> T {
    T::fma::<FMA>(t, b - a, a)
}

/// One de Casteljau triangle per lane: the coefficients of each lane's polynomial on
/// [0, t] and on [t, 1], both reparametrised to [0, 1]; on `wide`'s registers where it is
/// given ([`wide`], fetched once outside the caller's loop).
#[inline(always)]
pub fn subdivide<T: Real, const N: usize, const L: usize, const FMA: bool>(
    wide: Option<Wide>,
    mut b: [[T; L]; N],
    t: &[T; L],
) -> ([[T; L]; N], [[T; L]; N]) {
    if let Some(simd) = wide {
        return T::subdivide_wide(simd, b, t);
    }
    let mut left = b;
    // The levels written out (up to the largest packet degree), so that every loop has a
    // constant trip count and LLVM unrolls the triangle: with `for r in 1..N` it kept the
    // loops, and the coefficients in stack memory indexed at run time. Level r leaves
    // b[N - 1 - r] alone from then on, so the triangle ends with the right half in `b`; only
    // the left half's coefficients, each level's b[0], are copied out.
    macro_rules! levels {
        ($($r:literal)*) => {$(
            if $r < N {
                for i in 0..N - $r {
                    for l in 0..L {
                        b[i][l] = lerp::<T, FMA>(b[i][l], b[i + 1][l], t[l]);
                    }
                }
                for l in 0..L {
                    left[$r][l] = b[0][l];
                }
            }
        )*};
    }
    levels!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
    (left, b)
}

/// Whether each lane's coefficients share one sign strictly.
#[inline(always)]
pub(super) fn one_signed<T: Real, const N: usize, const L: usize>(c: &[[T; L]; N]) -> [T::Mask; L] {
    let mut pos = [T::TRUE; L];
    let mut neg = [T::TRUE; L];
    for k in 0..N {
        for l in 0..L {
            pos[l] = pos[l] & m::<T>(c[k][l] > T::ZERO);
            neg[l] = neg[l] & m::<T>(c[k][l] < T::ZERO);
        }
    }
    let mut out = [T::Mask::default(); L];
    for l in 0..L {
        out[l] = pos[l] | neg[l];
    }
    out
}

/// The operations one lane executes in one step of [`search_packet`]'s loop, counted from its
/// source for N = d + 1 coefficients: each compare, select, mask operation (and, or, not),
/// add, subtract, multiply, divide and absolute value counts 1 and a fused multiply-add 2;
/// loads, stores and register moves do not count. (Where a step takes the restart instead of
/// the split, or finishes the lane, the lane still executes all of it: the decisions are
/// masks.)
///
/// - the control polygon's first sign change and smallest and largest |c_k|: 24 per
///   coefficient after the first (a zero test, four sign compares, the change and take
///   masks, three selects, the at-zero update, the found mask, |c_k|, two compares and two
///   selects), 2 for the first;
/// - the split point x and its clamped parameter, stretched after a creeping step: 27;
/// - the lane's decision (converged, capped, empty, doubtful, miss, go on, hit, unsure, the
///   radius and the outputs): 75;
/// - the triangle's parameter and the restart's coefficients: 5 + N;
/// - the de Casteljau triangle: N(N − 1)/2 lerps of a subtraction and an FMA, 1.5 N(N − 1);
/// - the left half's sign test (4N + 1) and its smallest interior |c_k| (3(N − 2));
/// - going left or right, with the doubt's guard (its bound a multiply and an add, and the
///   test of p(x) against it): 27, and 2N selects for the new piece;
/// - the new bounds, error bound, estimate, creeping mask and counter: 24.
///
/// In all 1.5 N² + 32.5 N + 131: 432 at the Barth sextic's N = 7, 807 at the Sarti
/// dodecic's N = 13. The loop's two tests over all lanes (all done; any to subdivide) are
/// per packet, not per lane, and not counted.
pub fn ops_per_lane_step(n: usize) -> u64 {
    let n = n as u64;
    (3 * n * n + 65 * n + 262) / 2
}

/// Searches the L rays of `c` (coefficient k of lane l at `c[k][l]`, normalised, on [0, 1])
/// for their smallest zeros; `live` marks the lanes that hold rays, `tolerance` is per lane
/// (in s). Every lane's answer goes to `out`.
///
/// `defer_doubt`: a piece without a sign change of its polygon, or a left half that keeps
/// one sign, but either not by more than the rounding bound, is passed over as empty and
/// [`LaneResult::doubt`] records where the first such piece began, instead of ending the
/// lane as [`LaneStatus::Unsure`]. Near a simple zero the pieces the search passes over are that
/// small in f32 (about a fifth of the Barth sextic's rays ended so), and proving one piece
/// empty in f64 costs two de Casteljau triangles where searching the ray again in f64 costs
/// the whole search.
#[inline(always)]
pub fn search_packet<T: Real, const N: usize, const L: usize, const FMA: bool>(
    c: &[[T; L]; N],
    live: [bool; L],
    tolerance: [T; L],
    seed: [T; L],
    max_iterations: u32,
    defer_doubt: bool,
    out: &mut [LaneResult; L],
) {
    // Status codes in the float type, so that every lane array has one width.
    const IDLE: f64 = 0.0;
    const MISS: f64 = 1.0;
    const HIT: f64 = 2.0;
    const UNSURE: f64 = 3.0;
    let (miss_code, hit_code, unsure_code) =
        (T::from_f64(MISS), T::from_f64(HIT), T::from_f64(UNSURE));
    let zero_mask = T::Mask::default();
    let d = N - 1;
    let inv_d = T::ONE / T::from_usize(d);
    let half = T::ONE / T::from_usize(2);
    let d_f = T::from_usize(d);
    let eps = T::EPSILON;
    let cap = T::from_f64(f64::from(max_iterations));
    let start_error = T::from_usize(2) * eps;
    let step_error = T::from_usize(2 * N) * eps;
    let wide = wide::<T, L>();
    let mut piece = *c;
    let mut lo = [T::ZERO; L];
    let mut hi = [T::ONE; L];
    let mut previous = [T::ZERO; L];
    let mut has_previous = [zero_mask; L];
    let mut error = [start_error; L];
    let mut iterations = [T::ZERO; L];
    let mut done = [zero_mask; L];
    let mut status = [T::from_f64(IDLE); L];
    let mut x_out = [T::ZERO; L];
    let mut radius = [T::ZERO; L];
    let mut doubt = [T::from_f64(f64::NAN); L];
    let mut deferred = [zero_mask; L];
    let mut doubted = [zero_mask; L];
    let defer = m::<T>(defer_doubt);
    // A seed in (0, 1) (a neighbour's root) is the first split point instead of the
    // polygon's first zero: any split point keeps the search exact, a good one saves steps.
    let mut seeded = [zero_mask; L];
    // The lane's last step split at its polygon's first zero on the first leg (k = 1) and went
    // right past an empty left half: see the stretched split below.
    let mut crept = [zero_mask; L];
    for l in 0..L {
        done[l] = m::<T>(!live[l]);
        seeded[l] = m::<T>(seed[l] > eps) & m::<T>(seed[l] < T::ONE - eps);
    }
    loop {
        if done.iter().all(|&x| on::<T>(x)) {
            break;
        }
        // The control polygon's first zero: the smallest k with c_k = 0 or c_{k-1} c_k < 0,
        // and the smallest |c_k| (for the emptiness bound).
        let mut found = [zero_mask; L];
        let mut at_zero = [zero_mask; L];
        let mut k_sel = [T::ZERO; L];
        let mut before = [T::ZERO; L];
        let mut at = [T::ZERO; L];
        let mut min_abs = [T::ZERO; L];
        let mut max_abs = [T::ZERO; L];
        for l in 0..L {
            let z = m::<T>(piece[0][l] == T::ZERO);
            found[l] = z;
            at_zero[l] = z;
            min_abs[l] = piece[0][l].abs();
            max_abs[l] = min_abs[l];
        }
        for k in 1..N {
            let kf = T::from_usize(k);
            for l in 0..L {
                let (p, q) = (piece[k - 1][l], piece[k][l]);
                let z = m::<T>(q == T::ZERO);
                let change = (m::<T>(p < T::ZERO) & m::<T>(q > T::ZERO))
                    | (m::<T>(p > T::ZERO) & m::<T>(q < T::ZERO));
                let take = !found[l] & (z | change);
                k_sel[l] = pick(take, kf, k_sel[l]);
                before[l] = pick(take, p, before[l]);
                at[l] = pick(take, q, at[l]);
                at_zero[l] = (take & z) | (!take & at_zero[l]);
                found[l] = found[l] | take;
                let a = q.abs();
                min_abs[l] = pick(m::<T>(a < min_abs[l]), a, min_abs[l]);
                max_abs[l] = pick(m::<T>(a > max_abs[l]), a, max_abs[l]);
            }
        }
        // x = τ_k - c_k (τ_k - τ_{k-1}) / (c_k - c_{k-1}), τ_k = k/d in the piece.
        let mut x = [T::ZERO; L];
        let mut s = [T::ZERO; L];
        let mut width = [T::ZERO; L];
        let mut stretched = [zero_mask; L];
        for l in 0..L {
            let frac = pick(at_zero[l], T::ZERO, at[l] / (at[l] - before[l]));
            let hi_t = k_sel[l] * inv_d;
            let lo_t = pick(
                m::<T>(k_sel[l] > T::ZERO),
                (k_sel[l] - T::ONE) * inv_d,
                T::ZERO,
            );
            let local = (k_sel[l] - frac) * inv_d;
            let local = pick(
                m::<T>(local < lo_t),
                lo_t,
                pick(m::<T>(local > hi_t), hi_t, local),
            );
            width[l] = hi[l] - lo[l];
            x[l] = T::fma::<FMA>(width[l], local, lo[l]);
            // The first leg's zero is a Newton step from lo. Where the last step was one too,
            // and its left half proved empty, the lane may be creeping toward a zero of even
            // multiplicity or a near-tangency, where Newton's steps shrink by about 1/2: the
            // split goes 7/4 of the way instead (the error shrinks by 1/8 a step at a double
            // zero; twice the way would land on it, where the left half's emptiness is
            // undecidable in rounding). Any split point keeps the search exact, and this one
            // is not an estimate of the zero.
            stretched[l] = crept[l] & m::<T>(k_sel[l] == T::ONE);
            let far = local * T::from_f64(1.75);
            let local = pick(stretched[l], pick(m::<T>(far > half), half, far), local);
            s[l] = pick(
                m::<T>(local < eps),
                eps,
                pick(m::<T>(local > T::ONE - eps), T::ONE - eps, local),
            );
        }
        // Decide each lane: done (with its status), restart on [hi, 1], or split at x. All
        // lanes evaluate every condition on masks of the float's width, so this stays
        // vector code.
        let mut restart = [zero_mask; L];
        let mut split = [zero_mask; L];
        let mut seeded_now = [zero_mask; L];
        for l in 0..L {
            let active = !done[l];
            let step = (x[l] - previous[l]).abs();
            let seeding = seeded[l] & found[l] & m::<T>(k_sel[l] > T::ZERO);
            seeded_now[l] = seeding;
            let converged = ((has_previous[l] & m::<T>(step < tolerance[l]))
                | m::<T>(width[l] < tolerance[l]))
                & !seeding;
            let capped = m::<T>(iterations[l] >= cap);
            let empty = !found[l];
            let doubtful_empty = empty & m::<T>(min_abs[l] <= error[l]);
            // Deferred, a doubtful empty piece [lo, hi] counts as empty and joins the doubt.
            let deferred_empty = active & doubtful_empty & defer;
            doubt[l] = pick(deferred_empty & !doubted[l], lo[l], doubt[l]);
            doubted[l] = doubted[l] | deferred_empty;
            let unsure_empty = doubtful_empty & !defer;
            let miss = empty & !unsure_empty & m::<T>(hi[l] >= T::ONE);
            let go_on = empty & !unsure_empty & !miss;
            let zero_left = found[l] & m::<T>(k_sel[l] == T::ZERO);
            let searching = found[l] & !zero_left;
            let conv_hit = searching & converged;
            let zero_right = searching & !converged & m::<T>(k_sel[l] == d_f) & at_zero[l];
            let split_on = searching & !converged & !zero_right;
            let unsure = unsure_empty | ((split_on | go_on) & capped);
            let hit = zero_left | conv_hit | zero_right;
            let finish = active & (unsure | miss | hit);
            restart[l] = active & go_on & !capped;
            split[l] = active & split_on & !capped;
            let r = pick(
                has_previous[l] & m::<T>(step > tolerance[l]),
                step,
                tolerance[l],
            );
            let r = pick(m::<T>(width[l] < r), width[l], r);
            let xv = pick(zero_left, lo[l], pick(zero_right, hi[l], x[l]));
            let code = pick(hit, hit_code, pick(miss, miss_code, unsure_code));
            status[l] = pick(finish, code, status[l]);
            x_out[l] = pick(finish, pick(unsure_empty, lo[l], xv), x_out[l]);
            radius[l] = pick(finish & conv_hit, r, radius[l]);
            done[l] = done[l] | finish;
        }
        if !restart.iter().chain(split.iter()).any(|&x| on::<T>(x)) {
            continue;
        }
        // One de Casteljau triangle per lane: the restart lanes subdivide the ray at hi (a
        // hair to the left, so that rounding of hi never skips a sliver), the split lanes
        // their piece at x.
        let mut t = [T::ZERO; L];
        let mut b = piece;
        for l in 0..L {
            let back = hi[l] - T::from_usize(4) * eps;
            t[l] = pick(
                restart[l],
                pick(m::<T>(back > T::ZERO), back, T::ZERO),
                pick(seeded_now[l], seed[l], s[l]),
            );
        }
        blend_rows(wide, &restart, c, &mut b);
        let (left, right) = subdivide::<T, N, L, FMA>(wide, b, &t);
        // Go right past a left half whose polygon keeps one sign (the classical rule: no
        // sign change, no zero); its last coefficient p(x) = 0 keeps the left half.
        // Going right declares the left half empty, so it is guarded like every emptiness
        // decision: its interior coefficients must share the sign by more than the rounding
        // bound after this triangle, else the lane is unsure (f32 rounding flipped the dip
        // between two roots 1e-4 apart, and the search returned the far one). The end
        // coefficients are p(lo) and p(x): a zero that rounding hides next to p(lo) the
        // search has passed already, and one next to p(x) is guarded below. (The f64 retry
        // of an unsure lane makes its first split at the lane's `lo`; any split point keeps
        // a search exact, and left of `lo` this one found nothing.)
        let left_signed = one_signed(&left);
        let mut left_min = [T::ONE; L];
        for k in 1..N - 1 {
            for l in 0..L {
                let a = left[k][l].abs();
                left_min[l] = pick(m::<T>(a < left_min[l]), a, left_min[l]);
            }
        }
        let mut keep_left = [zero_mask; L];
        let mut take_right = [zero_mask; L];
        let mut split_error = [T::ZERO; L];
        for l in 0..L {
            split_error[l] = error[l] + step_error * max_abs[l];
            // p(x), where the search goes on from, may have the wrong sign too, and a zero
            // that rounding hides next to it would be invisible to the rest of the search,
            // which goes on to the next sign change it sees. In f32 that is a doubt (f64 then
            // proves the span up to the answer's bracket empty, which holds where the search
            // found this zero after all); in f64 it is left to rounding, as in the reference's
            // finders.
            let end_doubtful = defer & m::<T>(left[N - 1][l].abs() <= split_error[l]);
            let doubtful =
                split[l] & left_signed[l] & (m::<T>(left_min[l] <= split_error[l]) | end_doubtful);
            deferred[l] = doubtful & defer;
            doubt[l] = pick(deferred[l] & !doubted[l], lo[l], doubt[l]);
            doubted[l] = doubted[l] | deferred[l];
            let unsure_left = doubtful & !defer;
            keep_left[l] = split[l] & !left_signed[l];
            take_right[l] = restart[l] | (split[l] & left_signed[l] & !unsure_left);
            status[l] = pick(unsure_left, unsure_code, status[l]);
            x_out[l] = pick(unsure_left, lo[l], x_out[l]);
            done[l] = done[l] | unsure_left;
            split[l] = split[l] & !unsure_left;
        }
        blend_rows(wide, &take_right, &right, &mut piece);
        blend_rows(wide, &keep_left, &left, &mut piece);
        for l in 0..L {
            let split_at = T::fma::<FMA>(width[l], t[l], lo[l]);
            let new_lo = pick(restart[l], t[l], split_at);
            lo[l] = pick(take_right[l], new_lo, lo[l]);
            hi[l] = pick(restart[l], T::ONE, pick(keep_left[l], split_at, hi[l]));
            error[l] = pick(
                restart[l],
                start_error + step_error,
                pick(split[l], split_error[l], error[l]),
            );
            let estimated = split[l] & !seeded_now[l] & !stretched[l];
            crept[l] = split[l] & take_right[l] & !seeded_now[l] & m::<T>(k_sel[l] == T::ONE);
            previous[l] = pick(estimated, x[l], previous[l]);
            has_previous[l] = !restart[l] & (estimated | has_previous[l]);
            seeded[l] = T::Mask::default();
            iterations[l] = pick(restart[l] | split[l], iterations[l] + T::ONE, iterations[l]);
        }
    }
    for l in 0..L {
        let code = status[l].to_f64();
        out[l] = LaneResult {
            status: if code == MISS {
                LaneStatus::Miss
            } else if code == HIT {
                LaneStatus::Hit
            } else if code == UNSURE {
                LaneStatus::Unsure
            } else {
                LaneStatus::Idle
            },
            x: x_out[l].to_f64(),
            lo: lo[l].to_f64(),
            doubt: doubt[l].to_f64(),
            radius: radius[l].to_f64(),
            iterations: iterations[l].to_f64() as u32,
        };
    }
}

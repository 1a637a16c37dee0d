//! The f64 polish of the packet search's hits: safeguarded Newton on the ray's f64
//! polynomial inside a bracket around the packet's estimate.
//!
//! [`polish`] is the one-ray version, kept as the reference the lanes are tested against;
//! [`PolishRays`], what the frame runs, does it on L rays at once in f64 lanes
//! (the ray's scaled Bernstein coefficients in lane arrays with constant indices, the degree a
//! const parameter). Each lane does the one-ray version's operations in its order, Horner's
//! steps fused where the level has FMA (the one-ray version's `FMA`: the Sarti dodecic's
//! polish, a chain of dependent steps, took 12% less than with a multiply and an add), with
//! selects where that takes a branch, so a lane's answer is the same bits; the
//! test `lane_polish_is_the_one_ray_polish` checks it at every instruction set.
//!
//! The power (1 - s)^d of the Horner form is [`crate::shade::pow_int`], the
//! square-and-multiply of compiler-builtins' `__powidf2` written out, so that both versions
//! take the same products whatever `powi` lowers to on a target.

use super::lanes::{self, LaneKernel, Real, SimdLevel, pick, select_bits};
use super::search::LaneResult;
use super::{MAX_PACKET_DEGREE, Queue};
#[cfg(test)]
use crate::shade::pow_int;

#[cfg(test)]
/// p(s) = Σ a_k s^k (1 - s)^(d - k) for a_k = c_k C(d, k) (binomials folded in), by Horner
/// in s / (1 - s) for s ≤ 1/2 and in (1 - s) / s above: O(d), and as accurate as de
/// Casteljau's O(d²) on [0, 1] up to a factor of the degree. Horner's steps are fused
/// multiply-adds where `FMA`.
fn horner_bernstein<const FMA: bool>(a: &[f64], s: f64) -> f64 {
    let d = a.len() - 1;
    if s <= 0.5 {
        let r = s / (1.0 - s);
        let mut acc = a[d];
        for k in (0..d).rev() {
            acc = f64::fma::<FMA>(acc, r, a[k]);
        }
        acc * pow_int(1.0 - s, d as u32)
    } else {
        let r = (1.0 - s) / s;
        let mut acc = a[0];
        for &x in &a[1..] {
            acc = f64::fma::<FMA>(acc, r, x);
        }
        acc * pow_int(s, d as u32)
    }
}

/// C(n, k) for n, k ≤ 16 (Pascal's triangle, exact in f64).
const BINOMIALS: [[f64; MAX_PACKET_DEGREE + 1]; MAX_PACKET_DEGREE + 1] = {
    let mut t = [[0.0; MAX_PACKET_DEGREE + 1]; MAX_PACKET_DEGREE + 1];
    let mut n = 0;
    while n <= MAX_PACKET_DEGREE {
        t[n][0] = 1.0;
        let mut k = 1;
        while k <= n {
            t[n][k] = t[n - 1][k - 1] + if k < n { t[n - 1][k] } else { 0.0 };
            k += 1;
        }
        n += 1;
    }
    t
};

#[cfg(test)]
/// A ray polynomial and its derivative ready for [`horner_bernstein`].
struct ScaledBernstein {
    value: [f64; MAX_PACKET_DEGREE + 1],
    slope: [f64; MAX_PACKET_DEGREE],
    n: usize,
}

#[cfg(test)]
impl ScaledBernstein {
    fn new(c: &[f64]) -> ScaledBernstein {
        let n = c.len();
        let d = n - 1;
        let mut out = ScaledBernstein {
            value: [0.0; MAX_PACKET_DEGREE + 1],
            slope: [0.0; MAX_PACKET_DEGREE],
            n,
        };
        for k in 0..n {
            out.value[k] = c[k] * BINOMIALS[d][k];
        }
        // p' = d Σ (c_{k+1} - c_k) B_k^{d-1}.
        for k in 0..d {
            out.slope[k] = d as f64 * (c[k + 1] - c[k]) * BINOMIALS[d - 1][k];
        }
        out
    }

    fn eval<const FMA: bool>(&self, s: f64) -> f64 {
        horner_bernstein::<FMA>(&self.value[..self.n], s)
    }

    fn eval_with_derivative<const FMA: bool>(&self, s: f64) -> (f64, f64) {
        (
            self.eval::<FMA>(s),
            horner_bernstein::<FMA>(&self.slope[..self.n - 1], s),
        )
    }
}

/// Most steps of [`polish`].
const POLISH_STEPS: u32 = 60;

#[cfg(test)]
/// [`polish`] fused as the frame's lanes are at `level` ([`SimdLevel::fuses`]).
pub(super) fn polish_at(
    level: SimdLevel,
    c: &[f64],
    res: LaneResult,
    tolerance: f64,
) -> Option<(f64, u32)> {
    if level.fuses() {
        polish::<true>(c, res, tolerance)
    } else {
        polish::<false>(c, res, tolerance)
    }
}

#[cfg(test)]
/// Refines the packet's estimate in f64: a bracket around it (left of it the search proved
/// the ray empty) must show a sign change of the f64 polynomial; then Newton steps,
/// bisection where one would leave the bracket, until a step or the bracket is below
/// `tolerance` (in s). `None` when the bracket shows no sign change.
pub(super) fn polish<const FMA: bool>(
    c: &[f64],
    res: LaneResult,
    tolerance: f64,
) -> Option<(f64, u32)> {
    let (mut l, mut h) = bracket(&res);
    let p = ScaledBernstein::new(c);
    let pl = p.eval::<FMA>(l);
    if pl == 0.0 {
        return Some((l, 0));
    }
    let ph = p.eval::<FMA>(h);
    if ph == 0.0 && l == res.x {
        return Some((h, 0));
    }
    if (pl > 0.0) == (ph > 0.0) && ph != 0.0 {
        return None;
    }
    let left_positive = pl > 0.0;
    let mut x = res.x.clamp(l, h);
    for step in 1..=POLISH_STEPS {
        let (value, slope) = p.eval_with_derivative::<FMA>(x);
        if value == 0.0 {
            return Some((x, step));
        }
        if (value > 0.0) == left_positive {
            l = x;
        } else {
            h = x;
        }
        let newton = x - value / slope;
        let next = if slope != 0.0 && newton > l && newton < h {
            newton
        } else {
            0.5 * (l + h)
        };
        if (next - x).abs() < 0.5 * tolerance || h - l < tolerance {
            return Some((next.clamp(l, h), step));
        }
        x = next;
    }
    Some((x, POLISH_STEPS))
}

/// The polish's bracket around a packet answer: its radius and a margin of f32 rounding on
/// either side, no further left than `lo` (left of it the search proved the ray empty).
pub(super) fn bracket(res: &LaneResult) -> (f64, f64) {
    let margin = 64.0 * f64::from(f32::EPSILON);
    let slack = 4.0 * res.radius + margin;
    let l = (res.x - slack).max(res.lo - margin).max(0.0);
    (l, (res.x + slack).min(1.0))
}

/// Hits to polish: the queued ray's index in `queue`,
/// the packet's answer and the tolerance in s; each answer goes to `out` in order, as
/// [`polish`] gives it.
pub(super) struct PolishRays<'a, const N: usize> {
    pub queue: Queue<'a>,
    pub hits: &'a [(usize, LaneResult, f64)],
    pub out: &'a mut [Option<(f64, u32)>],
}

impl<const N: usize> LaneKernel for PolishRays<'_, N> {
    type Output = ();
    // At AVX-512 (8 f64 lanes) the polish stage took 6–11% less than at AVX2 up to degree 8
    // (Barth sextic, heart, Chmutov octic, torus) and 10% (Barth decic) to 39% (Sarti
    // dodecic) more above it, where LLVM keeps the coefficient loops rolled.
    const WIDE: bool = N <= 9;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        polish_lanes::<N, L64, FMA>(self);
    }
}

/// Runs [`PolishRays`] for rays of `n` coefficients at `level`.
pub(super) fn polish_rays(
    level: SimdLevel,
    n: usize,
    queue: Queue<'_>,
    hits: &[(usize, LaneResult, f64)],
    out: &mut [Option<(f64, u32)>],
) {
    dispatch_by_degree!(level, n, N => PolishRays::<N> { queue, hits, out })
}

/// A lane mask of f64's width (all ones or none), so that masks and values share vector
/// registers of one shape: with `bool` lanes LLVM packed every compare to bytes and back,
/// and kept much of the loop scalar.
type Mask = <f64 as Real>::Mask;

#[inline(always)]
fn mask(c: bool) -> Mask {
    lanes::mask::<f64>(c)
}

/// `x.clamp(lo, hi)` without its assertion (a finished lane's bracket may be anything).
#[inline(always)]
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    pick(mask(x < lo), lo, pick(mask(x > hi), hi, x))
}

/// [`horner_bernstein`] per lane, on the scaled coefficients `a` (a slice of a length known
/// where this inlines, so the loops unroll).
#[inline(always)]
fn horner_lanes<const L: usize, const FMA: bool>(a: &[[f64; L]], s: &[f64; L]) -> [f64; L] {
    let d = a.len() - 1;
    let mut low = [0; L];
    let mut r = [0.0; L];
    let mut base = [0.0; L];
    let mut acc = [0.0; L];
    for l in 0..L {
        low[l] = mask(s[l] <= 0.5);
        let one_minus = 1.0 - s[l];
        base[l] = pick(low[l], one_minus, s[l]);
        r[l] = pick(low[l], s[l], one_minus) / base[l];
        acc[l] = pick(low[l], a[d][l], a[0][l]);
    }
    for k in 1..=d {
        // Both rows whole, then a select by bits (`select_bits`): with `pick` the Sarti
        // dodecic's loop (d = 12, not unrolled) loaded each lane's term from a selected
        // address.
        let (forward, backward) = (a[k], a[d - k]);
        for l in 0..L {
            acc[l] = f64::fma::<FMA>(acc[l], r[l], select_bits(low[l], backward[l], forward[l]));
        }
    }
    // `pow_int` on all lanes at once: the same products per lane.
    let power = crate::shade::pow_int_lanes(base, d as u32);
    for l in 0..L {
        acc[l] *= power[l];
    }
    acc
}

#[inline(always)]
fn polish_lanes<const N: usize, const L: usize, const FMA: bool>(k: PolishRays<'_, N>) {
    // The slope's d coefficients live in the first d rows of an N-row array, so that one
    // const parameter sizes both.
    let d = N - 1;
    for (hits, out) in k.hits.chunks(L).zip(k.out.chunks_mut(L)) {
        let count = hits.len();
        let mut value = [[0.0f64; L]; N];
        let mut slope = [[0.0f64; L]; N];
        let mut x0 = [0.0; L];
        let mut lo = [0.0; L];
        let mut hi = [0.0; L];
        let mut tolerance = [0.0; L];
        // Padding lanes repeat the first hit, so that they compute on sane numbers.
        let hit = |l: usize| hits[if l < count { l } else { 0 }];
        let c = k.queue.lanes::<N, L>(&std::array::from_fn(|l| hit(l).0));
        for l in 0..L {
            let (_, res, tol) = hit(l);
            (lo[l], hi[l]) = bracket(&res);
            x0[l] = res.x;
            tolerance[l] = tol;
        }
        // The scaled coefficients with the lanes inner, so that they are vector products:
        // computed lane by lane while gathering they were scalar code, and the Sarti
        // dodecic's polish took a tenth longer.
        for j in 0..N {
            for l in 0..L {
                value[j][l] = c[j][l] * BINOMIALS[d][j];
            }
        }
        for j in 0..d {
            for l in 0..L {
                slope[j][l] = d as f64 * (c[j + 1][l] - c[j][l]) * BINOMIALS[d - 1][j];
            }
        }
        let pl = horner_lanes::<L, FMA>(&value, &lo);
        let ph = horner_lanes::<L, FMA>(&value, &hi);
        // Per lane: done, with an answer (`found`: `answer` after `steps`) or without one
        // (no sign change); a lane that runs out of steps answers where it is.
        let mut done = [0; L];
        let mut found = [0; L];
        let mut answer = [0.0; L];
        let mut steps = [0.0; L];
        let mut left_positive = [0; L];
        let mut x = [0.0; L];
        for l in 0..L {
            let at_lo = mask(pl[l] == 0.0);
            let at_hi = !at_lo & mask(ph[l] == 0.0 && lo[l] == x0[l]);
            let no_change = !at_lo & !at_hi & mask((pl[l] > 0.0) == (ph[l] > 0.0) && ph[l] != 0.0);
            found[l] = at_lo | at_hi;
            answer[l] = pick(at_lo, lo[l], hi[l]);
            done[l] = found[l] | no_change;
            left_positive[l] = mask(pl[l] > 0.0);
            x[l] = clamp(x0[l], lo[l], hi[l]);
        }
        for step in 1..=POLISH_STEPS {
            if done[..count].iter().all(|&d| d != 0) {
                break;
            }
            let v = horner_lanes::<L, FMA>(&value, &x);
            let sl = horner_lanes::<L, FMA>(&slope[..d], &x);
            let step_f = f64::from(step);
            for l in 0..L {
                let zero = mask(v[l] == 0.0);
                // (v > 0) == left_positive.
                let left = !(mask(v[l] > 0.0) ^ left_positive[l]);
                lo[l] = pick(left, x[l], lo[l]);
                hi[l] = pick(left, hi[l], x[l]);
                let newton = x[l] - v[l] / sl[l];
                let next = pick(
                    mask(sl[l] != 0.0) & mask(newton > lo[l]) & mask(newton < hi[l]),
                    newton,
                    0.5 * (lo[l] + hi[l]),
                );
                let settled = mask((next - x[l]).abs() < 0.5 * tolerance[l])
                    | mask(hi[l] - lo[l] < tolerance[l]);
                let at_zero = !done[l] & zero;
                let at_settled = !done[l] & !zero & settled;
                answer[l] = pick(
                    at_zero,
                    x[l],
                    pick(at_settled, clamp(next, lo[l], hi[l]), answer[l]),
                );
                steps[l] = pick(at_zero | at_settled, step_f, steps[l]);
                found[l] |= at_zero | at_settled;
                done[l] |= at_zero | at_settled;
                x[l] = next;
            }
        }
        for l in 0..count {
            out[l] = if done[l] == 0 {
                Some((x[l], POLISH_STEPS))
            } else if found[l] != 0 {
                Some((answer[l], steps[l] as u32))
            } else {
                None
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::search::LaneStatus;
    use super::*;

    /// Random rays with zeros planted in [0, 1], packet answers near those zeros (on either
    /// side, with various radii and left bounds, some a bracket without a sign change),
    /// polished one ray at a time and in lanes at every instruction set this CPU has: the
    /// same answers to the bit, steps included.
    #[test]
    fn lane_polish_is_the_one_ray_polish() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut outcomes = [0usize; 3];
        for n in 2..=MAX_PACKET_DEGREE + 1 {
            let d = n - 1;
            let mut queue = Vec::new();
            let mut hits = Vec::new();
            for ray in 0..61 {
                // p(s) = Π (s - z_i) · (1 + s²)^(…) in power form, to Bernstein by
                // c_k = Σ_{i ≤ k} C(k, i) / C(d, i) a_i.
                let zeros: Vec<f64> = (0..d.min(3)).map(|_| uniform()).collect();
                let mut power = vec![0.0; n];
                power[0] = 1.0;
                let mut degree = 0;
                let times = |power: &mut Vec<f64>, r: f64, q: f64, degree: &mut usize| {
                    // multiply by (s² + r s + q) or, for q = NaN, by (s - r)
                    let linear = q.is_nan();
                    let add = if linear { 1 } else { 2 };
                    for k in (0..=*degree + add).rev() {
                        let mut v = 0.0;
                        if linear {
                            if k >= 1 {
                                v += power[k - 1];
                            }
                            if k <= *degree {
                                v -= r * power[k];
                            }
                        } else {
                            if k >= 2 {
                                v += power[k - 2];
                            }
                            if k >= 1 && k - 1 <= *degree {
                                v += r * power[k - 1];
                            }
                            if k <= *degree {
                                v += q * power[k];
                            }
                        }
                        power[k] = v;
                    }
                    *degree += add;
                };
                for &z in &zeros {
                    times(&mut power, z, f64::NAN, &mut degree);
                }
                while degree + 2 <= d {
                    times(&mut power, uniform() - 0.5, 0.3 + uniform(), &mut degree);
                }
                if degree < d {
                    times(&mut power, -2.0 - uniform(), f64::NAN, &mut degree);
                }
                let c: Vec<f64> = (0..n)
                    .map(|k| {
                        (0..=k)
                            .map(|i| BINOMIALS[k][i] / BINOMIALS[d][i] * power[i])
                            .sum::<f64>()
                    })
                    .collect();
                let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                queue.extend(c.iter().map(|x| x / scale));
                let z = zeros.iter().copied().fold(1.0, f64::min);
                let offset = (uniform() - 0.5) * [1e-7, 1e-5, 1e-3, 0.05][ray % 4];
                let x = (z + offset).clamp(0.0, 1.0);
                let res = LaneResult {
                    status: LaneStatus::Hit,
                    x,
                    lo: if ray % 3 == 0 {
                        0.0
                    } else {
                        (x - 1e-4).max(0.0)
                    },
                    radius: [0.0, 1e-6, 1e-4][ray % 3],
                    doubt: f64::NAN,
                    iterations: 0,
                };
                hits.push((ray, res, [1e-9, 1e-12, 1e-5][ray % 3]));
            }
            let one_ray = |level: SimdLevel| -> Vec<_> {
                hits.iter()
                    .map(|&(ray, res, tol)| {
                        polish_at(level, &queue[ray * n..(ray + 1) * n], res, tol)
                    })
                    .collect()
            };
            for p in &one_ray(SimdLevel::Scalar) {
                outcomes[match p {
                    None => 0,
                    Some((_, 0)) => 1,
                    Some(_) => 2,
                }] += 1;
            }
            for level in SimdLevel::available() {
                let one_ray = one_ray(level);
                let mut lanes = vec![None; hits.len()];
                let coeffs = super::super::rays_inner(&queue, n);
                let queue = Queue {
                    coeffs: &coeffs,
                    stride: hits.len(),
                };
                polish_rays(level, n, queue, &hits, &mut lanes);
                for (i, (a, b)) in one_ray.iter().zip(&lanes).enumerate() {
                    let same = match (a, b) {
                        (None, None) => true,
                        (Some((x, s)), Some((y, t))) => x.to_bits() == y.to_bits() && s == t,
                        _ => false,
                    };
                    assert!(same, "degree {d}, hit {i}, {level:?}: {a:?} against {b:?}");
                }
            }
        }
        // Every kind of answer was exercised: no bracket, and Newton steps.
        assert!(outcomes[0] > 0 && outcomes[2] > 0, "{outcomes:?}");
    }
}

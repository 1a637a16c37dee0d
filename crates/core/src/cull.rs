//! Empty-space skipping from the view frustum form (the CPU twin of `tile_bounds.wgsl`).
//!
//! g(u, v, w) = Σ g_ijk B_i(u) B_j(v) B_k(w) over the unit cube. Restricted to a screen tile's
//! ranges [u0, u1] × [v0, v1] (de Casteljau along u, then along v), it is again a tensor
//! Bernstein polynomial g'_ijk in (u', v', w) on the unit cube. For every pixel of the tile
//! the ray's coefficients are b_k = Σ_ij g'_ijk B_i(u') B_j(v'), convex combinations, so
//! m_k ≤ b_k ≤ M_k with m_k = min_ij g'_ijk and M_k = max_ij g'_ijk. By the convex hull
//! property every root of every ray of the tile lies where the hull of the points (k/d, m_k)
//! and (k/d, M_k) meets zero: a w-range [w_lo, w_hi]. When all m_k > 0 (or all M_k < 0) the
//! range is empty and no ray of the tile can hit: its coefficient and root work is skipped.
//!
//! Shifting m_k down and M_k up by a margin δ makes the test hold for g ± δ too, which covers
//! f32 rounding on the GPU ([`rounding_margin`]) and, with singular points shown, the
//! threshold below which a missing ray is tested for a singular point.

use crate::bernstein;
use crate::camera::Frustum;
use crate::vff::FrustumForm;

/// Screen tiles are `TILE` × `TILE` pixels (one 8 × 8 workgroup of the per-pixel passes).
pub const TILE: u32 = 8;

/// An upper bound on the f32 rounding between G and the roots pass, in units of max |g_ijk|:
/// the tile restriction (two de Casteljau cuts along each of u and v, ≤ 4d roundings of
/// coefficients bounded by max |g_ijk|), the ray coefficients (2d + 2 roundings, through the
/// columns) and the clip restriction (2d), each at most 2^-24 relative, with a factor 2 to
/// spare: 16 (d + 1) · 2^-23 ≥ 2 (8d + 2) 2^-24.
pub fn rounding_margin(degree: usize) -> f64 {
    16.0 * (degree as f64 + 1.0) * f64::from(f32::EPSILON)
}

/// Where the zeros of any polynomial with Bernstein coefficients b_k ∈ [lo_k, hi_k]
/// (k = 0..=d, at abscissae k/d) can lie: the intersection of the hull of the points
/// (k/d, lo_k) and (k/d, hi_k) with zero; `None` when it is empty.
pub fn w_range(lo: &[f64], hi: &[f64]) -> Option<[f64; 2]> {
    let d = lo.len().saturating_sub(1);
    if lo.iter().all(|&m| m > 0.0) || hi.iter().all(|&m| m < 0.0) {
        return None;
    }
    if d == 0 {
        return Some([0.0, 1.0]);
    }
    let t = |k: usize| k as f64 / d as f64;
    // The first crossing from the left: if the hull starts above zero, its lower boundary
    // reaches zero first, at the smallest crossing of a segment from a positive lo_j to a
    // later non-positive lo_k (the lower hull lies below every such segment and one of them
    // is its edge); below zero, the same with hi. Then the same from the right.
    let first = |lo: &dyn Fn(usize) -> f64, hi: &dyn Fn(usize) -> f64| -> f64 {
        let (a, b) = (lo(0), hi(0));
        if a <= 0.0 && b >= 0.0 {
            return 0.0;
        }
        // Work with the side that starts away from zero, as if it started positive.
        let s = |k: usize| if a > 0.0 { lo(k) } else { -hi(k) };
        let mut best = 1.0_f64;
        for j in 0..d {
            if s(j) <= 0.0 {
                continue;
            }
            for k in j + 1..=d {
                if s(k) <= 0.0 {
                    let x = t(j) + (t(k) - t(j)) * s(j) / (s(j) - s(k));
                    best = best.min(x);
                }
            }
        }
        best
    };
    let w_lo = first(&|k| lo[k], &|k| hi[k]);
    let w_hi = 1.0 - first(&|k| lo[d - k], &|k| hi[d - k]);
    (w_lo <= w_hi).then_some([w_lo, w_hi])
}

/// The w-range of the rays of pixels with u ∈ `u`, v ∈ `v` ([`w_range`] of the restricted
/// form, with every bound widened by `margin` (absolute)); `None` when none can hit.
pub fn tile_w_range(form: &FrustumForm, u: [f64; 2], v: [f64; 2], margin: f64) -> Option<[f64; 2]> {
    let n = form.degree() + 1;
    let mut g = form.coefficients().to_vec();
    let mut line = vec![0.0; n];
    // Along u (index i) for every (j, k), then along v (index j) for every (i, k).
    for (axis, [a, b]) in [(0, u), (1, v)] {
        for outer in 0..n {
            for k in 0..n {
                let at = |m: usize| {
                    if axis == 0 {
                        (m * n + outer) * n + k
                    } else {
                        (outer * n + m) * n + k
                    }
                };
                for (m, x) in line.iter_mut().enumerate() {
                    *x = g[at(m)];
                }
                bernstein::restrict_in_place(&mut line, a, b);
                for (m, x) in line.iter().enumerate() {
                    g[at(m)] = *x;
                }
            }
        }
    }
    let mut lo = vec![f64::INFINITY; n];
    let mut hi = vec![f64::NEG_INFINITY; n];
    for (index, &x) in g.iter().enumerate() {
        let k = index % n;
        lo[k] = lo[k].min(x - margin);
        hi[k] = hi[k].max(x + margin);
    }
    w_range(&lo, &hi)
}

/// The u and v ranges of the pixel centres of screen tile (tx, ty) (tiles of [`TILE`] pixels
/// from the top-left corner; the last ones may be smaller).
pub fn tile_uv(frustum: &Frustum, tx: u32, ty: u32) -> ([f64; 2], [f64; 2]) {
    let p0 = tx * TILE;
    let p1 = (p0 + TILE - 1).min(frustum.width - 1);
    let r0 = ty * TILE;
    let r1 = (r0 + TILE - 1).min(frustum.height - 1);
    // v falls as the row index grows.
    (
        [frustum.u_of_column(p0), frustum.u_of_column(p1)],
        [frustum.v_of_row(r1), frustum.v_of_row(r0)],
    )
}

/// Every screen tile's w-range, row by row of tiles.
pub fn tile_ranges(form: &FrustumForm, frustum: &Frustum, margin: f64) -> Vec<Option<[f64; 2]>> {
    let (cols, rows) = (frustum.width.div_ceil(TILE), frustum.height.div_ceil(TILE));
    (0..rows)
        .flat_map(|ty| (0..cols).map(move |tx| (tx, ty)))
        .map(|(tx, ty)| {
            let (u, v) = tile_uv(frustum, tx, ty);
            tile_w_range(form, u, v, margin)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_signed_bounds_have_no_range_and_a_crossing_is_bracketed() {
        assert_eq!(w_range(&[1.0, 0.5, 2.0], &[2.0, 1.0, 3.0]), None);
        assert_eq!(w_range(&[-3.0, -1.0], &[-2.0, -0.5]), None);
        // b = (1, -1): the only root is at 1/2, and the hull's crossing is exactly there.
        let r = w_range(&[1.0, -1.0], &[1.0, -1.0]).expect("a root");
        assert!(
            (r[0] - 0.5).abs() < 1e-15 && (r[1] - 0.5).abs() < 1e-15,
            "{r:?}"
        );
        // Zero inside the first interval: the range starts at 0.
        assert_eq!(
            w_range(&[-1.0, 1.0, 2.0], &[1.0, 2.0, 3.0]).map(|r| r[0]),
            Some(0.0)
        );
    }

    #[test]
    fn the_range_holds_every_root_of_random_polynomials_in_the_bounds() {
        // Deterministic LCG: polynomials with coefficients inside [lo_k, hi_k] have all their
        // roots in w_range(lo, hi).
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut checked = 0;
        for _ in 0..400 {
            let d = 1 + (next() * 7.0) as usize;
            let centre: Vec<f64> = (0..=d).map(|_| 2.0 * next() - 0.6).collect();
            let lo: Vec<f64> = centre.iter().map(|c| c - 0.3 * next()).collect();
            let hi: Vec<f64> = centre.iter().map(|c| c + 0.3 * next()).collect();
            let range = w_range(&lo, &hi);
            for _ in 0..20 {
                let b: Vec<f64> = (0..=d).map(|k| lo[k] + (hi[k] - lo[k]) * next()).collect();
                for s in 0..=2000 {
                    let (t0, t1) = (s as f64 / 2001.0, (s + 1) as f64 / 2001.0);
                    let (p0, p1) = (bernstein::eval(&b, t0), bernstein::eval(&b, t1));
                    if p0 * p1 <= 0.0 {
                        let r = range.expect("a root where the range says none");
                        assert!(
                            t1 >= r[0] - 1e-12 && t0 <= r[1] + 1e-12,
                            "root in [{t0}, {t1}] outside {r:?}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked} roots checked");
    }
}

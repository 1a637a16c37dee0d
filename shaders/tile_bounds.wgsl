// Tile bounds pass (empty-space skipping): for each CULL_TILE × CULL_TILE screen tile, the
// frustum form restricted to the tile's u and v ranges (de Casteljau along u, then v, one
// w-slice at a time), the bounds m_k ≤ b_k ≤ M_k of every ray's coefficients, widened by
// view.cull_margin, and the w-range where the hull of those bounds meets zero: every root of
// every ray of the tile lies in it. (1, 0) when the range is empty: no ray of the tile hits,
// and the ray coefficients and clip passes skip it. Twin: surfcast_core::cull::tile_w_range.

#import shared/layout.wgsl
#import shared/bernstein.wgsl

@group(0) @binding(0) var<uniform> view: View;
// g_ijk (f32) at (i (d+1) + j) (d+1) + k.
@group(0) @binding(1) var<storage, read> form: array<f32>;
@group(0) @binding(2) var<storage, read_write> tile_ranges: array<vec2<f32>>;

// The first w where the hull of (k/d, lo_k), (k/d, hi_k) reaches zero, from the left
// (`mirrored`: from the right, in mirrored w). Twin: the `first` closure of cull::w_range.
fn first_crossing(lo: ptr<function, array<f32, MAX_COEFFS>>, hi: ptr<function, array<f32, MAX_COEFFS>>, n: u32, mirrored: bool) -> f32 {
    let d = n - 1u;
    let i0 = select(0u, d, mirrored);
    let a = (*lo)[i0];
    let b = (*hi)[i0];
    if a <= 0.0 && b >= 0.0 {
        return 0.0;
    }
    var best = 1.0;
    for (var j = 0u; j < d; j++) {
        let jj = select(j, d - j, mirrored);
        let sj = select(-(*hi)[jj], (*lo)[jj], a > 0.0);
        if sj <= 0.0 {
            continue;
        }
        for (var k = j + 1u; k <= d; k++) {
            let kk = select(k, d - k, mirrored);
            let sk = select(-(*hi)[kk], (*lo)[kk], a > 0.0);
            if sk <= 0.0 {
                let tj = f32(j) / f32(d);
                let tk = f32(k) / f32(d);
                best = min(best, tj + (tk - tj) * sj / (sj - sk));
            }
        }
    }
    return best;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let across = (view.width + CULL_TILE - 1u) / CULL_TILE;
    // The screen-tile rows this row tile touches (see tile_index); a screen tile cut by a
    // row tile's edge gets its whole range, so row tiling does not change the frame.
    let first = view.row_offset / CULL_TILE;
    let down = (view.row_offset + view.tile_rows - 1u) / CULL_TILE - first + 1u;
    if id.x >= across || id.y >= down {
        return;
    }
    let n = degree_of(view) + 1u;
    let p0 = id.x * CULL_TILE;
    let p1 = min(p0 + CULL_TILE - 1u, view.width - 1u);
    let r0 = (first + id.y) * CULL_TILE;
    let r1 = min(r0 + CULL_TILE - 1u, view.height - 1u);
    let u0 = u_of_column(view, p0);
    let u1 = u_of_column(view, p1);
    // v falls as the row grows.
    let v0 = v_of_row(view, r1);
    let v1 = v_of_row(view, r0);
    var lo: array<f32, MAX_COEFFS>;
    var hi: array<f32, MAX_COEFFS>;
    var positive = true;
    var negative = true;
    var slice: array<f32, TILE_SLICE>;
    var c: array<f32, MAX_COEFFS>;
    for (var k = 0u; k < n; k++) {
        for (var i = 0u; i < n; i++) {
            for (var j = 0u; j < n; j++) {
                slice[i * n + j] = form[(i * n + j) * n + k];
            }
        }
        for (var j = 0u; j < n; j++) {
            for (var i = 0u; i < n; i++) {
                c[i] = slice[i * n + j];
            }
            restrict_to(&c, n, u0, u1);
            for (var i = 0u; i < n; i++) {
                slice[i * n + j] = c[i];
            }
        }
        var m = 3.4e38;
        var big = -3.4e38;
        for (var i = 0u; i < n; i++) {
            for (var j = 0u; j < n; j++) {
                c[j] = slice[i * n + j];
            }
            restrict_to(&c, n, v0, v1);
            for (var j = 0u; j < n; j++) {
                m = min(m, c[j]);
                big = max(big, c[j]);
            }
        }
        lo[k] = m - view.cull_margin;
        hi[k] = big + view.cull_margin;
        positive = positive && lo[k] > 0.0;
        negative = negative && hi[k] < 0.0;
    }
    var range = vec2<f32>(1.0, 0.0);
    if !(positive || negative) {
        if n == 1u {
            range = vec2<f32>(0.0, 1.0);
        } else {
            let w_lo = first_crossing(&lo, &hi, n, false);
            let w_hi = 1.0 - first_crossing(&lo, &hi, n, true);
            if w_lo <= w_hi {
                range = vec2<f32>(w_lo, w_hi);
            }
        }
    }
    tile_ranges[id.y * across + id.x] = range;
}

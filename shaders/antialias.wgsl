// Antialiasing of the edge pixels listed by edges.wgsl (dispatched indirectly, one
// invocation per edge pixel). For each differing neighbour, the silhouette along the segment
// from the nearer hit F of the pair to the other pixel is found by projected Newton on
// h(σ, w) = (g, g_w) = 0; without convergence, the sheets' tangent-plane crossing if both
// hit, else σ = 1/2. The shares of the pixel's footprint owned by the neighbours' sides
// give the blend, written to a compact list (antialias_resolve.wgsl scatters it back, so
// that every invocation reads unblended neighbours). Twin, which states the formulas:
// surfcast_core::effects::{silhouette_position, neighbour_share, antialias}.

#import shared/layout.wgsl
#import shared/monomials.wgsl
#import shared/hessian.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> terms: array<Term>;
@group(0) @binding(2) var<storage, read> depth: array<f32>;
@group(0) @binding(3) var<storage, read> flags: array<u32>;
@group(0) @binding(4) var<storage, read> rgba: array<u32>;
@group(0) @binding(5) var<storage, read> edge_count: u32;
@group(0) @binding(6) var<storage, read> edge_list: array<u32>;
@group(0) @binding(7) var<storage, read_write> blended: array<u32>;

// surfcast_core::effects::{SILHOUETTE_STEPS, SILHOUETTE_CONVERGED}.
const SILHOUETTE_STEPS: u32 = 12u;
const SILHOUETTE_CONVERGED: f32 = 1e-5;
const FLAG_HIT: u32 = 1u;

fn uv_of(i: u32) -> vec2<f32> {
    return vec2<f32>(u_of_column(view, i % view.width), v_of_row(view, view.row_offset + i / view.width));
}

fn w_of(i: u32) -> f32 {
    return (depth[i] - view.z_near) / (view.z_far - view.z_near);
}

fn hit(i: u32) -> bool {
    return (flags[i] & FLAG_HIT) != 0u;
}

fn silhouette_position(front: u32, other: u32) -> f32 {
    let f = uv_of(front);
    let o = uv_of(other);
    let wf = w_of(front);
    let d_f = direction(view, f.x, f.y);
    let delta = direction(view, o.x, o.y) - d_f;
    let span = view.z_far - view.z_near;
    let deg = degree_of(view);
    var s = 0.0;
    var w = wf;
    for (var step = 0u; step < SILHOUETTE_STEPS; step++) {
        let uv = f + s * (o - f);
        let d = direction(view, uv.x, uv.y);
        let z = view.z_near + w * span;
        let fd = value_gradient_hessian(view.eye.xyz + z * d, deg);
        let hd = fd.hessian * d;
        let g_s = z * dot(fd.gradient, delta);
        let g_w = span * dot(fd.gradient, d);
        let g_ww = span * span * dot(d, hd);
        let g_ws = span * (z * dot(delta, hd) + dot(fd.gradient, delta));
        let det = g_s * g_ww - g_w * g_ws;
        if det == 0.0 || !(abs(det) < 3.4e38) {
            break;
        }
        let ds = (fd.value * g_ww - g_w * g_w) / det;
        let dw = (g_s * g_w - g_ws * fd.value) / det;
        s = clamp(s - ds, 0.0, 1.0);
        w = clamp(w - dw, 0.0, 1.0);
        if abs(ds) < SILHOUETTE_CONVERGED && abs(dw) < SILHOUETTE_CONVERGED {
            return s;
        }
    }
    if hit(other) {
        let wo = w_of(other);
        let a = slope(f, wf, delta, deg);
        let b = slope(o, wo, delta, deg);
        let sigma = (wo - b - wf) / (a - b);
        if sigma >= 0.0 && sigma <= 1.0 {
            return sigma;
        }
    }
    return 0.5;
}

// dw/dσ = −g_σ / g_w of the sheet through (uv, w), along the segment's ΔD.
fn slope(uv: vec2<f32>, w: f32, delta: vec3<f32>, deg: u32) -> f32 {
    let span = view.z_far - view.z_near;
    let z = view.z_near + w * span;
    let d = direction(view, uv.x, uv.y);
    let grad = value_and_gradient(view.eye.xyz + z * d, deg).xyz;
    return -z * dot(grad, delta) / (span * dot(grad, d));
}

fn channel(c: u32, k: u32) -> f32 {
    return f32((c >> (8u * k)) & 255u);
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let slot = id.x;
    if slot >= edge_count {
        return;
    }
    load_coefficients();
    let entry = edge_list[slot];
    let i = entry & 0x0fffffffu;
    let mask = entry >> 28u;
    var share: array<f32, 4>;
    var neighbour: array<u32, 4>;
    var sum_x = 0.0;
    var sum_y = 0.0;
    for (var k = 0u; k < 4u; k++) {
        share[k] = 0.0;
        neighbour[k] = i;
        if (mask & (1u << k)) == 0u {
            continue;
        }
        var j = i;
        switch k {
            case 0u: { j = i - 1u; }
            case 1u: { j = i + 1u; }
            case 2u: { j = i - view.width; }
            default: { j = i + view.width; }
        }
        neighbour[k] = j;
        let i_is_front = hit(i) && (!hit(j) || depth[i] <= depth[j]);
        var sigma: f32;
        if i_is_front {
            sigma = silhouette_position(i, j);
            share[k] = clamp(0.5 - sigma, 0.0, 1.0);
        } else {
            sigma = silhouette_position(j, i);
            share[k] = clamp(sigma - 0.5, 0.0, 1.0);
        }
        if k < 2u {
            sum_x += share[k];
        } else {
            sum_y += share[k];
        }
    }
    let bx = min(sum_x, 1.0);
    let by = min(sum_y, 1.0);
    let other = bx + by - bx * by;
    let sum = sum_x + sum_y;
    var scale = 0.0;
    if sum > 0.0 {
        scale = other / sum;
    }
    let own = rgba[i];
    var out = 255u << 24u;
    for (var ch = 0u; ch < 3u; ch++) {
        var c = (1.0 - other) * channel(own, ch);
        for (var k = 0u; k < 4u; k++) {
            c += share[k] * scale * channel(rgba[neighbour[k]], ch);
        }
        out |= u32(clamp(round(c), 0.0, 255.0)) << (8u * ch);
    }
    blended[slot] = out;
}

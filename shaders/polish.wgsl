// Root polishing in f64 (runs only on devices with SHADER_F64): the f32 root w of each hit
// is refined by Newton's method on φ(w) = f(L(u, v, w)), with f and ∇f evaluated in f64
// from f's monomials, φ'(w) = (z_far - z_near) ∇f · D(u, v). f32 ray coefficients carry an
// error of order ε32 Σ|c| that moves a flat crossing by far more than the root tolerance;
// this pass removes that error. Safeguards: the iteration stops when a step would leave
// ±POLISH_RADIUS around the f32 root or the clip interval, when φ or φ' is 0, or after
// POLISH_STEPS evaluations; the result is the evaluated iterate (the f32 root included) with
// the smallest |φ|, or the new iterate after a step below POLISH_CONVERGED. Near a multiple root Newton converges only linearly, but
// each step still gains a constant factor. The constants must match surfcast_core::render;
// the twin is surfcast_core::render::polish_root. It runs over the hit list (`hit_list.wgsl`).

#import shared/layout.wgsl
#import shared/monomials64.wgsl

@group(0) @binding(0) var<uniform> view_constants: View;
// The view, copied in before any lane leaves (see `main`).
var<private> view: View;
// f64 view: eye xyz, fwd xyz, right xyz, up xyz, tx, ty, z_near, z_far.
@group(0) @binding(1) var<storage, read> view64_constants: array<f64, 16>;
var<private> view64: array<f64, 16>;
@group(0) @binding(2) var<storage, read> terms: array<Term>;
// Term coefficients in f64, in the order of `terms`.
@group(0) @binding(3) var<storage, read> coefficients64: array<f64>;
@group(0) @binding(4) var<storage, read> intervals: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> roots: array<RootOut>;
// The tile's hits (`hit_list.wgsl`): this pass runs on them only.
@group(0) @binding(6) var<storage, read> hits: PixelList;

const POLISH_RADIUS: f64 = 3e-2lf;
const POLISH_STEPS: u32 = 8u;
const POLISH_CONVERGED: f64 = 1e-9lf;

fn vec_at(i: u32) -> vec3<f64> {
    return vec3<f64>(view64[i], view64[i + 1u], view64[i + 2u]);
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // The constants, before any lane leaves: llvmpipe reads a constant offset for all lanes
    // at once only while every lane is active (after the return it costs twice as much).
    view = view_constants;
    view64 = view64_constants;
    load_coefficients64();
    let i = list_index(id, groups);
    if i >= hits.count {
        return;
    }
    let pixel = hits.pixels[i];
    let xy = pixel_id(view, pixel);
    let p = xy.x;
    let tile_row = xy.y;
    var root = roots[pixel];
    let interval = intervals[pixel];
    let u = f64(p) / f64(view.width - 1u);
    let v = 1.0lf - f64(view.row_offset + tile_row) / f64(view.height - 1u);
    let dir = vec_at(3u) + ((2.0lf * u - 1.0lf) * view64[12]) * vec_at(6u)
        + ((2.0lf * v - 1.0lf) * view64[13]) * vec_at(9u);
    let z_near = view64[14];
    let span = view64[15] - z_near;
    let start = f64(root.w);
    let lo = max(start - POLISH_RADIUS, f64(interval.x));
    let hi = min(start + POLISH_RADIUS, f64(interval.y));
    let d = degree_of(view);
    let eye = vec_at(0u);
    var w = start;
    var best = start;
    var best_residual = -1.0lf;
    for (var s = 0u; s < POLISH_STEPS; s++) {
        let fg = value_and_gradient(eye + (z_near + w * span) * dir, d);
        let residual = abs(fg.w);
        if best_residual < 0.0lf || residual < best_residual {
            best = w;
            best_residual = residual;
        }
        let slope = span * dot(fg.xyz, dir);
        if residual == 0.0lf || slope == 0.0lf {
            break;
        }
        let step = fg.w / slope;
        let next = w - step;
        if !(next >= lo && next <= hi) {
            break;
        }
        w = next;
        if abs(step) <= POLISH_CONVERGED {
            // Within POLISH_CONVERGED of an evaluated iterate: take it without evaluating.
            best = w;
            break;
        }
    }
    root.w = f32(best);
    roots[pixel] = root;
}

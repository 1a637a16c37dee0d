// Singular points (DESIGN §1.7), only when the scene enables them: a searched pixel is
// flagged when |g| + ‖∇g‖ < ε · max|g_ijk| at its hit, or, for a miss, at the place along
// the ray where |g| is smallest, found by sampling and golden-section search (and tested
// only if that |g| is below ε² · max|g_ijk|). ∇g = (g_u, g_v, g_w) comes from ∇f through L's
// Jacobian. Flagged pixels get the highlight colour and the SINGULAR flag. Twin (which
// documents the method): surfcast_core::effects::ray_is_singular.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/monomials.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> terms: array<Term>;
// Ray polynomials restricted to their clip intervals.
@group(0) @binding(2) var<storage, read> coefficients: array<f32>;
@group(0) @binding(3) var<storage, read> intervals: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> roots: array<RootOut>;
@group(0) @binding(5) var<storage, read_write> rgba: array<u32>;
@group(0) @binding(6) var<storage, read_write> flags: array<u32>;

const FLAG_SINGULAR: u32 = 4u;
// surfcast_core::effects::GOLDEN_STEPS.
const GOLDEN_STEPS: u32 = 24u;

// t in [0, 1] where |p(t)| is smallest: 4(d + 1) + 1 samples, then golden section on the
// best sample's bracket (surfcast_core::effects::min_abs_along_ray).
fn min_abs_along_ray(c: array<f32, MAX_COEFFS>, n: u32) -> f32 {
    let samples = 4u * n + 1u;
    let step = 1.0 / f32(samples - 1u);
    var best = 0.0;
    var best_value = 3.4e38;
    for (var i = 0u; i < samples; i++) {
        let t = f32(i) * step;
        let value = abs(bernstein_eval(c, n, t));
        if value < best_value {
            best = t;
            best_value = value;
        }
    }
    var lo = max(best - step, 0.0);
    var hi = min(best + step, 1.0);
    let ratio = 0.618034;
    var x1 = hi - ratio * (hi - lo);
    var x2 = lo + ratio * (hi - lo);
    var f1 = abs(bernstein_eval(c, n, x1));
    var f2 = abs(bernstein_eval(c, n, x2));
    for (var s = 0u; s < GOLDEN_STEPS; s++) {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - ratio * (hi - lo);
            f1 = abs(bernstein_eval(c, n, x1));
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + ratio * (hi - lo);
            f2 = abs(bernstein_eval(c, n, x2));
        }
    }
    if min(f1, f2) < best_value {
        return select(x2, x1, f1 <= f2);
    }
    return best;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let p = id.x;
    let tile_row = id.y;
    let pixel = tile_row * view.width + p;
    let interval = intervals[pixel];
    if !(interval.x < interval.y) {
        return;
    }
    let root = roots[pixel];
    let n = degree_of(view) + 1u;
    let threshold = view.singular_threshold;
    var w = root.w;
    if (root.status & STATUS_HIT) == 0u {
        var c: array<f32, MAX_COEFFS>;
        var positive = true;
        var negative = true;
        var floor = 3.4e38;
        for (var k = 0u; k < n; k++) {
            c[k] = coefficients[pixel * n + k];
            positive = positive && c[k] > 0.0;
            negative = negative && c[k] < 0.0;
            floor = min(floor, abs(c[k]));
        }
        let threshold2 = threshold * view.singular_epsilon;
        // Convex hull: one-signed coefficients bound |p| below by their smallest size.
        if (positive || negative) && floor >= threshold2 {
            return;
        }
        let t = min_abs_along_ray(c, n);
        if abs(bernstein_eval(c, n, t)) >= threshold2 {
            return;
        }
        w = interval.x + t * (interval.y - interval.x);
    }
    let uv = tile_uv(view, id);
    let u = uv.x;
    let v = uv.y;
    let dir = direction(view, u, v);
    let z = view.z_near + w * (view.z_far - view.z_near);
    load_coefficients();
    let fg = value_and_gradient(view.eye.xyz + z * dir, n - 1u);
    let grad = vec3<f32>(
        dot(fg.xyz, view.right.xyz) * 2.0 * view.tx * z,
        dot(fg.xyz, view.up.xyz) * 2.0 * view.ty * z,
        dot(fg.xyz, dir) * (view.z_far - view.z_near),
    );
    if abs(fg.w) + length(grad) < threshold {
        flags[pixel] |= FLAG_SINGULAR;
        rgba[pixel] = view.singular_rgba;
    }
}

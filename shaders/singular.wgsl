// Singular points (DESIGN §1.7), only when the scene enables them: a searched pixel is
// flagged when |g| + ‖∇g‖ < ε · max|g_ijk| at its hit, or, for a miss, at the place along
// the ray where |g| is smallest, found by sampling and golden-section search (and tested
// only if that |g| is below ε² · max|g_ijk|). ∇g = (g_u, g_v, g_w) comes from ∇f through L's
// Jacobian. Flagged pixels get the highlight colour and the SINGULAR flag. Twin (which
// documents the method): surfcast_core::effects::ray_is_singular.

#import shared/layout.wgsl
#import shared/monomials.wgsl
#import shared/singular_ray.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> terms: array<Term>;
// Ray polynomials restricted to their clip intervals.
@group(0) @binding(2) var<storage, read> coefficients: array<f32>;
@group(0) @binding(3) var<storage, read> intervals: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> roots: array<RootOut>;
@group(0) @binding(5) var<storage, read_write> rgba: array<u32>;
@group(0) @binding(6) var<storage, read_write> flags: array<u32>;

const FLAG_SINGULAR: u32 = 4u;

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
        let candidate = miss_candidate(pixel, n, threshold * view.singular_epsilon);
        if candidate.y == 0.0 {
            return;
        }
        w = interval.x + candidate.x * (interval.y - interval.x);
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

// Clip pass (DESIGN §2.4): the w-interval [w0, w1] where the pixel's ray is inside the clip
// sphere, and the ray polynomial restricted to it. Rays that miss the sphere get the empty
// interval (1, 0). Twins: surfcast_core::camera::Frustum::clip_interval and
// surfcast_core::ray::restrict_to_clip.

#import shared/layout.wgsl
#import shared/bernstein.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read_write> coefficients: array<f32>;
@group(0) @binding(2) var<storage, read_write> intervals: array<vec2<f32>>;

// |e + z D - c|^2 = R^2 solved for z without cancellation, mapped to w and cut to [0, 1].
fn clip_interval(u: f32, v: f32) -> vec2<f32> {
    let d = direction(view, u, v);
    let oc = view.eye.xyz - view.clip.xyz;
    let a = dot(d, d);
    let half_b = dot(d, oc);
    let c = dot(oc, oc) - view.clip.w * view.clip.w;
    let disc = half_b * half_b - a * c;
    if disc <= 0.0 {
        return vec2<f32>(1.0, 0.0);
    }
    let sq = sqrt(disc);
    let q = -(half_b + sign(half_b) * sq);
    var z0: f32;
    var z1: f32;
    if q == 0.0 {
        z0 = -sq / a;
        z1 = sq / a;
    } else {
        z0 = q / a;
        z1 = c / q;
    }
    let span = view.z_far - view.z_near;
    let w0 = max((min(z0, z1) - view.z_near) / span, 0.0);
    let w1 = min((max(z0, z1) - view.z_near) / span, 1.0);
    if w0 < w1 {
        return vec2<f32>(w0, w1);
    }
    return vec2<f32>(1.0, 0.0);
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let p = id.x;
    let tile_row = id.y;
    let pixel = tile_row * view.width + p;
    let uv = tile_uv(view, id);
    let interval = clip_interval(uv.x, uv.y);
    intervals[pixel] = interval;
    let a = interval.x;
    let b = interval.y;
    if !(a < b) || (a == 0.0 && b == 1.0) {
        return;
    }
    let n = degree_of(view) + 1u;
    let base = pixel * n;
    var c: array<f32, MAX_COEFFS>;
    for (var k = 0u; k < n; k++) {
        c[k] = coefficients[base + k];
    }
    // As surfcast_core::bernstein::restrict_in_place: the second parameter is a ratio whose
    // denominator max(b, 1 - a) is at least 1/2.
    if b >= 1.0 - a {
        keep_left(&c, n, b);
        keep_right(&c, n, a / b);
    } else {
        keep_right(&c, n, a);
        keep_left(&c, n, (b - a) / (1.0 - a));
    }
    for (var k = 0u; k < n; k++) {
        coefficients[base + k] = c[k];
    }
}

// Clip pass (DESIGN §2.4): the w-interval [w0, w1] where the pixel's ray is inside the clip
// region (sphere, box or none), and the ray polynomial restricted to it. Rays that miss the
// region, or whose screen tile no ray of can hit (tile_bounds.wgsl), get the empty interval
// (1, 0). Twins: surfcast_core::camera::Frustum::clip_interval and
// surfcast_core::ray::restrict_to_clip.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/pixel_interval.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read_write> coefficients: array<f32>;
@group(0) @binding(2) var<storage, read_write> intervals: array<vec2<f32>>;
// Each screen tile's w-range (tile_bounds.wgsl): every root of the tile's rays lies in it.
@group(0) @binding(3) var<storage, read> tile_ranges: array<vec2<f32>>;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let p = id.x;
    let tile_row = id.y;
    let pixel = tile_row * view.width + p;
    let interval = pixel_interval(id);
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
    restrict_to(&c, n, a, b);
    for (var k = 0u; k < n; k++) {
        coefficients[base + k] = c[k];
    }
}

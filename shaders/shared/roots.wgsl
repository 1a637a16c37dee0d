// Roots pass: the smallest root of each ray polynomial on its clip interval, in f32, by the
// scene's root finder (`search(ray, d)`, from the finder's file that the kernel is compiled
// with: shaders::Kernel::Search).

#import shared/layout.wgsl

// The roots kernels' workgroup shape, set by the renderer (RendererOptions::roots_workgroup;
// 8 × 8 measured fastest on lavapipe, see ARCHITECTURE.md).
override ROOTS_GROUP_X: u32 = 8u;
override ROOTS_GROUP_Y: u32 = 8u;

@group(0) @binding(0) var<uniform> view: View;
// Ray polynomials restricted to their clip intervals.
@group(0) @binding(1) var<storage, read> coefficients: array<f32>;
@group(0) @binding(2) var<storage, read> intervals: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> roots: array<RootOut>;

#import shared/root_search.wgsl

fn load_ray(pixel: u32, n: u32) -> RayInput {
    var ray: RayInput;
    ray.pixel = pixel;
    let interval = intervals[pixel];
    ray.a = interval.x;
    ray.b = interval.y;
    for (var k = 0u; k < n; k++) {
        ray.c[k] = coefficients[pixel * n + k];
    }
    return ray;
}

// The root record of the pixel of invocation `id`: rays outside the clip sphere are not
// searched; the rest go to `search(ray, d)`, the finder's.
fn solve_pixel(id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let pixel = id.y * view.width + id.x;
    let d = degree_of(view);
    let interval = intervals[pixel];
    if !(interval.x < interval.y) || d == 0u {
        let status = select(0u, STATUS_SEARCHED | STATUS_CONVERGED, interval.x < interval.y);
        roots[pixel] = RootOut(0.0, 0u, status, 0u);
        return;
    }
    roots[pixel] = search(load_ray(pixel, d + 1u), d);
}

@compute @workgroup_size(ROOTS_GROUP_X, ROOTS_GROUP_Y, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    solve_pixel(id);
}

// Fused pass (RendererOptions::fused_roots): the ray coefficients, the clip restriction and
// the search (`search(ray, d)`, from the finder's file the kernel is compiled with) of a ray
// in one invocation, the ray polynomial kept in the invocation instead of crossing the
// coefficient buffer three times. An invocation takes one column of a group of RAY_ROWS
// rows and its rays there, over the columns of each group that can meet the clip region
// (shared/ray_spans.wgsl). It writes what the three passes write and later passes read (the
// interval, the root record, and the restricted coefficients where a later pass reads them,
// `view.keep_coefficients`) with the same arithmetic; the renderer clears the tile's
// intervals and records before it, the empty ones of every other pixel. Twins: those of
// ray_coefficients.wgsl, clip.wgsl and the finder's roots kernel (a test compares the frames).

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/pixel_coefficients.wgsl
#import shared/pixel_interval.wgsl
#import shared/ray_spans.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> columns: array<f32>;
@group(0) @binding(2) var<storage, read> row_basis: array<f32>;
// The rays that can meet the clip region, by row: this pass runs on them only.
@group(0) @binding(3) var<storage, read> spans: array<u32>;
@group(0) @binding(4) var<storage, read_write> coefficients: array<f32>;
@group(0) @binding(5) var<storage, read_write> intervals: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read_write> roots: array<RootOut>;
// The tile's hits, appended here (in place of `hit_list.wgsl`'s pass over every pixel).
@group(0) @binding(7) var<storage, read_write> hits: PixelListOut;
@group(0) @binding(8) var<storage, read> tile_ranges: array<vec2<f32>>;

// The ray of tile pixel (p, tile_row).
fn fused_ray(p: u32, tile_row: u32) {
    let pixel = tile_row * view.width + p;
    let interval = pixel_interval(vec3<u32>(p, tile_row, 0u));
    intervals[pixel] = interval;
    // Outside the clip region: the cleared record is this ray's.
    if !(interval.x < interval.y) {
        return;
    }
    let d = degree_of(view);
    let n = d + 1u;
    let a = interval.x;
    let b = interval.y;
    if d == 0u {
        roots[pixel] = RootOut(0.0, 0u, STATUS_SEARCHED | STATUS_CONVERGED, 0u);
        return;
    }
    var c = pixel_coefficients(p, tile_row, n);
    // As clip.wgsl (restrict_to keeps c for the whole interval [0, 1]).
    restrict_to(&c, n, a, b);
    if view.keep_coefficients != 0u {
        let base = pixel * n;
        for (var k = 0u; k < n; k++) {
            coefficients[base + k] = c[k];
        }
    }
    var ray: RayInput;
    ray.pixel = pixel;
    ray.a = a;
    ray.b = b;
    ray.c = c;
    let root = search(ray, d);
    roots[pixel] = root;
    if (root.status & STATUS_HIT) != 0u {
        hits.pixels[atomicAdd(&hits.count, 1u)] = pixel;
    }
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = list_index(id, groups);
    if i >= spans[ray_groups()] {
        return;
    }
    // One column of a group of rows (shared/ray_spans.wgsl).
    let xy = span_pixel(i);
    let last = min(RAY_ROWS * xy.y + RAY_ROWS, view.tile_rows);
    for (var tile_row = RAY_ROWS * xy.y; tile_row < last; tile_row++) {
        fused_ray(xy.x, tile_row);
    }
}

// Pixel pass of the ray coefficients (shared/pixel_coefficients.wgsl), skipping screen tiles
// no ray of can hit. Twin: surfcast_core::ray::pixel_coefficients.

#import shared/layout.wgsl
#import shared/pixel_coefficients.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> columns: array<f32>;
// B_j^d(v_r) at index r (d+1) + j, for every image row r.
@group(0) @binding(2) var<storage, read> row_basis: array<f32>;
// c_k of tile pixel q = row_in_tile W + p at index q (d+1) + k.
@group(0) @binding(3) var<storage, read_write> coefficients: array<f32>;
// Each screen tile's w-range (tile_bounds.wgsl): a tile no ray of which can hit is skipped.
@group(0) @binding(4) var<storage, read> tile_ranges: array<vec2<f32>>;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let range = tile_ranges[tile_index(view, id)];
    if !(range.x <= range.y) {
        return;
    }
    let p = id.x;
    let tile_row = id.y;
    let n = degree_of(view) + 1u;
    let c = pixel_coefficients(p, tile_row, n);
    let out = (tile_row * view.width + p) * n;
    for (var k = 0u; k < n; k++) {
        coefficients[out + k] = c[k];
    }
}

// The misses' half of the shading pass (`shade.wgsl` shades the hits, over the hit list, after
// it): each pixel gets its row's background, infinite depth, a zero normal and no flags
// (beyond its root record's status and iterations, `record_bits`). It writes the hits too,
// which the shading pass then overwrites: four pixels an invocation, each buffer written one
// vec4 at a time, which on llvmpipe costs about half of four single stores (a per-lane
// store or load is its own loop over the lanes there). Twin: the frame
// surfcast_core::render::render_with_form starts from (Frame::new, Scene::background_rgba8).

#import shared/layout.wgsl

@group(0) @binding(0) var<uniform> view: View;
// The root records (`RootOut`: w, iterations, status, _pad) as vec4s.
@group(0) @binding(1) var<storage, read> roots: array<vec4<u32>>;
// Packed sRGB background of each image row.
@group(0) @binding(2) var<storage, read> background: array<u32>;
@group(0) @binding(3) var<storage, read_write> rgba: array<vec4<u32>>;
@group(0) @binding(4) var<storage, read_write> depth: array<vec4<f32>>;
// Three floats per pixel: four pixels are three vec4s.
@group(0) @binding(5) var<storage, read_write> normals: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> flags: array<vec4<u32>>;

const INFINITY_BITS: u32 = 0x7f800000u;

fn record_bits_of(root: vec4<u32>) -> u32 {
    return record_bits(RootOut(bitcast<f32>(root.x), root.y, root.z, root.w));
}

// Pixel `pixel` alone, for the tile's last pixels and images narrower than 4.
fn shade_miss(pixel: u32) {
    let q = pixel / 4u;
    let k = pixel % 4u;
    rgba[q][k] = background[view.row_offset + pixel / view.width];
    depth[q][k] = bitcast<f32>(INFINITY_BITS);
    for (var i = 3u * pixel; i < 3u * pixel + 3u; i++) {
        normals[i / 4u][i % 4u] = 0.0;
    }
    flags[q][k] = record_bits_of(roots[pixel]);
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let q = list_index(id, groups);
    let pixels = view.width * view.tile_rows;
    let first = 4u * q;
    if first >= pixels {
        return;
    }
    if first + 4u > pixels || view.width < 4u {
        for (var pixel = first; pixel < min(first + 4u, pixels); pixel++) {
            shade_miss(pixel);
        }
        return;
    }
    // Four pixels of at most two rows (the image is at least 4 wide).
    let top = first / view.width;
    let next = select(0u, 1u, (first + 3u) / view.width != top);
    let upper = background[view.row_offset + top];
    let lower = background[view.row_offset + top + next];
    var colors = vec4<u32>(upper);
    for (var k = 1u; k < 4u; k++) {
        colors[k] = select(upper, lower, (first + k) / view.width != top);
    }
    rgba[q] = colors;
    depth[q] = vec4<f32>(bitcast<f32>(INFINITY_BITS));
    normals[3u * q] = vec4<f32>(0.0);
    normals[3u * q + 1u] = vec4<f32>(0.0);
    normals[3u * q + 2u] = vec4<f32>(0.0);
    flags[q] = vec4<u32>(
        record_bits_of(roots[first]),
        record_bits_of(roots[first + 1u]),
        record_bits_of(roots[first + 2u]),
        record_bits_of(roots[first + 3u]),
    );
}

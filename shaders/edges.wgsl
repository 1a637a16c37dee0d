// Edge detection for antialiasing (DESIGN §1.7), only when the scene enables it: a pixel is
// an edge pixel when a 4-neighbour in the same tile differs — one hits and one misses, or
// both hit with different sides or with unit normals n1·n2 < crease_cos. Edge pixels are
// appended to a compact list (pixel index in the low 28 bits, the neighbour mask left 1,
// right 2, up 4, down 8 in the high 4) with an atomic counter, so that the follow-up passes
// are sized by the edge count. Twin: surfcast_core::effects::detect_edges.

#import shared/layout.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> flags: array<u32>;
@group(0) @binding(2) var<storage, read> normals: array<f32>;
@group(0) @binding(3) var<storage, read_write> edge_count: atomic<u32>;
@group(0) @binding(4) var<storage, read_write> edge_list: array<u32>;

const FLAG_HIT: u32 = 1u;
const FLAG_BACK: u32 = 2u;

fn normal_at(i: u32) -> vec3<f32> {
    return vec3<f32>(normals[3u * i], normals[3u * i + 1u], normals[3u * i + 2u]);
}

fn is_edge(i: u32, j: u32) -> bool {
    let a = flags[i];
    let b = flags[j];
    let hit_a = (a & FLAG_HIT) != 0u;
    if hit_a != ((b & FLAG_HIT) != 0u) {
        return true;
    }
    if !hit_a {
        return false;
    }
    return (a & FLAG_BACK) != (b & FLAG_BACK) || dot(normal_at(i), normal_at(j)) < view.crease_cos;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let p = id.x;
    let r = id.y;
    if p >= view.width || r >= view.tile_rows {
        return;
    }
    let i = r * view.width + p;
    var mask = 0u;
    if p > 0u && is_edge(i, i - 1u) {
        mask |= 1u;
    }
    if p + 1u < view.width && is_edge(i, i + 1u) {
        mask |= 2u;
    }
    if r > 0u && is_edge(i, i - view.width) {
        mask |= 4u;
    }
    if r + 1u < view.tile_rows && is_edge(i, i + view.width) {
        mask |= 8u;
    }
    if mask != 0u {
        let slot = atomicAdd(&edge_count, 1u);
        edge_list[slot] = i | (mask << 28u);
    }
}

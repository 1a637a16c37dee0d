// Writes the blended colours of antialias.wgsl back into the image (dispatched indirectly,
// one invocation per edge pixel).

// For the DEGREE override that every kernel is created with.
#import shared/layout.wgsl

@group(0) @binding(0) var<storage, read> edge_count: u32;
@group(0) @binding(1) var<storage, read> edge_list: array<u32>;
@group(0) @binding(2) var<storage, read> blended: array<u32>;
@group(0) @binding(3) var<storage, read_write> rgba: array<u32>;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let slot = id.x;
    if slot >= edge_count {
        return;
    }
    rgba[edge_list[slot] & 0x0fffffffu] = blended[slot];
}

// The workgroup counts of the antialiasing passes from the edge count: one invocation
// writes (ceil(count / 64), 1, 1) for dispatch_workgroups_indirect.

// For the DEGREE override that every kernel is created with.
#import shared/layout.wgsl

@group(0) @binding(0) var<storage, read> edge_count: u32;
@group(0) @binding(1) var<storage, read_write> args: array<u32, 3>;

@compute @workgroup_size(1, 1, 1)
fn main() {
    args[0] = (edge_count + 63u) / 64u;
    args[1] = 1u;
    args[2] = 1u;
}

// Roots pass: the smallest root of each ray polynomial on its clip interval [a, b] by
// Mørken–Reimers knot insertion (shared/knot_insertion.wgsl), in f32. Twin:
// surfcast_core::roots::knot_insertion.

#import shared/layout.wgsl
#import shared/roots.wgsl
#import shared/knot_insertion.wgsl

@compute @workgroup_size(ROOTS_GROUP_X, ROOTS_GROUP_Y, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    solve_pixel(id);
}

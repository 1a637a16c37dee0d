// Roots pass: the smallest root of each ray polynomial on its clip interval by Bézier
// subdivision (shared/bezier_subdivision.wgsl), in f32. Twin:
// surfcast_core::roots::bezier_subdivision.

#import shared/layout.wgsl
#import shared/roots.wgsl
#import shared/bezier_subdivision.wgsl

@compute @workgroup_size(ROOTS_GROUP_X, ROOTS_GROUP_Y, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    solve_pixel(id);
}

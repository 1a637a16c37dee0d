// Roots pass: the smallest root of each ray polynomial on its clip interval by the sign marching
// finder (shared/sign_marching.wgsl), in f32.

#import shared/layout.wgsl
#import shared/roots.wgsl
#import shared/sign_marching.wgsl

@compute @workgroup_size(ROOTS_GROUP_X, ROOTS_GROUP_Y, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    solve_pixel(id);
}

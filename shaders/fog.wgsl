// Depth cueing (fog), only when the scene enables it: each hit pixel's colour is mixed with
// the fog colour in linear light, c = (1 - t) c + t c_fog, t = clamp(density (z - z_near) /
// (z_far - z_near), 0, 1). Twin: surfcast_core::effects::apply_fog.

#import shared/layout.wgsl
#import shared/color.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> depth: array<f32>;
@group(0) @binding(2) var<storage, read> flags: array<u32>;
@group(0) @binding(3) var<storage, read_write> rgba: array<u32>;

const FLAG_HIT: u32 = 1u;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let pixel = id.y * view.width + id.x;
    if (flags[pixel] & FLAG_HIT) == 0u {
        return;
    }
    let t = clamp(view.fog_density * (depth[pixel] - view.z_near) / (view.z_far - view.z_near), 0.0, 1.0);
    let mixed = mix(srgb_to_linear(unpack_rgba8(rgba[pixel])), srgb_to_linear(unpack_rgba8(view.fog_rgba)), t);
    rgba[pixel] = pack_rgba8(linear_to_srgb(mixed));
}

// Depth cueing (fog), only when the scene enables it: each hit pixel's colour is mixed with
// the fog colour in linear light, c = (1 - t) c + t c_fog, t = clamp(density (z - z_near) /
// (z_far - z_near), 0, 1). Twin: surfcast_core::effects::apply_fog.

#import shared/layout.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> depth: array<f32>;
@group(0) @binding(2) var<storage, read> flags: array<u32>;
@group(0) @binding(3) var<storage, read_write> rgba: array<u32>;

const FLAG_HIT: u32 = 1u;

fn to_linear(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}

fn to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3<f32>(0.0031308));
}

fn unpack(c: u32) -> vec3<f32> {
    return vec3<f32>(f32(c & 255u), f32((c >> 8u) & 255u), f32((c >> 16u) & 255u)) / 255.0;
}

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
    let mixed = mix(to_linear(unpack(rgba[pixel])), to_linear(unpack(view.fog_rgba)), t);
    let q = vec3<u32>(round(to_srgb(mixed) * 255.0));
    rgba[pixel] = q.x | (q.y << 8u) | (q.z << 16u) | (255u << 24u);
}

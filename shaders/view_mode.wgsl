// View-mode pass, only when the scene shows something other than the shaded image: each pixel
// becomes a picture of one number behind it (depth, normal, iterations, flags). Misses are
// black. Twin: surfcast_core::frame::view_mode_color.

#import shared/layout.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> roots: array<RootOut>;
@group(0) @binding(2) var<storage, read> depth: array<f32>;
@group(0) @binding(3) var<storage, read> normals: array<f32>;
@group(0) @binding(4) var<storage, read> flags: array<u32>;
@group(0) @binding(5) var<storage, read_write> rgba: array<u32>;

const MODE_DEPTH: u32 = 1u;
const MODE_NORMALS: u32 = 2u;
const MODE_ITERATIONS: u32 = 3u;
const MODE_FLAGS: u32 = 4u;
const FLAG_HIT: u32 = 1u;
const FLAG_BACK: u32 = 2u;
const FLAG_SINGULAR: u32 = 4u;
const FLAG_EDGE: u32 = 8u;
const FLAG_SHADOWED: u32 = 16u;

fn pack(c: vec3<f32>) -> u32 {
    let v = vec3<u32>(round(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)) * 255.0));
    return v.x | (v.y << 8u) | (v.z << 16u) | (255u << 24u);
}

// Dark blue → cyan → yellow → white, as surfcast_core::accuracy::heat_color.
fn heat(t: f32) -> vec3<f32> {
    var stops = array<vec3<f32>, 4>(
        vec3<f32>(20.0, 20.0, 80.0),
        vec3<f32>(30.0, 150.0, 200.0),
        vec3<f32>(250.0, 220.0, 60.0),
        vec3<f32>(255.0, 255.0, 255.0),
    );
    let x = clamp(t, 0.0, 1.0) * 3.0;
    let k = min(u32(floor(x)), 2u);
    let f = x - f32(k);
    return round(mix(stops[k], stops[k + 1u], f)) / 255.0;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let pixel = id.y * view.width + id.x;
    let f = flags[pixel];
    let iterations = roots[pixel].iterations;
    let hit = (f & FLAG_HIT) != 0u;
    let shown = hit || (view.view_mode == MODE_ITERATIONS && iterations > 0u)
        || (f & FLAG_SINGULAR) != 0u;
    if !shown {
        rgba[pixel] = 255u << 24u;
        return;
    }
    var c = vec3<f32>(0.0);
    switch view.view_mode {
        case MODE_DEPTH: {
            let t = 1.0 - (depth[pixel] - view.z_near) / (view.z_far - view.z_near);
            c = vec3<f32>(t);
        }
        case MODE_NORMALS: {
            c = 0.5 * (vec3<f32>(normals[3u * pixel], normals[3u * pixel + 1u], normals[3u * pixel + 2u]) + 1.0);
        }
        case MODE_ITERATIONS: {
            c = heat(log2(f32(iterations + 1u)) / log2(f32(view.max_iterations + 1u)));
        }
        default: {
            var k = vec3<f32>(200.0, 200.0, 200.0);
            if (f & FLAG_SINGULAR) != 0u {
                k = vec3<f32>(230.0, 40.0, 160.0);
            } else if (f & FLAG_EDGE) != 0u {
                k = vec3<f32>(240.0, 210.0, 40.0);
            } else if (f & FLAG_BACK) != 0u {
                k = vec3<f32>(70.0, 110.0, 220.0);
            }
            if (f & FLAG_SHADOWED) != 0u {
                k = floor(k * 0.5);
            }
            c = k / 255.0;
        }
    }
    rgba[pixel] = pack(c);
}

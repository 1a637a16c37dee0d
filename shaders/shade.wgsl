// Shading pass (DESIGN §1.6, §2.5): at a hit, the normal ∇f/‖∇f‖ turned to face the eye,
// two-sided Blinn-Phong in linear light, the sRGB RGBA8 pixel and the AOVs (depth, normal,
// flags). Misses get the background. Twin: surfcast_core::render::shade_hit.

#import shared/layout.wgsl
#import shared/monomials.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> shading: Shading;
@group(0) @binding(2) var<storage, read> terms: array<Term>;
@group(0) @binding(3) var<storage, read> roots: array<RootOut>;
// Packed RGBA8, red in the lowest byte (the byte order of an RGBA8 image).
@group(0) @binding(4) var<storage, read_write> rgba: array<u32>;
@group(0) @binding(5) var<storage, read_write> depth: array<f32>;
// Three floats per pixel.
@group(0) @binding(6) var<storage, read_write> normals: array<f32>;
@group(0) @binding(7) var<storage, read_write> flags: array<u32>;

const FLAG_HIT: u32 = 1u;
const FLAG_BACK: u32 = 2u;

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3<f32>(0.0031308));
}

// Ambient + Σ lights radiance (diffuse base max(0, n·l) + specular max(0, n·h)^s).
fn blinn_phong(m: Material, n: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {
    let base = m.color.xyz;
    var out = m.ambient * base;
    for (var i = 0u; i < min(view.light_count, MAX_LIGHTS); i++) {
        let light = shading.lights[i];
        let l = light.direction.xyz;
        let ndl = dot(n, l);
        if ndl <= 0.0 {
            continue;
        }
        let hl = l + to_eye;
        var h = n;
        if dot(hl, hl) > 0.0 {
            h = normalize(hl);
        }
        let ndh = max(dot(n, h), 0.0);
        var spec = 0.0;
        if ndh > 0.0 {
            spec = m.specular * pow(ndh, m.shininess);
        }
        out += light.radiance.xyz * (m.diffuse * base * ndl + spec);
    }
    return out;
}

fn pack_rgba8(c: vec3<f32>) -> u32 {
    let q = vec3<u32>(round(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)) * 255.0));
    return q.x | (q.y << 8u) | (q.z << 16u) | (255u << 24u);
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let p = id.x;
    let tile_row = id.y;
    let pixel = tile_row * view.width + p;
    let root = roots[pixel];
    if (root.status & STATUS_HIT) == 0u {
        rgba[pixel] = view.background;
        depth[pixel] = bitcast<f32>(0x7f800000u);
        normals[3u * pixel] = 0.0;
        normals[3u * pixel + 1u] = 0.0;
        normals[3u * pixel + 2u] = 0.0;
        flags[pixel] = 0u;
        return;
    }
    let uv = tile_uv(view, id);
    let u = uv.x;
    let v = uv.y;
    let dir = direction(view, u, v);
    let to_eye = normalize(-dir);
    let z = view.z_near + root.w * (view.z_far - view.z_near);
    let q = view.eye.xyz + z * dir;
    let g = value_and_gradient(q, degree_of(view)).xyz;
    // Scaled by its largest component first, so that ‖∇f‖ cannot overflow f32.
    let size = max(abs(g.x), max(abs(g.y), abs(g.z)));
    var n = to_eye;
    var back = false;
    if size > 0.0 && size <= 3.4e38 {
        n = normalize(g / size);
        if dot(n, to_eye) < 0.0 {
            n = -n;
            back = true;
        }
    }
    var m = shading.front;
    if back {
        m = shading.back;
    }
    rgba[pixel] = pack_rgba8(linear_to_srgb(blinn_phong(m, n, to_eye)));
    depth[pixel] = z;
    normals[3u * pixel] = n.x;
    normals[3u * pixel + 1u] = n.y;
    normals[3u * pixel + 2u] = n.z;
    flags[pixel] = FLAG_HIT | select(0u, FLAG_BACK, back);
}

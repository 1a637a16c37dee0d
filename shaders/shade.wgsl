// Shading pass (DESIGN §1.6, §2.5), over the hit list (`hit_list.wgsl`): at a hit, the
// normal ∇f/‖∇f‖ turned to face the eye, two-sided Blinn-Phong in linear light with the
// lights the shadow mask leaves unblocked, the sRGB RGBA8 pixel and the AOVs (depth, normal,
// flags). Misses are `shade_misses.wgsl`'s. Twin: surfcast_core::render::shade_hit.

#import shared/layout.wgsl
#import shared/lighting.wgsl

@group(0) @binding(0) var<uniform> view_constants: View;
// The view, copied in before any lane leaves (see `main`).
var<private> view: View;
@group(0) @binding(1) var<uniform> shading: Shading;
@group(0) @binding(2) var<storage, read> terms: array<Term>;
@group(0) @binding(3) var<storage, read> roots: array<RootOut>;
// Bit i: light i is blocked (all zero unless the shadows pass ran).
@group(0) @binding(4) var<storage, read> shadow_mask: array<u32>;
@group(0) @binding(5) var<storage, read> hits: PixelList;
// Packed RGBA8, red in the lowest byte (the byte order of an RGBA8 image).
@group(0) @binding(6) var<storage, read_write> rgba: array<u32>;
@group(0) @binding(7) var<storage, read_write> depth: array<f32>;
// Three floats per pixel.
@group(0) @binding(8) var<storage, read_write> normals: array<f32>;
@group(0) @binding(9) var<storage, read_write> flags: array<u32>;

const FLAG_HIT: u32 = 1u;
const FLAG_BACK: u32 = 2u;
const FLAG_SHADOWED: u32 = 16u;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Before any lane leaves: llvmpipe reads a constant offset for all lanes at once only
    // while every lane is active (after the return it costs twice as much).
    view = view_constants;
    load_coefficients();
    let i = list_index(id, groups);
    if i >= hits.count {
        return;
    }
    let pixel = hits.pixels[i];
    let root = roots[pixel];
    let hit = hit_geometry(tile_uv(view, pixel_id(view, pixel)), root.w);
    let m = material_of(hit.back);
    let shadowed = shadow_mask[pixel];
    let color = blinn_phong(m, hit.point, hit.normal, hit.to_eye, shadowed);
    rgba[pixel] = pack_rgba8(linear_to_srgb(color));
    depth[pixel] = hit.depth;
    normals[3u * pixel] = hit.normal.x;
    normals[3u * pixel + 1u] = hit.normal.y;
    normals[3u * pixel + 2u] = hit.normal.z;
    flags[pixel] = FLAG_HIT | select(0u, FLAG_BACK, hit.back) | select(0u, FLAG_SHADOWED, shadowed != 0u)
        | record_bits(root);
}

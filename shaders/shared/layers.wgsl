// Transparency pass: every surface layer along the ray inside its clip interval, blended with
// its side's alpha. The first layer is the roots pass's hit; after layer w_k the restricted
// polynomial is cut to [w_k + LAYER_GAP, b] and searched again by the scene's root finder
// (`search`, from the finder's file the kernel is compiled with), at most view.layers times. Layers are shaded like
// opaque hits (shadows on the first only) and composited with "over" in linear light, front
// to back with transmittance T (the same sum as back to front), stopping once T <
// MIN_TRANSMITTANCE; what is left of T shows the row's background. Twin:
// surfcast_core::layers::composite.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/lighting.wgsl
#import shared/root_search.wgsl

@group(0) @binding(0) var<uniform> view_constants: View;
// The view, copied in before any lane leaves (see `main`).
var<private> view: View;
@group(0) @binding(1) var<uniform> shading: Shading;
@group(0) @binding(2) var<storage, read> terms: array<Term>;
@group(0) @binding(3) var<storage, read> coefficients: array<f32>;
@group(0) @binding(4) var<storage, read> intervals: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read> roots: array<RootOut>;
@group(0) @binding(6) var<storage, read> shadow_mask: array<u32>;
@group(0) @binding(7) var<storage, read> background: array<u32>;
@group(0) @binding(8) var<storage, read_write> rgba: array<u32>;
// The tile's hits (shared/layout.wgsl `PixelList`): this pass runs on them only.
@group(0) @binding(9) var<storage, read> hits: PixelList;

const LAYER_GAP: f32 = 1e-4;
const MIN_TRANSMITTANCE: f32 = 0.001953125;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) invocation: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Before any lane leaves, as in shade.wgsl; f's coefficients once for the normals of
    // every layer.
    view = view_constants;
    load_coefficients();
    let i = list_index(invocation, groups);
    if i >= hits.count {
        return;
    }
    let pixel = hits.pixels[i];
    let id = pixel_id(view, pixel);
    let root = roots[pixel];
    let d = degree_of(view);
    let n = d + 1u;
    let uv = tile_uv(view, id);
    // The restricted polynomial on [a, b], cut from the left after each layer. Kept apart from
    // the RayInput handed to `search`: naga's SPIR-V backend fails on a pointer to a field of a
    // local struct (keep_right(&ray.c, …)).
    var c: array<f32, MAX_COEFFS>;
    for (var k = 0u; k < n; k++) {
        c[k] = coefficients[pixel * n + k];
    }
    let interval = intervals[pixel];
    var a = interval.x;
    let b = interval.y;
    var color = vec3<f32>(0.0);
    var transmittance = 1.0;
    var w = root.w;
    var count = 0u;
    loop {
        let hit = hit_geometry(uv, w);
        let m = material_of(hit.back);
        let shadowed = select(0u, shadow_mask[pixel], count == 0u);
        color += transmittance * m.color.w * blinn_phong(m, hit.point, hit.normal, hit.to_eye, shadowed);
        transmittance *= 1.0 - m.color.w;
        count++;
        if count >= view.layers || transmittance < MIN_TRANSMITTANCE {
            break;
        }
        let next = w + LAYER_GAP;
        if next >= b {
            break;
        }
        keep_right(&c, n, (next - a) / (b - a));
        a = next;
        var ray: RayInput;
        ray.a = a;
        ray.b = b;
        ray.c = c;
        let r = search(ray, d);
        if (r.status & STATUS_HIT) == 0u {
            break;
        }
        w = r.w;
    }
    let bg = srgb_to_linear(unpack_rgba8(background[view.row_offset + id.y]));
    color += transmittance * bg;
    rgba[pixel] = pack_rgba8(linear_to_srgb(color));
}

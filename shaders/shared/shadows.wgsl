// Shadows pass (hard shadows from the lights that cast them): for every hit and every
// shadow-casting light facing the seen side (n·l > 0), the shadow ray q + t l on [t0, t1] —
// t0 = view.shadow_bias off the surface, t1 where it leaves the clip region (the bounding
// sphere without clipping) or reaches a point light — as a Bernstein polynomial on [0, 1] by
// interpolation at the d + 1 Chebyshev nodes (Ω⁻¹ in `shadow_basis`, DESIGN §1.3 in one
// dimension), searched by the scene's root finder (`search`, from the finder's file the kernel is compiled with).
// Writes bit i of the pixel's mask when light i is blocked. Twin:
// surfcast_core::shadows::shadow_mask.

#import shared/layout.wgsl
#import shared/lighting.wgsl
#import shared/clip_region.wgsl
#import shared/root_search.wgsl

@group(0) @binding(0) var<uniform> view_constants: View;
// The view, copied in before any lane leaves (see `main`).
var<private> view: View;
@group(0) @binding(1) var<uniform> shading: Shading;
@group(0) @binding(2) var<storage, read> terms: array<Term>;
@group(0) @binding(3) var<storage, read> roots: array<RootOut>;
// Ω⁻¹ at the Chebyshev nodes, row-major (d + 1)², then the d + 1 nodes.
@group(0) @binding(4) var<storage, read> shadow_basis: array<f32>;
@group(0) @binding(5) var<storage, read_write> shadow_mask: array<u32>;
// The tile's hits (shared/layout.wgsl `PixelList`): this pass runs on them only; a miss's mask
// stays as the frame cleared it (no light blocked), and no pass reads it.
@group(0) @binding(6) var<storage, read> hits: PixelList;

// [t0, t1] of the shadow ray, t0 > t1 when nothing lies between the surface and the light.
fn shadow_span(q: vec3<f32>, l: vec3<f32>, distance: f32) -> vec2<f32> {
    var exit: f32;
    if view.clip_kind == CLIP_NONE {
        exit = sphere_span(q, l, view.clip.xyz, view.clip.w).y;
    } else {
        let span = clip_span(q, l);
        if !(span.x < span.y) {
            return vec2<f32>(1.0, 0.0);
        }
        exit = span.y;
    }
    return vec2<f32>(view.shadow_bias, min(exit, distance));
}

fn blocked(q: vec3<f32>, l: vec3<f32>, span: vec2<f32>, d: u32) -> bool {
    let n = d + 1u;
    var values: array<f32, MAX_COEFFS>;
    for (var p = 0u; p < n; p++) {
        let s = shadow_basis[n * n + p];
        values[p] = value_and_gradient(q + (span.x + s * (span.y - span.x)) * l, d).w;
    }
    var ray: RayInput;
    ray.a = 0.0;
    ray.b = 1.0;
    for (var i = 0u; i < n; i++) {
        var c = 0.0;
        for (var p = 0u; p < n; p++) {
            c += shadow_basis[i * n + p] * values[p];
        }
        ray.c[i] = c;
    }
    return (search(ray, d).status & STATUS_HIT) != 0u;
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Before any lane leaves, as in shade.wgsl; f's coefficients once for the shading point's
    // normal and every node of every light's shadow ray.
    view = view_constants;
    load_coefficients();
    // `entry`: the loop over the lights below has its own i.
    let entry = list_index(id, groups);
    if entry >= hits.count {
        return;
    }
    let pixel = hits.pixels[entry];
    let root = roots[pixel];
    let d = degree_of(view);
    var mask = 0u;
    if d > 0u {
        let hit = hit_geometry(tile_uv(view, pixel_id(view, pixel)), root.w);
        for (var i = 0u; i < min(view.light_count, MAX_LIGHTS); i++) {
            if shading.lights[i].radiance.w == 0.0 {
                continue;
            }
            let towards = towards_light(i, hit.point);
            if towards.w < 0.0 || dot(hit.normal, towards.xyz) <= 0.0 {
                continue;
            }
            let span = shadow_span(hit.point, towards.xyz, towards.w);
            if span.y > span.x && blocked(hit.point, towards.xyz, span, d) {
                mask |= 1u << i;
            }
        }
    }
    shadow_mask[pixel] = mask;
}

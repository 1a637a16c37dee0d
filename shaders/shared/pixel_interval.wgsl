// The w-interval a pixel's ray is searched on: its clip interval (shared/clip_region.wgsl),
// empty where its screen tile holds no root (tile_bounds.wgsl). The including kernel declares
// `view` and `tile_ranges`. Twin: Frustum::clip_interval and surfcast_core::cull.

#import shared/layout.wgsl
#import shared/clip_region.wgsl

fn pixel_interval(id: vec3<u32>) -> vec2<f32> {
    let uv = tile_uv(view, id);
    // The interval itself is not cut to the tile's w-range: near singular points a shorter
    // interval let f32 noise fake an earlier root (seen on the heart's cusp), and the
    // iterations it saved were 1-11% on the gallery.
    let range = tile_ranges[tile_index(view, id)];
    if !(range.x <= range.y) {
        return vec2<f32>(1.0, 0.0);
    }
    return clip_interval(uv.x, uv.y);
}

// The rays the fused pass runs on (`Resource::RaySpans`), written for each tile by the
// renderer from `Frustum::row_columns`: the columns whose rays can meet the clip region, for
// each group of RAY_ROWS consecutive rows of the tile (`layout::ray_groups`: the hull of its
// rows' columns), so that no pass goes over the pixels outside it. An invocation takes one
// column of a group, its rays in the group's rows. For the tile's G = ⌈R / RAY_ROWS⌉ groups:
// spans[g] (g ≤ G) is the number of (column, group) pairs in the groups above g (spans[G]
// all of them), spans[G + 1 + g] the first column of group g, and spans[2G + 1 + w] the
// group of pair 64 w (the first of workgroup w). The including kernel declares `view` and
// `spans`. Twin: `surfcast_gpu::layout::ray_spans`, which writes them (tested there against
// the walk below).

#import shared/layout.wgsl

// The tile's row groups.
fn ray_groups() -> u32 {
    return (view.tile_rows + RAY_ROWS - 1u) / RAY_ROWS;
}

// The column and row group of pair i < spans[ray_groups()]; its rays are in tile rows
// RAY_ROWS g … RAY_ROWS g + RAY_ROWS - 1 (those below view.tile_rows).
fn span_pixel(i: u32) -> vec2<u32> {
    let rows = ray_groups();
    var r = spans[2u * rows + 1u + i / 64u];
    // A workgroup's pairs run on into the next groups where a group has fewer than 64.
    loop {
        if spans[r + 1u] > i {
            break;
        }
        r += 1u;
    }
    return vec2<u32>(spans[rows + 1u + r] + (i - spans[r]), r);
}

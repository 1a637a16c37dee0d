// The rays the fused pass runs on (`Resource::RaySpans`), written for each tile by the
// renderer from `Frustum::row_columns`: the columns of each row whose rays can meet the clip
// region, so that no pass goes over the pixels outside it. For the tile's R rows:
// spans[r] (r ≤ R) is the number of such rays on the rows above r (spans[R] all of them),
// spans[R + 1 + r] the first such column of row r, and spans[2R + 1 + g] the row of ray 64 g
// (the first of workgroup g). The including kernel declares `view` and `spans`. Twin:
// `surfcast_gpu::layout::ray_spans`, which writes them (tested there against the walk below).

#import shared/layout.wgsl

// The tile pixel (column, row within the tile) of ray i < spans[view.tile_rows].
fn span_pixel(i: u32) -> vec2<u32> {
    let rows = view.tile_rows;
    var r = spans[2u * rows + 1u + i / 64u];
    // A workgroup's rays run on into the next rows where a row has fewer than 64.
    loop {
        if spans[r + 1u] > i {
            break;
        }
        r += 1u;
    }
    return vec2<u32>(spans[rows + 1u + r] + (i - spans[r]), r);
}

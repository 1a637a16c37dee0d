// Iteration statistics of the root records, reduced on the GPU so that a frame drawn into a
// texture (the viewer) can report them without reading the records back: searched rays,
// hits, searches stopped at the cap, the iteration total (64 bits as lo/hi) and maximum.
// Twin: surfcast_core::frame::IterationStats::add over the same records.

#import shared/layout.wgsl

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> roots: array<RootOut>;
// searched, hits, not_converged, total_lo, total_hi, max
@group(0) @binding(2) var<storage, read_write> totals: array<atomic<u32>, 6>;

var<workgroup> group_searched: atomic<u32>;
var<workgroup> group_hits: atomic<u32>;
var<workgroup> group_capped: atomic<u32>;
var<workgroup> group_total: atomic<u32>;
var<workgroup> group_max: atomic<u32>;

@compute @workgroup_size(8, 8, 1)
fn main(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(local_invocation_index) local: u32,
) {
    // The pipelines do not zero workgroup memory (it costs the other kernels time).
    if local == 0u {
        atomicStore(&group_searched, 0u);
        atomicStore(&group_hits, 0u);
        atomicStore(&group_capped, 0u);
        atomicStore(&group_total, 0u);
        atomicStore(&group_max, 0u);
    }
    // Every invocation reaches the barriers, inside the tile or not.
    workgroupBarrier();
    if in_tile(view, id) {
        let r = roots[id.y * view.width + id.x];
        if (r.status & STATUS_SEARCHED) != 0u {
            atomicAdd(&group_searched, 1u);
            atomicAdd(&group_hits, select(0u, 1u, (r.status & STATUS_HIT) != 0u));
            atomicAdd(&group_capped, select(1u, 0u, (r.status & STATUS_CONVERGED) != 0u));
            // 64 invocations × an iteration cap below 2^26 cannot overflow 32 bits.
            atomicAdd(&group_total, r.iterations);
            atomicMax(&group_max, r.iterations);
        }
    }
    workgroupBarrier();
    if local == 0u {
        atomicAdd(&totals[0], atomicLoad(&group_searched));
        atomicAdd(&totals[1], atomicLoad(&group_hits));
        atomicAdd(&totals[2], atomicLoad(&group_capped));
        let add = atomicLoad(&group_total);
        let old = atomicAdd(&totals[3], add);
        // The low word wrapped: carry into the high word.
        if old > 0xffffffffu - add {
            atomicAdd(&totals[4], 1u);
        }
        atomicMax(&totals[5], atomicLoad(&group_max));
    }
}

// Roofline micro-benchmark: the adapter's attainable memory bandwidth, one read and one
// write of 16 bytes per invocation. Bytes moved: 32 × invocations. Twin: the copy itself
// (surfcast_gpu::roofline checks dst = src).

@group(0) @binding(0) var<storage, read> src: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> dst: array<vec4<f32>>;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // 2-D dispatch: more than 65535 workgroups of 64.
    let i = id.y * groups.x * 64u + id.x;
    if i < arrayLength(&src) {
        dst[i] = src[i];
    }
}

// Roofline micro-benchmark: the adapter's attainable f32 multiply-add rate. Each invocation
// runs `ROUNDS` rounds of 8 independent fma chains on vec4<f32> (independent chains hide the
// latency), then writes their sum so that nothing is optimised away. Work: invocations ×
// ROUNDS × 8 chains × 4 lanes × 2 flops. Twin: surfcast_gpu::roofline::fma_twin.

@group(0) @binding(0) var<storage, read_write> sums: array<f32>;

override ROUNDS: u32 = 1024u;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let s = f32(id.x % 7u) * 0.001;
    let m = vec4<f32>(0.9999);
    let c = vec4<f32>(0.0001);
    var a0 = vec4<f32>(s, s + 0.1, s + 0.2, s + 0.3);
    var a1 = a0 + 0.01;
    var a2 = a0 + 0.02;
    var a3 = a0 + 0.03;
    var a4 = a0 + 0.04;
    var a5 = a0 + 0.05;
    var a6 = a0 + 0.06;
    var a7 = a0 + 0.07;
    for (var r = 0u; r < ROUNDS; r++) {
        a0 = fma(a0, m, c);
        a1 = fma(a1, m, c);
        a2 = fma(a2, m, c);
        a3 = fma(a3, m, c);
        a4 = fma(a4, m, c);
        a5 = fma(a5, m, c);
        a6 = fma(a6, m, c);
        a7 = fma(a7, m, c);
    }
    sums[id.x] = dot(a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7, vec4<f32>(1.0));
}

// Column pass of the ray coefficients (DESIGN §1.4): for image column p,
// H_p[j][k] = Σ_i g_ijk B_i^d(u_p), (d + 1)^2 values, once per frame.
// Twin: surfcast_core::ray::column_coefficients.

#import shared/layout.wgsl

@group(0) @binding(0) var<uniform> view: View;
// The view frustum form G, index (i (d+1) + j) (d+1) + k.
@group(0) @binding(1) var<storage, read> form: array<f32>;
// B_i^d(u_p) at index p (d+1) + i.
@group(0) @binding(2) var<storage, read> column_basis: array<f32>;
// H_p[j][k] at index p column_stride(d + 1) + j (d+1) + k.
@group(0) @binding(3) var<storage, read_write> columns: array<f32>;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = degree_of(view) + 1u;
    let jk = id.x;
    let p = id.y;
    if jk >= n * n || p >= view.width {
        return;
    }
    var sum = 0.0;
    for (var i = 0u; i < n; i++) {
        sum += column_basis[p * n + i] * form[i * n * n + jk];
    }
    columns[p * column_stride(n) + jk] = sum;
}

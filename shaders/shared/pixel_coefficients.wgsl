// The ray polynomial of a tile pixel (DESIGN §1.4): c_k = Σ_j H_p[j][k] B_j^d(v_r), (d + 1)^2
// multiply-adds. The including kernel declares `view`, `columns` (H_p of every column) and
// `row_basis` (B_j^d(v_r) of every image row, `row_basis_stride` apart). Twin: surfcast_core::ray::pixel_coefficients.

#import shared/layout.wgsl

fn pixel_coefficients(p: u32, tile_row: u32, n: u32) -> array<f32, MAX_COEFFS> {
    let r = view.row_offset + tile_row;
    var c: array<f32, MAX_COEFFS>;
    for (var j = 0u; j < n; j++) {
        let b = row_basis[r * row_basis_stride(n) + j];
        let h = p * column_stride(n) + j * n;
        for (var k = 0u; k < n; k++) {
            c[k] += b * columns[h + k];
        }
    }
    return c;
}

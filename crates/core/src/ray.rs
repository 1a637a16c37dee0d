//! Per-pixel ray polynomials from the view frustum form (DESIGN §1.4), CPU twins of the
//! ray-coefficient and clip-restriction kernels.
//!
//! For pixel (p, r) with (u, v) = (u_p, v_r), f(L(u, v, w)) = Σ_k c_k B_k^d(w) with
//! c_k = Σ_{i,j} g_ijk B_i^d(u) B_j^d(v). Done separably — first contract i once per image
//! column, H_p\[j\]\[k\] = Σ_i g_ijk B_i(u_p), then j per pixel — the per-pixel cost is (d+1)^2
//! multiply-adds instead of (d+1)^3.

use crate::bernstein;
use crate::vff::FrustumForm;

/// The column pass: H_p\[j\]\[k\] = Σ_i g_ijk B_i^d(u) for one column's u, (d+1)^2 values
/// (index j (d+1) + k) written to `out`.
pub fn column_coefficients(g: &FrustumForm, u: f64, out: &mut [f64]) {
    let n = g.degree() + 1;
    let mut bu = [0.0; crate::poly::MAX_DEGREE as usize + 1];
    bernstein::basis_into(u, &mut bu[..n]);
    out[..n * n].fill(0.0);
    let coeffs = g.coefficients();
    for (i, &b) in bu[..n].iter().enumerate() {
        let slab = &coeffs[i * n * n..(i + 1) * n * n];
        for (o, &s) in out[..n * n].iter_mut().zip(slab) {
            *o += b * s;
        }
    }
}

/// The pixel pass: c_k = Σ_j H\[j\]\[k\] B_j^d(v), d + 1 values written to `out`.
pub fn pixel_coefficients(column: &[f64], degree: usize, v: f64, out: &mut [f64]) {
    let n = degree + 1;
    let mut bv = [0.0; crate::poly::MAX_DEGREE as usize + 1];
    bernstein::basis_into(v, &mut bv[..n]);
    out[..n].fill(0.0);
    for (j, &b) in bv[..n].iter().enumerate() {
        for (o, &h) in out[..n].iter_mut().zip(&column[j * n..(j + 1) * n]) {
            *o += b * h;
        }
    }
}

/// The direct form c_k = Σ_{i,j} g_ijk B_i(u) B_j(v), (d+1)^3 per pixel; for tests.
pub fn ray_coefficients_direct(g: &FrustumForm, u: f64, v: f64) -> Vec<f64> {
    let d = g.degree();
    let (bu, bv) = (bernstein::basis(d, u), bernstein::basis(d, v));
    (0..=d)
        .map(|k| {
            let mut s = 0.0;
            for i in 0..=d {
                for j in 0..=d {
                    s += g.coefficient(i, j, k) * bu[i] * bv[j];
                }
            }
            s
        })
        .collect()
}

/// The clip pass: restricts the ray polynomial to [w0, w1], the ray's part inside the clip
/// sphere, so that its coefficients describe it on that interval (de Casteljau, stable).
pub fn restrict_to_clip(coeffs: &mut [f64], w0: f64, w1: f64) {
    bernstein::restrict_in_place(coeffs, w0, w1);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, ClipSphere, Frustum};
    use crate::parse_equation;
    use crate::vec3::Vec3;

    #[test]
    fn separable_equals_direct_and_reproduces_f_along_the_ray() {
        let f = parse_equation(
            "(x^2+y^2+z^2+0.84)^2-4*(x^2+y^2) + x*y*z",
            &Default::default(),
        )
        .expect("valid");
        let camera = Camera {
            eye: Vec3::new(1.0, 2.0, 4.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 0.0, 1.0),
            fov_y_deg: 35.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 1.6,
        };
        let fr = Frustum::new(&camera, &clip, 7, 5).expect("valid");
        let g = FrustumForm::by_interpolation(&f, &fr);
        let n = g.degree() + 1;
        let mut column = vec![0.0; n * n];
        let mut c = vec![0.0; n];
        for (u, v) in [(0.0, 0.0), (0.3, 0.8), (1.0, 0.5)] {
            column_coefficients(&g, u, &mut column);
            pixel_coefficients(&column, g.degree(), v, &mut c);
            let direct = ray_coefficients_direct(&g, u, v);
            for k in 0..n {
                assert!((c[k] - direct[k]).abs() < 1e-12 * g.max_abs());
            }
            for w in [0.0, 0.4, 1.0] {
                let exact = f.eval(fr.map(u, v, w).to_array());
                assert!((bernstein::eval(&c, w) - exact).abs() < 1e-10 * g.max_abs());
            }
            // The clip restriction keeps the values: p restricted to [w0, w1] at s is p(w0 + s Δ).
            let mut r = c.clone();
            restrict_to_clip(&mut r, 0.2, 0.7);
            let s = 0.35;
            let exact = bernstein::eval(&c, 0.2 + s * 0.5);
            assert!((bernstein::eval(&r, s) - exact).abs() < 1e-12 * g.max_abs());
        }
    }
}

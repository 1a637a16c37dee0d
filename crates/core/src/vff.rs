//! The view frustum form G: g(u, v, w) = f(L(u, v, w)) = Σ g_ijk B_i^d(u) B_j^d(v) B_k^d(w).
//!
//! Each coordinate of L is affine in w for fixed (u, v) and affine in (u, v) for fixed w, so g
//! has degree ≤ d in each variable and the (d+1)^3 coefficients represent it exactly.
//!
//! Two independent routes compute G:
//! - [`FrustumForm::by_interpolation`] (preferred, DESIGN §1.3): sample F_pqr = f(L(x_p, x_q,
//!   x_r)) at Chebyshev nodes and apply Ω^-1 along each axis, Ω_pi = B_i^d(x_p);
//! - [`FrustumForm::by_power_composition`]: expand f∘L symbolically in the power basis of
//!   (u, v, w) by nested Horner steps, then convert each axis to Bernstein form.

use std::sync::OnceLock;

use rayon::prelude::*;

use crate::bernstein;
use crate::camera::Frustum;
use crate::poly::{MAX_DEGREE, Polynomial};

/// The view frustum form: coefficients g_ijk with i along u, j along v, k along w.
#[derive(Clone, Debug, PartialEq)]
pub struct FrustumForm {
    degree: usize,
    /// g_ijk at index (i (d+1) + j) (d+1) + k.
    coefficients: Vec<f64>,
}

/// F_pqr = f(L(x_p, x_q, x_r)) at (p n + q) n + r for the n = `nodes.len()` nodes, a slab of
/// u at a time in parallel: (d + 1)^3 evaluations of f were 0.5 ms of a Sarti dodecic frame
/// on one thread.
fn samples_at(f: &Polynomial, frustum: &Frustum, nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let mut samples = vec![0.0; n * n * n];
    samples
        .par_chunks_mut(n * n)
        .zip(nodes.par_iter())
        .for_each(|(slab, &u)| {
            for (q, &v) in nodes.iter().enumerate() {
                for (r, &w) in nodes.iter().enumerate() {
                    slab[q * n + r] = f.eval(frustum.map(u, v, w).to_array());
                }
            }
        });
    samples
}

/// Chebyshev nodes on [0, 1]: x_p = (1 - cos((2p + 1) π / (2d + 2))) / 2, p = 0..=d.
pub fn chebyshev_nodes(d: usize) -> Vec<f64> {
    (0..=d)
        .map(|p| {
            let theta = (2 * p + 1) as f64 * std::f64::consts::PI / (2 * d + 2) as f64;
            (1.0 - theta.cos()) / 2.0
        })
        .collect()
}

/// Ω^-1 for degree d at Chebyshev nodes, row-major (d+1)×(d+1), computed once per degree.
///
/// Pivoted LU in f64 and one step of iterative refinement X ← X + X (I - Ω X). The condition
/// number κ∞(Ω) is about 2.6e3 at d = 12 and 6.5e5 at d = 20, so the inverse keeps roughly
/// 16 - log10 κ digits.
pub fn collocation_inverse(d: usize) -> &'static [f64] {
    static CACHE: [OnceLock<Vec<f64>>; MAX_DEGREE as usize + 1] =
        [const { OnceLock::new() }; MAX_DEGREE as usize + 1];
    assert!(d >= 1 && d <= MAX_DEGREE as usize, "degree out of range");
    CACHE[d].get_or_init(|| {
        let omega = collocation_matrix(&chebyshev_nodes(d));
        let mut x = invert(&omega, d + 1);
        refine_inverse(&omega, &mut x, d + 1);
        x
    })
}

/// Ω_pi = B_i^d(x_p), row-major.
pub fn collocation_matrix(nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let mut m = vec![0.0; n * n];
    for (p, &x) in nodes.iter().enumerate() {
        bernstein::basis_into(x, &mut m[p * n..(p + 1) * n]);
    }
    m
}

/// Equispaced nodes on [0, 1]: x_p = p / d, p = 0..=d (the classical alternative; for the
/// accuracy study's comparison).
pub fn equispaced_nodes(d: usize) -> Vec<f64> {
    (0..=d).map(|p| p as f64 / d.max(1) as f64).collect()
}

/// Ω^-1 at arbitrary distinct nodes (row-major), by the same LU and refinement as
/// [`collocation_inverse`], uncached.
pub fn collocation_inverse_at(nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let omega = collocation_matrix(nodes);
    let mut x = invert(&omega, n);
    refine_inverse(&omega, &mut x, n);
    x
}

/// ∞-norm condition number κ(Ω) at arbitrary nodes.
pub fn condition_at(nodes: &[f64]) -> f64 {
    let n = nodes.len();
    norm_inf(&collocation_matrix(nodes), n) * norm_inf(&collocation_inverse_at(nodes), n)
}

/// ∞-norm condition number κ(Ω) = ‖Ω‖∞ ‖Ω^-1‖∞ at Chebyshev nodes.
pub fn collocation_condition(d: usize) -> f64 {
    let n = d + 1;
    let omega = collocation_matrix(&chebyshev_nodes(d));
    norm_inf(&omega, n) * norm_inf(collocation_inverse(d), n)
}

fn norm_inf(m: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|r| m[r * n..(r + 1) * n].iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Inverse by LU with partial pivoting. Ω is nonsingular for distinct nodes.
fn invert(a: &[f64], n: usize) -> Vec<f64> {
    let mut lu = a.to_vec();
    let mut perm: Vec<usize> = (0..n).collect();
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| lu[i * n + col].abs().total_cmp(&lu[j * n + col].abs()))
            .unwrap_or(col);
        if pivot != col {
            for k in 0..n {
                lu.swap(col * n + k, pivot * n + k);
            }
            perm.swap(col, pivot);
        }
        let diag = lu[col * n + col];
        for r in col + 1..n {
            let factor = lu[r * n + col] / diag;
            lu[r * n + col] = factor;
            for k in col + 1..n {
                lu[r * n + k] -= factor * lu[col * n + k];
            }
        }
    }
    let mut inv = vec![0.0; n * n];
    let mut y = vec![0.0; n];
    for e in 0..n {
        // Solve L U x = P e_e.
        for r in 0..n {
            let mut s = if perm[r] == e { 1.0 } else { 0.0 };
            for k in 0..r {
                s -= lu[r * n + k] * y[k];
            }
            y[r] = s;
        }
        for r in (0..n).rev() {
            let mut s = y[r];
            for k in r + 1..n {
                s -= lu[r * n + k] * inv[k * n + e];
            }
            inv[r * n + e] = s / lu[r * n + r];
        }
    }
    inv
}

fn refine_inverse(a: &[f64], x: &mut [f64], n: usize) {
    // R = I - A X; X ← X + X R.
    let mut r = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            let s: f64 = (0..n).map(|k| a[i * n + k] * x[k * n + j]).sum();
            r[i * n + j] = if i == j { 1.0 } else { 0.0 } - s;
        }
    }
    let mut correction = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            correction[i * n + j] = (0..n).map(|k| x[i * n + k] * r[k * n + j]).sum();
        }
    }
    for (xi, ci) in x.iter_mut().zip(correction) {
        *xi += ci;
    }
}

/// Applies the (n×n, row-major) matrix `m` along `axis` of the n×n×n tensor `t`:
/// out[.., p, ..] = Σ_q m[p][q] t[.., q, ..].
fn apply_along_axis(m: &[f64], t: &[f64], n: usize, axis: usize) -> Vec<f64> {
    let stride = [n * n, n, 1][axis];
    let mut out = vec![0.0; t.len()];
    for base in 0..t.len() {
        // Visit each line along `axis` once, from its first element.
        if !(base / stride).is_multiple_of(n) {
            continue;
        }
        for p in 0..n {
            let mut s = 0.0;
            for q in 0..n {
                s += m[p * n + q] * t[base + q * stride];
            }
            out[base + p * stride] = s;
        }
    }
    out
}

impl FrustumForm {
    /// G by interpolation at Chebyshev nodes (DESIGN §1.3): (d+1)^3 evaluations of f and three
    /// products with the cached Ω^-1, (d+1)^4 multiply-adds each.
    pub fn by_interpolation(f: &Polynomial, frustum: &Frustum) -> FrustumForm {
        let d = f.degree() as usize;
        let n = d + 1;
        let nodes = chebyshev_nodes(d);
        let inv = collocation_inverse(d);
        let mut g = samples_at(f, frustum, &nodes);
        for axis in 0..3 {
            g = apply_along_axis(inv, &g, n, axis);
        }
        FrustumForm {
            degree: d,
            coefficients: g,
        }
    }

    /// G by interpolation at the given d + 1 nodes on each axis (any distinct nodes; for the
    /// accuracy study's node comparison; [`FrustumForm::by_interpolation`] is this at the
    /// Chebyshev nodes with the cached inverse).
    pub fn by_interpolation_at(f: &Polynomial, frustum: &Frustum, nodes: &[f64]) -> FrustumForm {
        let d = f.degree() as usize;
        let n = d + 1;
        assert_eq!(nodes.len(), n, "one node per coefficient");
        let inv = collocation_inverse_at(nodes);
        let mut g = samples_at(f, frustum, nodes);
        for axis in 0..3 {
            g = apply_along_axis(&inv, &g, n, axis);
        }
        FrustumForm {
            degree: d,
            coefficients: g,
        }
    }

    /// G computed entirely in f32 arithmetic (f evaluated in f32 at the Chebyshev nodes, Ω^-1
    /// rounded to f32, the three products in f32): what a GPU that built G itself in f32 would
    /// get, to compare with G computed in f64 and rounded to f32.
    pub fn by_interpolation_in_f32(f: &Polynomial, frustum: &Frustum) -> Vec<f32> {
        let d = f.degree() as usize;
        let n = d + 1;
        let nodes = chebyshev_nodes(d);
        let eval32 = |q: [f64; 3]| -> f32 {
            let q = q.map(|x| x as f32);
            f.terms()
                .iter()
                .map(|t| {
                    let [i, j, k] = t.exponents;
                    t.coefficient as f32
                        * q[0].powi(i as i32)
                        * q[1].powi(j as i32)
                        * q[2].powi(k as i32)
                })
                .sum()
        };
        let mut g = vec![0.0f32; n * n * n];
        for (p, &u) in nodes.iter().enumerate() {
            for (q, &v) in nodes.iter().enumerate() {
                for (r, &w) in nodes.iter().enumerate() {
                    g[(p * n + q) * n + r] = eval32(frustum.map(u, v, w).to_array());
                }
            }
        }
        let inv: Vec<f32> = collocation_inverse(d).iter().map(|&x| x as f32).collect();
        for axis in 0..3 {
            let stride = [n * n, n, 1][axis];
            let mut out = vec![0.0f32; g.len()];
            for base in (0..g.len()).filter(|b| (b / stride).is_multiple_of(n)) {
                for p in 0..n {
                    out[base + p * stride] =
                        (0..n).map(|q| inv[p * n + q] * g[base + q * stride]).sum();
                }
            }
            g = out;
        }
        g
    }

    /// G by symbolic composition in the power basis, independent of the interpolation route.
    ///
    /// Each world coordinate of L is trilinear in (u, v, w):
    /// X_c = e_c + (z_near + w Δz)(a_c + b_c u + c_c v) with a = fwd - tx right - ty up,
    /// b = 2 tx right, c = 2 ty up. f = Σ_i X^i Σ_j Y^j Σ_k f_ijk Z^k is expanded by nested
    /// Horner steps, each a multiplication of a dense (d+1)^3 power tensor by a trilinear factor;
    /// every intermediate has total degree ≤ d in (x, y, z), hence degree ≤ d in each of u, v, w.
    /// The power tensor is then converted to Bernstein form along each axis.
    pub fn by_power_composition(f: &Polynomial, frustum: &Frustum) -> FrustumForm {
        let d = f.degree() as usize;
        let n = d + 1;
        let a = frustum.fwd - frustum.right * frustum.tx - frustum.up * frustum.ty;
        let b = frustum.right * (2.0 * frustum.tx);
        let c = frustum.up * (2.0 * frustum.ty);
        let (zn, dz) = (frustum.z_near, frustum.z_far - frustum.z_near);
        let e = frustum.eye.to_array();
        let (a, b, c) = (a.to_array(), b.to_array(), c.to_array());
        // Trilinear factors indexed by (u bit, v bit, w bit) = 4 iu + 2 iv + iw.
        let factors: [[f64; 8]; 3] = std::array::from_fn(|axis| {
            let mut l = [0.0; 8];
            l[0] = e[axis] + zn * a[axis];
            l[4] = zn * b[axis];
            l[2] = zn * c[axis];
            l[1] = dz * a[axis];
            l[5] = dz * b[axis];
            l[3] = dz * c[axis];
            l
        });
        // Nested coefficient lookup: f_ijk.
        let mut dense = vec![0.0; n * n * n];
        for t in f.terms() {
            let [i, j, k] = t.exponents.map(|x| x as usize);
            dense[(i * n + j) * n + k] = t.coefficient;
        }
        let horner = |coeffs: &dyn Fn(usize) -> Tensor, count: usize, factor: &[f64; 8]| {
            let mut acc = coeffs(count - 1);
            for m in (0..count - 1).rev() {
                acc = acc.mul_trilinear(factor);
                acc.add_assign(&coeffs(m));
            }
            acc
        };
        let q = |i: usize, j: usize| {
            let constant = |k: usize| Tensor::constant(n, dense[(i * n + j) * n + k]);
            horner(&constant, d - i - j + 1, &factors[2])
        };
        let r = |i: usize| horner(&|j| q(i, j), d - i + 1, &factors[1]);
        let power = horner(&r, d + 1, &factors[0]);
        // Power → Bernstein along each axis: c_i = Σ_{j ≤ i} C(i, j) / C(d, j) a_j.
        let mut conversion = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                conversion[i * n + j] = bernstein::binomial(i, j) / bernstein::binomial(d, j);
            }
        }
        let mut g = power.data;
        for axis in 0..3 {
            g = apply_along_axis(&conversion, &g, n, axis);
        }
        FrustumForm {
            degree: d,
            coefficients: g,
        }
    }

    /// A form from its (d+1)^3 coefficients, g_ijk at index (i (d+1) + j) (d+1) + k; `None`
    /// when the count does not match the degree.
    pub fn from_coefficients(degree: usize, coefficients: Vec<f64>) -> Option<FrustumForm> {
        (coefficients.len() == (degree + 1).pow(3)).then_some(FrustumForm {
            degree,
            coefficients,
        })
    }

    pub fn degree(&self) -> usize {
        self.degree
    }

    /// All (d+1)^3 coefficients, g_ijk at index (i (d+1) + j) (d+1) + k.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    pub fn coefficient(&self, i: usize, j: usize, k: usize) -> f64 {
        let n = self.degree + 1;
        self.coefficients[(i * n + j) * n + k]
    }

    /// max |g_ijk|, the natural scale for errors in g (|g| ≤ max |g_ijk| on the unit cube).
    pub fn max_abs(&self) -> f64 {
        self.coefficients
            .iter()
            .fold(0.0, |m: f64, x| m.max(x.abs()))
    }

    /// max over `points` of |g(u, v, w) - f(L(u, v, w))| / max |g_ijk|: how well the form
    /// reproduces the surface's polynomial along the frustum, relative to its own scale.
    pub fn reproduction_error(
        &self,
        f: &Polynomial,
        frustum: &Frustum,
        points: &[[f64; 3]],
    ) -> f64 {
        let scale = self.max_abs();
        points
            .iter()
            .map(|&[u, v, w]| {
                (self.eval(u, v, w) - f.eval(frustum.map(u, v, w).to_array())).abs() / scale
            })
            .fold(0.0, f64::max)
    }

    /// g(u, v, w) = Σ g_ijk B_i(u) B_j(v) B_k(w).
    pub fn eval(&self, u: f64, v: f64, w: f64) -> f64 {
        let (bu, bv, bw) = (
            bernstein::basis(self.degree, u),
            bernstein::basis(self.degree, v),
            bernstein::basis(self.degree, w),
        );
        let n = self.degree + 1;
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                let bij = bu[i] * bv[j];
                for k in 0..n {
                    s += self.coefficients[(i * n + j) * n + k] * bij * bw[k];
                }
            }
        }
        s
    }
}

/// A dense power-basis tensor Σ t_abc u^a v^b w^c with a, b, c ≤ n - 1.
struct Tensor {
    n: usize,
    data: Vec<f64>,
}

impl Tensor {
    fn constant(n: usize, c: f64) -> Tensor {
        let mut data = vec![0.0; n * n * n];
        data[0] = c;
        Tensor { n, data }
    }

    fn add_assign(&mut self, o: &Tensor) {
        for (a, b) in self.data.iter_mut().zip(&o.data) {
            *a += b;
        }
    }

    /// self · l where l = Σ l[4 iu + 2 iv + iw] u^iu v^iv w^iw; terms beyond degree n - 1 are
    /// zero by construction (see `by_power_composition`) and skipped.
    fn mul_trilinear(&self, l: &[f64; 8]) -> Tensor {
        let n = self.n;
        let mut out = vec![0.0; n * n * n];
        for a in 0..n {
            for b in 0..n {
                for c in 0..n {
                    let t = self.data[(a * n + b) * n + c];
                    if t == 0.0 {
                        continue;
                    }
                    for (bits, &lv) in l.iter().enumerate() {
                        if lv == 0.0 {
                            continue;
                        }
                        let (da, db, dc) = (bits >> 2, (bits >> 1) & 1, bits & 1);
                        let (ra, rb, rc) = (a + da, b + db, c + dc);
                        if ra < n && rb < n && rc < n {
                            out[(ra * n + rb) * n + rc] += t * lv;
                        }
                    }
                }
            }
        }
        Tensor { n, data: out }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, ClipSphere};
    use crate::vec3::Vec3;

    #[test]
    fn collocation_inverse_has_small_residual_and_known_condition() {
        for d in 1..=24 {
            let n = d + 1;
            let omega = collocation_matrix(&chebyshev_nodes(d));
            let inv = collocation_inverse(d);
            let mut worst: f64 = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let s: f64 = (0..n).map(|k| omega[i * n + k] * inv[k * n + j]).sum();
                    worst = worst.max((s - if i == j { 1.0 } else { 0.0 }).abs());
                }
            }
            // Residual ≤ κ eps with κ ≤ 1e8 up to d = 24.
            assert!(worst < 1e-9, "d = {d}: residual {worst}");
        }
        // DESIGN §1.3 quotes κ ≈ 2.6e3 at d = 12 and 6.5e5 at d = 20.
        let k12 = collocation_condition(12);
        let k20 = collocation_condition(20);
        assert!((1e3..1e4).contains(&k12), "κ(12) = {k12}");
        assert!((1e5..3e6).contains(&k20), "κ(20) = {k20}");
    }

    pub(crate) fn test_frustum() -> Frustum {
        let camera = Camera {
            eye: Vec3::new(2.5, 1.5, 3.5),
            target: Vec3::new(0.1, -0.1, 0.0),
            up: Vec3::new(0.0, 0.0, 1.0),
            fov_y_deg: 38.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 1.5,
        };
        Frustum::new(&camera, &clip, 64, 48).expect("valid")
    }

    pub(crate) fn sample_points(count: usize) -> Vec<[f64; 3]> {
        // A fixed low-discrepancy set (golden-ratio steps) plus the cube's corners.
        let phi = [0.7548776662466927, 0.5698402909980532, 0.4301597090019468];
        let mut pts: Vec<[f64; 3]> = (0..count)
            .map(|n| phi.map(|a| ((n as f64 + 0.5) * a).fract()))
            .collect();
        for c in 0..8 {
            pts.push([(c & 1) as f64, ((c >> 1) & 1) as f64, ((c >> 2) & 1) as f64]);
        }
        pts
    }

    #[test]
    fn interpolation_reproduces_f_and_agrees_with_power_composition() {
        let fr = test_frustum();
        let pts = sample_points(200);
        for d in 1..=12 {
            let f = Polynomial::random_dense(d, 100 + u64::from(d));
            let g = FrustumForm::by_interpolation(&f, &fr);
            let err = g.reproduction_error(&f, &fr, &pts);
            // Issue bound: 1e-10 relative to max |g_ijk| for every degree up to 12.
            assert!(err < 1e-10, "d = {d}: reproduction error {err:e}");
            let p = FrustumForm::by_power_composition(&f, &fr);
            let p_err = p.reproduction_error(&f, &fr, &pts);
            assert!(p_err < 1e-10, "d = {d}: power route error {p_err:e}");
            // Both routes represent the same polynomial exactly, so their coefficients agree
            // to the sum of their rounding errors. Ω's rows sum to 1, so ‖Ω^-1‖∞ = κ(Ω), and
            // the three axis products amplify the samples' rounding (≤ eps max|g|) by at most
            // κ^3 (κ ≈ 1.5e3 at d = 11 gives 7e-7; measured about 2e-9).
            let bound = collocation_condition(d as usize).powi(3) * f64::EPSILON;
            let scale = g.max_abs();
            let worst = g
                .coefficients()
                .iter()
                .zip(p.coefficients())
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0, f64::max);
            assert!(
                worst < bound.max(1e-13),
                "d = {d}: routes differ by {worst:e} > {bound:e}"
            );
        }
    }

    #[test]
    fn sphere_form_matches_by_hand() {
        // f = x^2 + y^2 + z^2 - 1 seen from (0, 0, 5): at the frustum centre g(1/2, 1/2, w) is
        // (depth(w) - 5)^2 - 1.
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 30.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 1.5,
        };
        let fr = Frustum::new(&camera, &clip, 9, 9).expect("valid");
        let f = Polynomial::from_terms([
            ([2, 0, 0], 1.0),
            ([0, 2, 0], 1.0),
            ([0, 0, 2], 1.0),
            ([0, 0, 0], -1.0),
        ]);
        let g = FrustumForm::by_interpolation(&f, &fr);
        for w in [0.0, 0.25, 0.5, 1.0] {
            let z = fr.depth(w);
            assert!((g.eval(0.5, 0.5, w) - ((z - 5.0).powi(2) - 1.0)).abs() < 1e-12);
        }
    }
}

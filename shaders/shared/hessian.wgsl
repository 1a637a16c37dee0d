// f, ∇f and the Hessian of f in f32 from f's monomials (for silhouette antialiasing); the
// including kernel binds `terms` (array<Term>) and `view` (View). Twin:
// surfcast_core::poly::Polynomial::{eval_with_gradient, hessian}.

#import shared/layout.wgsl

// x^0..x^d, y^0..y^d, z^0..z^d of one point.
struct Powers {
    x: array<f32, MAX_COEFFS>,
    y: array<f32, MAX_COEFFS>,
    z: array<f32, MAX_COEFFS>,
}

fn powers(q: vec3<f32>, d: u32) -> Powers {
    var p: Powers;
    p.x[0] = 1.0;
    p.y[0] = 1.0;
    p.z[0] = 1.0;
    for (var i = 1u; i <= d; i++) {
        p.x[i] = p.x[i - 1u] * q.x;
        p.y[i] = p.y[i - 1u] * q.y;
        p.z[i] = p.z[i - 1u] * q.z;
    }
    return p;
}

struct Derivatives {
    value: f32,
    gradient: vec3<f32>,
    hessian: mat3x3<f32>,
}

// x^e differentiated `times` times: e (e - 1) … x^(e - times), from a table of powers.
fn power_derivative(p: array<f32, MAX_COEFFS>, e: u32, times: u32) -> f32 {
    if e < times {
        return 0.0;
    }
    var falling = 1.0;
    for (var t = 0u; t < times; t++) {
        falling *= f32(e - t);
    }
    return falling * p[e - times];
}

// f, ∇f and the Hessian of f at q (for silhouette antialiasing). Twin:
// surfcast_core::poly::Polynomial::{eval_with_gradient, hessian}.
fn value_gradient_hessian(q: vec3<f32>, d: u32) -> Derivatives {
    let pw = powers(q, d);
    let px = pw.x;
    let py = pw.y;
    let pz = pw.z;
    var out: Derivatives;
    out.value = 0.0;
    out.gradient = vec3<f32>(0.0);
    out.hessian = mat3x3<f32>(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var t = 0u; t < view.term_count; t++) {
        let term = terms[t];
        let c = term.coefficient;
        let x0 = px[term.x];
        let y0 = py[term.y];
        let z0 = pz[term.z];
        let x1 = power_derivative(px, term.x, 1u);
        let y1 = power_derivative(py, term.y, 1u);
        let z1 = power_derivative(pz, term.z, 1u);
        out.value += c * x0 * y0 * z0;
        out.gradient += c * vec3<f32>(x1 * y0 * z0, x0 * y1 * z0, x0 * y0 * z1);
        let xx = power_derivative(px, term.x, 2u) * y0 * z0;
        let yy = x0 * power_derivative(py, term.y, 2u) * z0;
        let zz = x0 * y0 * power_derivative(pz, term.z, 2u);
        let xy = x1 * y1 * z0;
        let xz = x1 * y0 * z1;
        let yz = x0 * y1 * z1;
        out.hessian += c * mat3x3<f32>(vec3<f32>(xx, xy, xz), vec3<f32>(xy, yy, yz), vec3<f32>(xz, yz, zz));
    }
    return out;
}

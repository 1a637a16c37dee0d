// f and ∇f in f32 from f's monomials; the including kernel binds `terms` (array<Term>) and
// `view` (View). Twin: surfcast_core::poly::Polynomial::eval_with_gradient.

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

// (x^e, x^(e-1)), x^(-1) read as 1, by the products that build `powers` (1, 1·x, (1·x)·x, …).
// The exponent is the same on every invocation (the term loop is uniform), so this loop runs
// the same steps on every lane, where reading a table of powers at the term's exponent is a
// gather from per-invocation memory (the shading pass of the Barth sextic at 512², lavapipe:
// 20 ms with the table, 14.6 with this loop).
fn power_and_below(x: f32, e: u32) -> vec2<f32> {
    var at = 1.0;
    var below = 1.0;
    for (var i = 0u; i < e; i++) {
        below = at;
        at = at * x;
    }
    return vec2<f32>(at, below);
}

// (∇f(q), f(q)) in xyz and w.
fn value_and_gradient(q: vec3<f32>, d: u32) -> vec4<f32> {
    var out = vec4<f32>(0.0);
    for (var t = 0u; t < view.term_count; t++) {
        let term = terms[t];
        let c = term.coefficient;
        let x = power_and_below(q.x, term.x);
        let y = power_and_below(q.y, term.y);
        let z = power_and_below(q.z, term.z);
        out.w += c * x.x * y.x * z.x;
        if term.x > 0u {
            out.x += c * f32(term.x) * x.y * y.x * z.x;
        }
        if term.y > 0u {
            out.y += c * f32(term.y) * x.x * y.y * z.x;
        }
        if term.z > 0u {
            out.z += c * f32(term.z) * x.x * y.x * z.y;
        }
    }
    return out;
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

// f and ∇f in f64 from f's monomials, for the polishing pass; the including kernel binds
// `coefficients64` (array<f64>, in the order of `terms`), `terms` (array<Term>) and `view`.
// Twin: surfcast_core::poly::Polynomial::eval_with_gradient. Kernels compiled for one
// polynomial import a generated replacement with the same arithmetic
// Reads f's coefficients into the invocation, once before its evaluations: a no-op here (the
// loop reads the buffer); the generated replacement (surfcast_gpu::generated::monomials)
// keeps them in registers. Every kernel that evaluates f calls it first.
fn load_coefficients64() {}

// (surfcast_gpu::generated::monomials).

#import shared/layout.wgsl

// (x^e, x^(e-1)) in f64, as `power_and_below` of shared/monomials.wgsl builds them.
fn power_and_below64(x: f64, e: u32) -> vec2<f64> {
    var at = 1.0lf;
    var below = 1.0lf;
    for (var i = 0u; i < e; i++) {
        below = at;
        at = at * x;
    }
    return vec2<f64>(at, below);
}

// (f(q), ∇f(q)) in f64.
fn value_and_gradient(q: vec3<f64>, d: u32) -> vec4<f64> {
    var out = vec4<f64>(0.0lf);
    for (var t = 0u; t < view.term_count; t++) {
        let term = terms[t];
        let c = coefficients64[t];
        let x = power_and_below64(q.x, term.x);
        let y = power_and_below64(q.y, term.y);
        let z = power_and_below64(q.z, term.z);
        out.w += c * x.x * y.x * z.x;
        if term.x > 0u {
            out.x += c * f64(term.x) * x.y * y.x * z.x;
        }
        if term.y > 0u {
            out.y += c * f64(term.y) * x.x * y.y * z.x;
        }
        if term.z > 0u {
            out.z += c * f64(term.z) * x.x * y.x * z.y;
        }
    }
    return out;
}


// f and ∇f in f32 from f's monomials; the including kernel binds `terms` (array<Term>) and
// `view` (View). Twin: surfcast_core::poly::Polynomial::eval_with_gradient. Kernels compiled
// for one polynomial import a generated replacement with the same arithmetic
// Reads f's coefficients into the invocation, once before its evaluations: a no-op here (the
// loop reads the buffer); the generated replacement (surfcast_gpu::generated::monomials)
// keeps them in registers. Every kernel that evaluates f calls it first.
fn load_coefficients() {}

// (surfcast_gpu::generated::monomials).

// (x^e, x^(e-1)), x^(-1) read as 1, by the products `powers` (shared/hessian.wgsl) builds
// (1, 1·x, (1·x)·x, …).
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

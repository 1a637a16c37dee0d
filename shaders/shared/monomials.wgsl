// f and ∇f in f32 from f's monomials; the including kernel binds `terms` (array<Term>) and
// `view` (View). Twin: surfcast_core::poly::Polynomial::eval_with_gradient.

// (∇f(q), f(q)) in xyz and w, with the powers of each coordinate tabulated once.
fn value_and_gradient(q: vec3<f32>, d: u32) -> vec4<f32> {
    var px: array<f32, MAX_COEFFS>;
    var py: array<f32, MAX_COEFFS>;
    var pz: array<f32, MAX_COEFFS>;
    px[0] = 1.0;
    py[0] = 1.0;
    pz[0] = 1.0;
    for (var i = 1u; i <= d; i++) {
        px[i] = px[i - 1u] * q.x;
        py[i] = py[i - 1u] * q.y;
        pz[i] = pz[i - 1u] * q.z;
    }
    var out = vec4<f32>(0.0);
    for (var t = 0u; t < view.term_count; t++) {
        let term = terms[t];
        let c = term.coefficient;
        out.w += c * px[term.x] * py[term.y] * pz[term.z];
        if term.x > 0u {
            out.x += c * f32(term.x) * px[term.x - 1u] * py[term.y] * pz[term.z];
        }
        if term.y > 0u {
            out.y += c * f32(term.y) * px[term.x] * py[term.y - 1u] * pz[term.z];
        }
        if term.z > 0u {
            out.z += c * f32(term.z) * px[term.x] * py[term.y] * pz[term.z - 1u];
        }
    }
    return out;
}

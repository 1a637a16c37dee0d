// Pieces of the root searches shared by every kernel that runs one (roots, shadows, layers):
// root records and the ray input. No bindings: the including kernel declares `view`.

fn found(x: f32, iterations: u32, converged: bool) -> RootOut {
    var status = STATUS_SEARCHED | STATUS_HIT;
    if converged {
        status |= STATUS_CONVERGED;
    }
    return RootOut(x, iterations, status, 0u);
}

fn missed(iterations: u32) -> RootOut {
    return RootOut(0.0, iterations, STATUS_SEARCHED | STATUS_CONVERGED, 0u);
}

// The smallest k with c_k = 0 or with c_{k-1}, c_k of opposite signs; n when there is none.
fn first_sign_change(c: ptr<function, array<f32, WINDOW>>, n: u32) -> u32 {
    for (var k = 0u; k < n; k++) {
        if (*c)[k] == 0.0 || (k > 0u && opposite((*c)[k - 1u], (*c)[k])) {
            return k;
        }
    }
    return n;
}

// The ray's pixel, its interval and its coefficients; `n` is the number read.
struct RayInput {
    pixel: u32,
    a: f32,
    b: f32,
    c: array<f32, MAX_COEFFS>,
}

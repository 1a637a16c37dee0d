// Bernstein helpers on fixed arrays of MAX_COEFFS entries; n = d + 1 live entries.
// Twins: surfcast_core::bernstein (keep_left_in_place, keep_right_in_place, eval).

fn opposite(p: f32, q: f32) -> bool {
    return (p > 0.0 && q < 0.0) || (p < 0.0 && q > 0.0);
}

// c := coefficients of p on [0, t].
fn keep_left(c: ptr<function, array<f32, MAX_COEFFS>>, n: u32, t: f32) {
    let s = 1.0 - t;
    for (var r = 1u; r < n; r++) {
        for (var i = n - 1u; i >= r; i--) {
            (*c)[i] = s * (*c)[i - 1u] + t * (*c)[i];
        }
    }
}

// c := coefficients of p on [t, 1].
fn keep_right(c: ptr<function, array<f32, MAX_COEFFS>>, n: u32, t: f32) {
    let s = 1.0 - t;
    for (var r = 1u; r < n; r++) {
        for (var i = 0u; i < n - r; i++) {
            (*c)[i] = s * (*c)[i] + t * (*c)[i + 1u];
        }
    }
}

// p(t) by de Casteljau (a copy is made, the argument is untouched).
fn bernstein_eval(c: array<f32, MAX_COEFFS>, n: u32, t: f32) -> f32 {
    var b = c;
    let s = 1.0 - t;
    for (var r = 1u; r < n; r++) {
        for (var i = 0u; i < n - r; i++) {
            b[i] = s * b[i] + t * b[i + 1u];
        }
    }
    return b[0];
}

// Whether the estimate x of a zero of p(t) = Σ c_i B_i((t - a) / (b - a)) can be accepted:
// p changes sign within ±tol of x, or |p(x)| is at the rounding level of its evaluation
// (64 ε Σ|c_i|, ε of f32). Twin: surfcast_core::roots::accept.
fn accept(c: array<f32, MAX_COEFFS>, n: u32, a: f32, b: f32, x: f32, tol: f32) -> bool {
    let lo = bernstein_eval(c, n, clamp((x - tol - a) / (b - a), 0.0, 1.0));
    let hi = bernstein_eval(c, n, clamp((x + tol - a) / (b - a), 0.0, 1.0));
    if lo == 0.0 || hi == 0.0 || opposite(lo, hi) {
        return true;
    }
    var size = 0.0;
    for (var i = 0u; i < n; i++) {
        size += abs(c[i]);
    }
    return abs(bernstein_eval(c, n, clamp((x - a) / (b - a), 0.0, 1.0))) <= 64.0 * F32_EPSILON * size;
}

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

// c := coefficients of p on [a, b] ⊂ [0, 1]. As surfcast_core::bernstein::restrict_in_place:
// the second parameter is a ratio whose denominator max(b, 1 - a) is at least 1/2.
fn restrict_to(c: ptr<function, array<f32, MAX_COEFFS>>, n: u32, a: f32, b: f32) {
    if a == 0.0 && b == 1.0 {
        return;
    }
    if b >= 1.0 - a {
        keep_left(c, n, b);
        keep_right(c, n, a / b);
    } else {
        keep_right(c, n, a);
        keep_left(c, n, (b - a) / (1.0 - a));
    }
}

// Sign changes in the coefficient sequence, zeros skipped.
fn sign_variations(c: ptr<function, array<f32, MAX_COEFFS>>, n: u32) -> u32 {
    var count = 0u;
    var last = 0.0;
    for (var i = 0u; i < n; i++) {
        let x = (*c)[i];
        if x != 0.0 {
            if last != 0.0 && (x > 0.0) != (last > 0.0) {
                count++;
            }
            last = x;
        }
    }
    return count;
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

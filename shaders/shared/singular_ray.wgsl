// The place along a missed ray where its polynomial's size is smallest, for the singular
// points pass (singular.wgsl): 4(d + 1) + 1 samples, then golden section on the best
// sample's bracket. The including kernel declares `coefficients` (the ray polynomials
// restricted to their clip intervals). Kernels generated per degree replace this file by
// the same arithmetic with the ray in registers (surfcast_gpu::generated::singular_ray).
// Twin: surfcast_core::effects::min_abs_along_ray.

#import shared/layout.wgsl
#import shared/bernstein.wgsl

// surfcast_core::effects::GOLDEN_STEPS.
const GOLDEN_STEPS: u32 = 24u;

// t in [0, 1] where |p(t)| is smallest: 4(d + 1) + 1 samples, then golden section on the
// best sample's bracket (surfcast_core::effects::min_abs_along_ray).
fn min_abs_along_ray(c: array<f32, MAX_COEFFS>, n: u32) -> f32 {
    let samples = 4u * n + 1u;
    let step = 1.0 / f32(samples - 1u);
    var best = 0.0;
    var best_value = 3.4e38;
    for (var i = 0u; i < samples; i++) {
        let t = f32(i) * step;
        let value = abs(bernstein_eval(c, n, t));
        if value < best_value {
            best = t;
            best_value = value;
        }
    }
    var lo = max(best - step, 0.0);
    var hi = min(best + step, 1.0);
    let ratio = 0.618034;
    var x1 = hi - ratio * (hi - lo);
    var x2 = lo + ratio * (hi - lo);
    var f1 = abs(bernstein_eval(c, n, x1));
    var f2 = abs(bernstein_eval(c, n, x2));
    for (var s = 0u; s < GOLDEN_STEPS; s++) {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - ratio * (hi - lo);
            f1 = abs(bernstein_eval(c, n, x1));
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + ratio * (hi - lo);
            f2 = abs(bernstein_eval(c, n, x2));
        }
    }
    if min(f1, f2) < best_value {
        return select(x2, x1, f1 <= f2);
    }
    return best;
}

// For the miss at tile pixel `pixel` (n = d + 1 coefficients): (t, 1) with t where |p| is
// smallest along its ray, when |p| there is below `threshold2`; (0, 0) when it is not, or
// when the coefficients are one-signed and none is below `threshold2` (the convex hull
// bounds |p| below by the smallest).
fn miss_candidate(pixel: u32, n: u32, threshold2: f32) -> vec2<f32> {
    var c: array<f32, MAX_COEFFS>;
    var positive = true;
    var negative = true;
    var floor = 3.4e38;
    for (var k = 0u; k < n; k++) {
        c[k] = coefficients[pixel * n + k];
        positive = positive && c[k] > 0.0;
        negative = negative && c[k] < 0.0;
        floor = min(floor, abs(c[k]));
    }
    if (positive || negative) && floor >= threshold2 {
        return vec2<f32>(0.0, 0.0);
    }
    let t = min_abs_along_ray(c, n);
    if abs(bernstein_eval(c, n, t)) >= threshold2 {
        return vec2<f32>(0.0, 0.0);
    }
    return vec2<f32>(t, 1.0);
}

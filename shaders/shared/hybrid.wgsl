// `search(ray, d)`: the smallest root of a ray polynomial on [ray.a, ray.b] by isolation with
// the sign-variation count and Illinois regula falsi on an isolating bracket, in f32, with
// the dials of `view`. Twin: surfcast_core::roots::hybrid, which documents the method.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/root_search.wgsl

const HYBRID_STACK: u32 = 40u;

// Illinois regula falsi on the piece `c` over [lo, hi] (parameters in [0, 1]) whose end
// values c_0, c_d have opposite signs: (estimate, steps, converged as 0 or 1).
fn illinois(c: array<f32, MAX_COEFFS>, n: u32, lo: f32, hi: f32, tol: f32, cap: u32) -> vec3<f32> {
    var l = lo;
    var h = hi;
    var fl = c[0];
    var fh = c[n - 1u];
    var previous = -1.0;
    var side = 0;
    for (var step = 0u; step < cap; step++) {
        let x = clamp(l - fl * (h - l) / (fh - fl), l, h);
        if h - l < tol {
            return vec3<f32>(x, f32(step), 1.0);
        }
        // Agreement of successive estimates counts only with a sign change within ±tol.
        if abs(x - previous) < tol {
            let a = max(x - tol, l);
            let b = min(x + tol, h);
            var fa = fl;
            if a != l {
                fa = bernstein_eval(c, n, clamp((a - lo) / (hi - lo), 0.0, 1.0));
            }
            var fb = fh;
            if b != h {
                fb = bernstein_eval(c, n, clamp((b - lo) / (hi - lo), 0.0, 1.0));
            }
            if fa == 0.0 || fb == 0.0 || opposite(fa, fb) {
                return vec3<f32>(x, f32(step), 1.0);
            }
        }
        previous = x;
        let fx = bernstein_eval(c, n, clamp((x - lo) / (hi - lo), 0.0, 1.0));
        if fx == 0.0 {
            return vec3<f32>(x, f32(step + 1u), 1.0);
        }
        if (fx > 0.0) == (fl > 0.0) {
            l = x;
            fl = fx;
            if side == -1 {
                fh *= 0.5;
            }
            side = -1;
        } else {
            h = x;
            fh = fx;
            if side == 1 {
                fl *= 0.5;
            }
            side = 1;
        }
    }
    return vec3<f32>(l - fl * (h - l) / (fh - fl), f32(cap), 0.0);
}

fn search(ray: RayInput, d: u32) -> RootOut {
    let n = d + 1u;
    if ray.c[0] == 0.0 {
        return found(ray.a, 0u, true);
    }
    let width = ray.b - ray.a;
    let tol = view.tolerance / width;
    var stack_lo: array<f32, HYBRID_STACK>;
    var stack_hi: array<f32, HYBRID_STACK>;
    stack_lo[0] = 0.0;
    stack_hi[0] = 1.0;
    var top = 1u;
    var iterations = 0u;
    loop {
        if top == 0u {
            break;
        }
        top--;
        let lo = stack_lo[top];
        let hi = stack_hi[top];
        var piece = ray.c;
        restrict_to(&piece, n, lo, hi);
        let v = sign_variations(&piece, n);
        if v == 0u {
            if piece[d] == 0.0 {
                return found(ray.a + hi * width, iterations, true);
            }
            continue;
        }
        if piece[0] == 0.0 {
            return found(ray.a + lo * width, iterations, true);
        }
        if v == 1u && (piece[0] > 0.0) != (piece[d] > 0.0) && piece[d] != 0.0 {
            let r = illinois(piece, n, lo, hi, tol, view.max_iterations - min(iterations, view.max_iterations));
            return found(ray.a + r.x * width, iterations + u32(r.y), r.z > 0.5);
        }
        if hi - lo < tol {
            return found(ray.a + 0.5 * (lo + hi) * width, iterations, true);
        }
        if iterations >= view.max_iterations || top + 2u > HYBRID_STACK {
            return found(ray.a + lo * width, iterations, false);
        }
        let mid = 0.5 * (lo + hi);
        stack_lo[top] = mid;
        stack_hi[top] = hi;
        stack_lo[top + 1u] = lo;
        stack_hi[top + 1u] = mid;
        top += 2u;
        iterations++;
    }
    return missed(iterations);
}

// `search(ray, d)`: the smallest root of a ray polynomial on [ray.a, ray.b] by Bézier
// subdivision at the control polygon's first zero (the classical method), in f32, with the
// dials of `view`; a piece that proves empty continues with the rest of the interval.
// Twin: surfcast_core::roots::bezier_subdivision.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/root_search.wgsl

fn search(ray: RayInput, d: u32) -> RootOut {
    let n = d + 1u;
    if ray.c[0] == 0.0 {
        return found(ray.a, 0u, true);
    }
    var piece = ray.c;
    var lo = ray.a;
    var hi = ray.b;
    var previous = 0.0;
    var has_previous = false;
    var iterations = 0u;
    loop {
        let width = hi - lo;
        var k = n;
        for (var i = 0u; i < n; i++) {
            if piece[i] == 0.0 || (i > 0u && opposite(piece[i - 1u], piece[i])) {
                k = i;
                break;
            }
        }
        if k == n {
            // [lo, hi] holds no zero, but an earlier sign change may have been a complex
            // pair: go on with [hi, b] (everything left of lo is proved empty).
            if hi >= ray.b {
                return missed(iterations);
            }
            if iterations >= view.max_iterations {
                return RootOut(0.0, iterations, STATUS_SEARCHED, 0u);
            }
            piece = ray.c;
            keep_right(&piece, n, clamp((hi - ray.a) / (ray.b - ray.a), 0.0, 1.0));
            lo = hi;
            hi = ray.b;
            has_previous = false;
            iterations++;
            if piece[0] == 0.0 {
                return found(lo, iterations, true);
            }
            continue;
        }
        var x: f32;
        if piece[k] == 0.0 {
            x = lo + width * f32(k) / f32(d);
        } else {
            let t0 = lo + width * f32(k - 1u) / f32(d);
            let t1 = lo + width * f32(k) / f32(d);
            x = clamp(t1 - piece[k] * (t1 - t0) / (piece[k] - piece[k - 1u]), t0, t1);
        }
        if (has_previous && abs(x - previous) < view.tolerance) || width < view.tolerance {
            return found(x, iterations, true);
        }
        if k == 0u {
            return found(lo, iterations, true);
        }
        if k == d && piece[d] == 0.0 {
            return found(hi, iterations, true);
        }
        if iterations >= view.max_iterations {
            return found(x, iterations, false);
        }
        previous = x;
        has_previous = true;
        let s = clamp((x - lo) / width, F32_EPSILON, 1.0 - F32_EPSILON);
        var right = piece;
        keep_right(&right, n, s);
        keep_left(&piece, n, s);
        let split = lo + s * width;
        iterations++;
        if sign_variations(&piece, n) > 0u || piece[d] == 0.0 {
            hi = split;
        } else {
            piece = right;
            lo = split;
        }
    }
    return missed(iterations);
}

// `search(ray, d)`: the smallest root of a ray polynomial on [ray.a, ray.b] by Mørken–Reimers
// knot insertion (Math. Comp. 76, 2007; DESIGN §1.5), in f32, with the dials of `view`. Twin:
// surfcast_core::roots::knot_insertion, which documents the method, the safe left and right
// drops that keep the window within WINDOW entries, the restart on a piece when the window is
// stuck, and the stopping rules mirrored here.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/root_search.wgsl

// τ_k = (T_{k+1} + … + T_{k+d}) / d.
fn knot_average(t: ptr<function, array<f32, WINDOW_KNOTS>>, k: u32, d: u32) -> f32 {
    var sum = 0.0;
    for (var j = k + 1u; j <= k + d; j++) {
        sum += (*t)[j];
    }
    return sum / f32(d);
}

// The window := p on [lo, hi] ⊆ [a, b] (ray.c is p on [a, b]), knots lo and hi d + 1 times.
fn restart_on(
    ray: RayInput,
    lo: f32,
    hi: f32,
    n0: u32,
    c: ptr<function, array<f32, WINDOW>>,
    t: ptr<function, array<f32, WINDOW_KNOTS>>,
) {
    var piece = ray.c;
    restrict_to(&piece, n0, (lo - ray.a) / (ray.b - ray.a), (hi - ray.a) / (ray.b - ray.a));
    for (var i = 0u; i < n0; i++) {
        (*c)[i] = piece[i];
        (*t)[i] = lo;
        (*t)[n0 + i] = hi;
    }
}

fn search(ray: RayInput, d: u32) -> RootOut {
    let a = ray.a;
    let b = ray.b;
    let n0 = d + 1u;
    if ray.c[0] == 0.0 {
        return found(a, 0u, true);
    }
    var c: array<f32, WINDOW>;
    var t: array<f32, WINDOW_KNOTS>;
    for (var i = 0u; i < n0; i++) {
        c[i] = ray.c[i];
        t[i] = a;
        t[n0 + i] = b;
    }
    var n = n0;
    var previous = 0.0;
    var has_previous = false;
    var truncated = false;
    var iterations = 0u;
    // The window starts on [a, b]; a restart (the step breaks out of the inner loop) sets it
    // to p on the piece [lo, hi], with [rest, b] still to search (none if rest = b).
    var lo = a;
    var hi = b;
    var rest = b;
    var restart = false;
    loop {
        if restart {
            restart_on(ray, lo, hi, n0, &c, &t);
            n = n0;
            has_previous = false;
            truncated = false;
            iterations++;
        }
        restart = true;
        loop {
            var k = first_sign_change(&c, n);
            if k == n {
                if rest < b {
                    // No zero on the piece: on with the remainder.
                    lo = rest;
                    hi = b;
                    rest = b;
                    break;
                }
                return missed(iterations);
            }
            var x: f32;
            if c[k] == 0.0 {
                x = knot_average(&t, k, d);
            } else {
                let t0 = knot_average(&t, k - 1u, d);
                let t1 = knot_average(&t, k, d);
                x = clamp(t1 - c[k] * (t1 - t0) / (c[k] - c[k - 1u]), t0, t1);
            }
            if has_previous && abs(x - previous) < view.tolerance
                && accept(ray.c, n0, a, b, x, view.tolerance) {
                return found(x, iterations, true);
            }
            if (!truncated && k == n - 1u && c[k] == 0.0) || x >= hi {
                return found(hi, iterations, true);
            }
            if iterations >= view.max_iterations {
                return found(x, iterations, false);
            }
            previous = x;
            has_previous = true;
            // Safe left drop.
            if k > d {
                let drop = k - d;
                for (var i = 0u; i + drop < n; i++) {
                    c[i] = c[i + drop];
                }
                for (var i = 0u; i + drop < n + d + 1u; i++) {
                    t[i] = t[i + drop];
                }
                n -= drop;
                k = d;
            }
            // Safe right drop, when the window is full.
            var stuck = false;
            if n >= 3u * (d + 1u) {
                let keep = k + d + 1u;
                stuck = keep > n;
                for (var i = k; i < min(keep, n); i++) {
                    stuck = stuck || c[i] == 0.0 || (c[i] > 0.0) != (c[k] > 0.0);
                }
                if !stuck {
                    n = keep;
                    truncated = true;
                }
            }
            if stuck || x >= t[n] {
                // Restart on the piece [T_d, x], with [x, b] left to search.
                if t[d] >= x {
                    return found(x, iterations, false);
                }
                lo = t[d];
                hi = x;
                rest = x;
                break;
            }
            // Boehm insertion of x: T_mu <= x < T_{mu+1}, mu below the right end block.
            var mu = d;
            while mu + 1u < n && t[mu + 1u] <= x {
                mu++;
            }
            for (var j = n; j > mu; j--) {
                c[j] = c[j - 1u];
            }
            for (var i = mu; i > mu - d; i--) {
                let lambda = (x - t[i]) / (t[i + d] - t[i]);
                c[i] = lambda * c[i] + (1.0 - lambda) * c[i - 1u];
            }
            for (var j = n + d; j > mu; j--) {
                t[j + 1u] = t[j];
            }
            t[mu + 1u] = x;
            n++;
            iterations++;
        }
    }
    return missed(iterations);
}

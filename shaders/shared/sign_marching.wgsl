// `search(ray, d)`: fixed-step sign marching, the baseline (view.marching_steps equal steps,
// the first sign change, one secant step), in f32. Twin: surfcast_core::roots::sign_marching.

#import shared/layout.wgsl
#import shared/bernstein.wgsl
#import shared/root_search.wgsl

fn search(ray: RayInput, d: u32) -> RootOut {
    let n = d + 1u;
    let steps = max(view.marching_steps, 1u);
    var previous = ray.c[0];
    if previous == 0.0 {
        return found(ray.a, 0u, true);
    }
    var s0 = 0.0;
    for (var k = 1u; k <= steps; k++) {
        let s = f32(k) / f32(steps);
        let value = bernstein_eval(ray.c, n, s);
        if value == 0.0 {
            return found(ray.a + s * (ray.b - ray.a), k, true);
        }
        if (value > 0.0) != (previous > 0.0) {
            let x = s0 - previous * (s - s0) / (value - previous);
            return found(ray.a + x * (ray.b - ray.a), k, true);
        }
        previous = value;
        s0 = s;
    }
    return missed(steps);
}

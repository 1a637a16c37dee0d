// Bindings and helpers shared by the two root-finding kernels.

@group(0) @binding(0) var<uniform> view: View;
// Ray polynomials restricted to their clip intervals.
@group(0) @binding(1) var<storage, read> coefficients: array<f32>;
@group(0) @binding(2) var<storage, read> intervals: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> roots: array<RootOut>;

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

fn load_ray(pixel: u32, n: u32) -> RayInput {
    var ray: RayInput;
    ray.pixel = pixel;
    let interval = intervals[pixel];
    ray.a = interval.x;
    ray.b = interval.y;
    for (var k = 0u; k < n; k++) {
        ray.c[k] = coefficients[pixel * n + k];
    }
    return ray;
}

// The root record of the pixel of invocation `id`: rays outside the clip sphere are not
// searched; the rest go to `search(ray, d)`, which the including kernel defines.
fn solve_pixel(id: vec3<u32>) {
    if !in_tile(view, id) {
        return;
    }
    let pixel = id.y * view.width + id.x;
    let d = degree_of(view);
    let interval = intervals[pixel];
    if !(interval.x < interval.y) || d == 0u {
        let status = select(0u, STATUS_SEARCHED | STATUS_CONVERGED, interval.x < interval.y);
        roots[pixel] = RootOut(0.0, 0u, status, 0u);
        return;
    }
    roots[pixel] = search(load_ray(pixel, d + 1u), d);
}

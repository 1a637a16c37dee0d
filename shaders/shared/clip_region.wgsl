// The clip region (DESIGN §2.4): sphere (view.clip: centre, radius), axis-aligned box
// (view.clip_min, view.clip_max) or none. Twin: surfcast_core::camera::Frustum::clip_span.

#import shared/layout.wgsl

const CLIP_SPHERE: u32 = 0u;
const CLIP_BOX: u32 = 1u;
const CLIP_NONE: u32 = 2u;
const UNBOUNDED: f32 = 3.4e38;

// (t0, t1) between which o + t d is inside the sphere (centre, radius); t0 > t1 when it misses.
fn sphere_span(o: vec3<f32>, d: vec3<f32>, centre: vec3<f32>, radius: f32) -> vec2<f32> {
    let oc = o - centre;
    let a = dot(d, d);
    let half_b = dot(d, oc);
    let c = dot(oc, oc) - radius * radius;
    let disc = half_b * half_b - a * c;
    if disc <= 0.0 || a == 0.0 {
        return vec2<f32>(1.0, 0.0);
    }
    let sq = sqrt(disc);
    // q has the sign of -half_b, so neither formula subtracts nearly equal numbers.
    let q = -(half_b + sign(half_b) * sq);
    var z0: f32;
    var z1: f32;
    if q == 0.0 {
        z0 = -sq / a;
        z1 = sq / a;
    } else {
        z0 = q / a;
        z1 = c / q;
    }
    return vec2<f32>(min(z0, z1), max(z0, z1));
}

// The slab method: the intersection of the three axes' intervals.
fn box_span(o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    var t0 = -UNBOUNDED;
    var t1 = UNBOUNDED;
    for (var axis = 0u; axis < 3u; axis++) {
        let lo = view.clip_min[axis];
        let hi = view.clip_max[axis];
        if d[axis] == 0.0 {
            if o[axis] < lo || o[axis] > hi {
                return vec2<f32>(1.0, 0.0);
            }
            continue;
        }
        let a = (lo - o[axis]) / d[axis];
        let b = (hi - o[axis]) / d[axis];
        t0 = max(t0, min(a, b));
        t1 = min(t1, max(a, b));
    }
    if t0 < t1 {
        return vec2<f32>(t0, t1);
    }
    return vec2<f32>(1.0, 0.0);
}

fn clip_span(o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    switch view.clip_kind {
        case CLIP_BOX: {
            return box_span(o, d);
        }
        case CLIP_NONE: {
            return vec2<f32>(-UNBOUNDED, UNBOUNDED);
        }
        default: {
            return sphere_span(o, d, view.clip.xyz, view.clip.w);
        }
    }
}

// The ray's interval inside the clip region, mapped to w and cut to [0, 1]; (1, 0) when empty.
fn clip_interval(u: f32, v: f32) -> vec2<f32> {
    let z = clip_span(view.eye.xyz, direction(view, u, v));
    if !(z.x < z.y) {
        return vec2<f32>(1.0, 0.0);
    }
    let span = view.z_far - view.z_near;
    let w0 = max((z.x - view.z_near) / span, 0.0);
    let w1 = min((z.y - view.z_near) / span, 1.0);
    if w0 < w1 {
        return vec2<f32>(w0, w1);
    }
    return vec2<f32>(1.0, 0.0);
}

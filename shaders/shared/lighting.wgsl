// A hit's geometry and two-sided Blinn-Phong with directional and point lights (DESIGN §1.6).
// The including kernel binds `view` (View), `shading` (Shading) and `terms` (array<Term>).
// Twins: surfcast_core::render::hit_geometry and surfcast_core::shade::blinn_phong.

#import shared/layout.wgsl
#import shared/color.wgsl
#import shared/monomials.wgsl

struct Hit {
    point: vec3<f32>,
    // Unit normal ∇f/‖∇f‖ turned to face the eye (the eye direction where ∇f vanishes).
    normal: vec3<f32>,
    // Whether it was turned: the back side is seen.
    back: bool,
    to_eye: vec3<f32>,
    depth: f32,
}

fn hit_geometry(uv: vec2<f32>, w: f32) -> Hit {
    let dir = direction(view, uv.x, uv.y);
    var hit: Hit;
    hit.to_eye = normalize(-dir);
    hit.depth = view.z_near + w * (view.z_far - view.z_near);
    hit.point = view.eye.xyz + hit.depth * dir;
    let g = value_and_gradient(hit.point, degree_of(view)).xyz;
    // Scaled by its largest component first, so that ‖∇f‖ cannot overflow f32.
    let size = max(abs(g.x), max(abs(g.y), abs(g.z)));
    hit.normal = hit.to_eye;
    hit.back = false;
    if size > 0.0 && size <= 3.4e38 {
        hit.normal = normalize(g / size);
        if dot(hit.normal, hit.to_eye) < 0.0 {
            hit.normal = -hit.normal;
            hit.back = true;
        }
    }
    return hit;
}

// Unit vector from `point` to light i (xyz) and the distance to it (w; 3.4e38 for a directional
// light); w = -1 at a point light's own position.
fn towards_light(i: u32, point: vec3<f32>) -> vec4<f32> {
    let light = shading.lights[i];
    if light.direction.w == 0.0 {
        return vec4<f32>(light.direction.xyz, 3.4e38);
    }
    let to = light.direction.xyz - point;
    let distance = length(to);
    if distance == 0.0 {
        return vec4<f32>(0.0, 0.0, 0.0, -1.0);
    }
    return vec4<f32>(to / distance, distance);
}

fn material_of(back: bool) -> Material {
    if back {
        return shading.back;
    }
    return shading.front;
}

// Ambient + Σ unblocked lights radiance (diffuse base max(0, n·l) + specular max(0, n·h)^s);
// light i is blocked when bit i of `shadowed` is set. Linear light.
fn blinn_phong(m: Material, point: vec3<f32>, n: vec3<f32>, to_eye: vec3<f32>, shadowed: u32) -> vec3<f32> {
    let base = m.color.xyz;
    var out = m.ambient * base;
    for (var i = 0u; i < min(view.light_count, MAX_LIGHTS); i++) {
        if (shadowed & (1u << i)) != 0u {
            continue;
        }
        let towards = towards_light(i, point);
        if towards.w < 0.0 {
            continue;
        }
        let l = towards.xyz;
        let ndl = dot(n, l);
        if ndl <= 0.0 {
            continue;
        }
        let hl = l + to_eye;
        var h = n;
        if dot(hl, hl) > 0.0 {
            h = normalize(hl);
        }
        let ndh = max(dot(n, h), 0.0);
        var spec = 0.0;
        if ndh > 0.0 {
            spec = m.specular * pow(ndh, m.shininess);
        }
        out += shading.lights[i].radiance.xyz * (m.diffuse * base * ndl + spec);
    }
    return out;
}

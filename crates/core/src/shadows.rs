//! Hard shadows: one secondary ray per lit hit pixel and shadow-casting light. The CPU twin of
//! `shaders/shared/shadows.wgsl`.
//!
//! From a hit point q with unit normal n (facing the eye), the shadow ray towards a light is
//! q + t l, l the unit vector to the light. Only lights with n·l > 0 are traced: a light
//! behind the seen side lights nothing there, shadow or not. The ray is searched for
//! t ∈ [t0, t1]: t0 = [`SHADOW_BIAS`] times the bounding radius, which steps off the surface
//! the ray starts on, and t1 where the ray leaves the clip region (the bounding sphere
//! without clipping) or reaches a point light.
//!
//! Along the ray f is a polynomial of degree ≤ d in t. With t(s) = t0 + s (t1 − t0) it is
//! written in Bernstein form on s ∈ [0, 1] by interpolation, as the view frustum form is in
//! three dimensions (DESIGN §1.3): f is evaluated at the d + 1 Chebyshev nodes s_p and the
//! coefficients are Ω⁻¹ (f(t(s_p)))_p with the same cached Ω⁻¹. The light is blocked when the
//! scene's root finder finds a root there.

use crate::camera::{ClipShape, Frustum};
use crate::poly::Polynomial;
use crate::roots::{self, RootScratch, RootSettings};
use crate::shade::ResolvedLight;
use crate::vec3::Vec3;
use crate::vff;

/// Offset of the shadow ray's start from its surface, relative to the bounding radius. It is
/// about 2.5 pixels of a 512-pixel view of the bounding sphere: large enough that f32 rounding
/// of f near the start (the GPU evaluates f in f32) cannot fake a root, small enough that
/// contact shadows in creases stay.
pub const SHADOW_BIAS: f64 = 2e-3;

/// The parameter interval [t0, t1] of the shadow ray q + t l, t in world units, or `None`
/// when nothing lies between the surface and the light inside the clip region.
pub fn shadow_span(frustum: &Frustum, q: Vec3, l: Vec3, distance: f64) -> Option<(f64, f64)> {
    let exit = match frustum.shape {
        ClipShape::None => {
            let bounds = Frustum {
                shape: ClipShape::Sphere,
                ..*frustum
            };
            bounds.clip_span(q, l)?.1
        }
        _ => frustum.clip_span(q, l)?.1,
    };
    let t0 = SHADOW_BIAS * frustum.clip.radius;
    let t1 = exit.min(distance);
    (t1 > t0).then_some((t0, t1))
}

/// Bernstein coefficients on [0, 1] of s ↦ f(q + (t0 + s (t1 − t0)) l), by interpolation at
/// the Chebyshev nodes of degree `degree`.
pub fn shadow_ray_coefficients(
    f: &Polynomial,
    q: Vec3,
    l: Vec3,
    (t0, t1): (f64, f64),
    degree: usize,
) -> Vec<f64> {
    let n = degree + 1;
    let values: Vec<f64> = vff::chebyshev_nodes(degree)
        .iter()
        .map(|&s| f.eval((q + l * (t0 + s * (t1 - t0))).to_array()))
        .collect();
    let inverse = vff::collocation_inverse(degree);
    (0..n)
        .map(|i| (0..n).map(|p| inverse[i * n + p] * values[p]).sum())
        .collect()
}

/// Bit i set when light i casts shadows, faces the seen side (n·l > 0), and its shadow ray
/// from the hit point q meets the surface.
pub fn shadow_mask(
    f: &Polynomial,
    frustum: &Frustum,
    lights: &[ResolvedLight],
    settings: &RootSettings,
    q: Vec3,
    normal: Vec3,
    scratch: &mut RootScratch,
) -> u32 {
    let degree = f.degree() as usize;
    let mut mask = 0;
    for (i, light) in lights.iter().enumerate() {
        if !light.shadows || degree == 0 {
            continue;
        }
        let Some((l, distance)) = light.towards(q) else {
            continue;
        };
        if normal.dot(l) <= 0.0 {
            continue;
        }
        let Some(span) = shadow_span(frustum, q, l, distance) else {
            continue;
        };
        let c = shadow_ray_coefficients(f, q, l, span, degree);
        if roots::smallest_root(&c, 0.0, 1.0, settings, scratch)
            .root
            .is_some()
        {
            mask |= 1 << i;
        }
    }
    mask
}

/// Whether any light casts shadows.
pub fn any_shadows(lights: &[ResolvedLight]) -> bool {
    lights.iter().any(|l| l.shadows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, ClipSphere};
    use crate::parse_equation;
    use crate::shade::LightSource;

    #[test]
    fn interpolated_shadow_polynomial_matches_f_along_the_ray() {
        let f = parse_equation("x^3 - 2*x*y + z^2 - 0.3", &Default::default()).expect("parses");
        let q = Vec3::new(0.2, -0.1, 0.4);
        let l = Vec3::new(0.6, 0.0, 0.8);
        let c = shadow_ray_coefficients(&f, q, l, (0.01, 1.7), 3);
        for s in [0.0, 0.3, 0.77, 1.0] {
            let t = 0.01 + s * 1.69;
            let exact = f.eval((q + l * t).to_array());
            assert!((crate::bernstein::eval(&c, s) - exact).abs() < 1e-13);
        }
    }

    #[test]
    fn a_sphere_shadows_what_lies_behind_it() {
        // Two unit spheres on the x axis; light from +x. A point on the left sphere facing +x
        // is shadowed by the right one; a point facing +y past the right sphere's shadow is
        // lit; a light that does not cast shadows never is.
        let f = parse_equation(
            "((x+1.5)^2+y^2+z^2-1)*((x-1.5)^2+y^2+z^2-1)",
            &Default::default(),
        )
        .expect("parses");
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 10.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 40.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 3.0,
        };
        let fr = Frustum::new(&camera, &clip, 8, 8).expect("view");
        let lights = [
            ResolvedLight {
                shadows: true,
                ..ResolvedLight::directional(Vec3::new(1.0, 0.0, 0.0))
            },
            ResolvedLight::directional(Vec3::new(1.0, 0.0, 0.0)),
        ];
        let settings = RootSettings::default();
        let mut scratch = RootScratch::default();
        let facing = Vec3::new(1.0, 0.0, 0.0);
        let q = Vec3::new(-0.5, 0.0, 0.0);
        assert_eq!(
            shadow_mask(&f, &fr, &lights, &settings, q, facing, &mut scratch),
            1
        );
        // From the top of the left sphere a light slightly above the horizon passes over
        // the right sphere.
        let top = Vec3::new(-1.5, 1.0, 0.0);
        let up = Vec3::new(0.0, 1.0, 0.0);
        let rising = [ResolvedLight {
            shadows: true,
            ..ResolvedLight::directional(Vec3::new(1.0, 0.3, 0.0).try_normalize().expect("unit"))
        }];
        assert_eq!(
            shadow_mask(&f, &fr, &rising, &settings, top, up, &mut scratch),
            0
        );
        // Slightly below, it hits it: (t − 3)² + (1 − 0.1 t)² = 1 has real roots.
        let sinking = [ResolvedLight {
            shadows: true,
            ..ResolvedLight::directional(Vec3::new(1.0, -0.1, 0.0).try_normalize().expect("unit"))
        }];
        assert_eq!(
            shadow_mask(&f, &fr, &sinking, &settings, top, up, &mut scratch),
            0,
            "n·l < 0: not traced"
        );
        let tilted = (up + facing).try_normalize().expect("unit");
        assert_eq!(
            shadow_mask(&f, &fr, &sinking, &settings, top, tilted, &mut scratch),
            1
        );
        // A point light between the spheres lights the left sphere's right side.
        let point = [ResolvedLight {
            source: LightSource::Point(Vec3::new(0.0, 0.0, 0.0)),
            shadows: true,
            radiance: [1.0; 3],
        }];
        assert_eq!(
            shadow_mask(&f, &fr, &point, &settings, q, facing, &mut scratch),
            0
        );
    }
}

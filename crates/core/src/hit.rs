//! One hit's shading, shared by the renderers and the transparency layers: the hit point and
//! the normal turned to face the eye, and the two-sided Blinn-Phong colour there. Twins:
//! `hit_geometry` and `blinn_phong` of `shaders/shared/lighting.wgsl`.

use crate::camera::Frustum;
use crate::scene::Scene;
use crate::shade::{self, ResolvedLight};
use crate::vec3::Vec3;

/// What shading a hit produces.
#[derive(Clone, Copy, Debug)]
pub struct ShadedHit {
    pub depth: f64,
    /// Unit normal facing the eye.
    pub normal: Vec3,
    pub back: bool,
    pub rgba: [u8; 4],
}

/// The hit point L(u, v, w), the unit normal ∇f/‖∇f‖ turned to face the eye, whether it was
/// turned (the back side is seen), and the unit vector to the eye.
///
/// Where ∇f vanishes (a singular point) the normal is undefined; it is then taken to face the
/// eye.
pub fn hit_geometry(
    f: &crate::Polynomial,
    frustum: &Frustum,
    u: f64,
    v: f64,
    w: f64,
) -> (Vec3, Vec3, bool, Vec3) {
    let point = frustum.map(u, v, w);
    let (_, grad) = f.eval_with_gradient(point.to_array());
    hit_geometry_from_gradient(frustum, u, v, point, grad)
}

/// [`hit_geometry`] with ∇f at the hit given (the fast path evaluates it for a row's hits at
/// once): the hit point, its unit normal facing the eye, whether that is the back side, and
/// the direction to the eye.
pub fn hit_geometry_from_gradient(
    frustum: &Frustum,
    u: f64,
    v: f64,
    point: Vec3,
    grad: [f64; 3],
) -> (Vec3, Vec3, bool, Vec3) {
    let d = frustum.direction(u, v);
    let to_eye = (-d).try_normalize().unwrap_or(-frustum.fwd);
    let grad = Vec3::from_array(grad).try_normalize();
    let (normal, back) = match grad {
        Some(n) if n.dot(to_eye) >= 0.0 => (n, false),
        Some(n) => (-n, true),
        None => (to_eye, false),
    };
    (point, normal, back, to_eye)
}

/// Shades the hit at frustum coordinates (u, v, w) with the lights whose bits are not set in
/// `shadowed`; also returns the linear-light colour before quantisation.
pub fn surface_color(
    scene: &Scene,
    frustum: &Frustum,
    lights: &[ResolvedLight],
    u: f64,
    v: f64,
    w: f64,
    shadowed: u32,
) -> (ShadedHit, [f64; 3]) {
    let (point, normal, back, to_eye) = hit_geometry(&scene.polynomial, frustum, u, v, w);
    let material = if back { &scene.back } else { &scene.front };
    let linear = shade::blinn_phong(material, lights, point, normal, to_eye, shadowed);
    let hit = ShadedHit {
        depth: frustum.depth(w),
        normal,
        back,
        rgba: shade::to_rgba8(shade::linear_to_srgb(linear)),
    };
    (hit, linear)
}

/// Shades the hit at frustum coordinates (u, v, w); lights whose bits are set in `shadowed`
/// are blocked.
pub fn shade_hit(
    scene: &Scene,
    frustum: &Frustum,
    lights: &[ResolvedLight],
    u: f64,
    v: f64,
    w: f64,
    shadowed: u32,
) -> ShadedHit {
    surface_color(scene, frustum, lights, u, v, w, shadowed).0
}

//! The orbit camera: the eye on a sphere around the target, turned by dragging and moved in
//! and out by the wheel.

use surfcast_core::{Camera, Vec3};

/// Yaw and pitch of the eye around the target, relative to the scene camera's frame, and
/// the distance to the target as a factor of the original distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub yaw: f64,
    pub pitch: f64,
    pub distance: f64,
    /// The starting eye direction and distance, so that yaw = pitch = 0 is the scene's view.
    base: Option<(Vec3, f64)>,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            yaw: 0.0,
            pitch: 0.0,
            distance: 1.0,
            base: None,
        }
    }
}

/// Radians per pixel of drag.
const DRAG_RADIANS: f64 = 0.01;

impl Orbit {
    pub fn from_camera(camera: &Camera) -> Orbit {
        let offset = camera.eye - camera.target;
        Orbit {
            base: offset.try_normalize().map(|d| (d, offset.length())),
            ..Orbit::default()
        }
    }

    /// Turns the view: right drags turn about the up axis, downward drags tilt it.
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.yaw -= f64::from(dx) * DRAG_RADIANS;
        self.pitch = (self.pitch + f64::from(dy) * DRAG_RADIANS).clamp(-1.5, 1.5);
    }

    /// Moves the eye in (positive) or out by a wheel delta in points.
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-f64::from(scroll) * 0.002).exp()).clamp(0.05, 50.0);
    }

    /// The eye for `camera`'s target and up vector.
    pub fn eye(&self, camera: &Camera) -> Vec3 {
        let Some((dir, dist)) = self.base else {
            return camera.eye;
        };
        let up = camera
            .up
            .try_normalize()
            .unwrap_or(Vec3::new(0.0, 1.0, 0.0));
        let rotate = |v: Vec3, axis: Vec3, angle: f64| {
            // Rodrigues' rotation formula.
            let (s, c) = angle.sin_cos();
            v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
        };
        let turned = rotate(dir, up, self.yaw);
        let side = turned
            .cross(up)
            .try_normalize()
            .unwrap_or(Vec3::new(1.0, 0.0, 0.0));
        let tilted = rotate(turned, side, self.pitch);
        camera.target + tilted * (dist * self.distance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dragging_orbits_at_a_constant_distance_and_zoom_scales_it() {
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 40.0,
        };
        let mut orbit = Orbit::from_camera(&camera);
        assert!((orbit.eye(&camera) - camera.eye).length() < 1e-12);
        orbit.drag(157.0, 0.0);
        let eye = orbit.eye(&camera);
        assert!(
            (eye.length() - 5.0).abs() < 1e-12 && eye.x.abs() > 4.9,
            "{eye:?}"
        );
        orbit.zoom(500.0);
        assert!(orbit.eye(&camera).length() < 5.0);
    }
}

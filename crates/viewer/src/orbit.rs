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
    /// Pan: the target's offset in the view plane, as fractions of the view height at the
    /// target (right, up).
    pub pan: (f64, f64),
    /// The camera's vertical field of view (for panning by screen fractions).
    fov_y_deg: f64,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            yaw: 0.0,
            pitch: 0.0,
            distance: 1.0,
            base: None,
            pan: (0.0, 0.0),
            fov_y_deg: 40.0,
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
            fov_y_deg: camera.fov_y_deg,
            ..Orbit::default()
        }
    }

    /// Turns the view: right drags turn about the up axis, downward drags tilt it.
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.yaw -= f64::from(dx) * DRAG_RADIANS;
        self.pitch = (self.pitch + f64::from(dy) * DRAG_RADIANS).clamp(-1.5, 1.5);
    }

    /// Pans by a drag of (dx, dy) points on an image `height` points high: the point under
    /// the pointer stays under it at the target's depth.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let h = f64::from(height.max(1.0));
        self.pan.0 -= f64::from(dx) / h;
        self.pan.1 += f64::from(dy) / h;
    }

    /// Moves the eye in (positive) or out by a wheel delta in points.
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-f64::from(scroll) * 0.002).exp()).clamp(0.05, 50.0);
    }

    /// The eye and target for `camera`'s target and up vector.
    pub fn eye_and_target(&self, camera: &Camera) -> (Vec3, Vec3) {
        let Some((dir, dist)) = self.base else {
            return (camera.eye, camera.target);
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
        let distance = dist * self.distance;
        // The view height at the target's depth.
        let height = 2.0 * distance * (self.fov_y_deg.to_radians() / 2.0).tan();
        let right = tilted.cross(up).try_normalize().unwrap_or(side) * -1.0;
        let view_up = right.cross(-tilted).try_normalize().unwrap_or(up);
        let target = camera.target + (right * self.pan.0 + view_up * self.pan.1) * height;
        (target + tilted * distance, target)
    }

    /// The eye for `camera`'s target and up vector (without pan).
    pub fn eye(&self, camera: &Camera) -> Vec3 {
        let pan = Orbit {
            pan: (0.0, 0.0),
            ..*self
        };
        pan.eye_and_target(camera).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Five units up the z axis, looking at the origin.
    fn camera_on_z() -> Camera {
        Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 40.0,
        }
    }

    #[test]
    fn dragging_orbits_at_a_constant_distance_and_zoom_scales_it() {
        let camera = camera_on_z();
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

    #[test]
    fn panning_moves_eye_and_target_together_across_the_view() {
        let camera = camera_on_z();
        let mut orbit = Orbit::from_camera(&camera);
        orbit.pan(-100.0, 0.0, 400.0);
        let (eye, target) = orbit.eye_and_target(&camera);
        // A quarter of the view height (2·5·tan 20° ≈ 3.64) to the right.
        assert!(
            (target.x - 0.25 * 3.6397).abs() < 1e-3 && target.y.abs() < 1e-12,
            "{target:?}"
        );
        assert!(((eye - target).length() - 5.0).abs() < 1e-12);
        assert!(
            (eye - target).x.abs() < 1e-12,
            "the view direction is unchanged"
        );
    }
}

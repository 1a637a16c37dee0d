//! The camera, the clip sphere and the frustum map L (DESIGN §2.1–§2.4).
//!
//! Conventions, kept exactly because outside checks depend on them:
//! - pixel column p = 0..W-1 left to right, row r = 0..H-1 top to bottom, and pixel centres on
//!   the frustum's corners and edges: u = p / (W - 1), v = 1 - r / (H - 1);
//! - fwd = normalize(t - e), right = normalize(fwd × a), up = right × fwd,
//!   ty = tan(fov_y / 2), tx = ty (W - 1) / (H - 1),
//!   D(u, v) = fwd + (2u - 1) tx right + (2v - 1) ty up (not normalised);
//! - the point at forward depth z on the ray of (u, v) is e + z D(u, v), "depth" means z;
//! - with a clip sphere (c, R): zc = (c - e)·fwd, z_near = max(zc - R, 1e-3 R), z_far = zc + R,
//!   and L(u, v, w) = e + (z_near + w (z_far - z_near)) D(u, v) for w in [0, 1].

use crate::vec3::Vec3;

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Angle between the rays of the top and bottom pixel rows, in degrees.
    pub fov_y_deg: f64,
}

/// Only the part of the surface inside this sphere is drawn (as in SURFER).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipSphere {
    pub center: Vec3,
    pub radius: f64,
}

/// The region the surface is drawn in: the root search on each ray is restricted to the
/// w-interval where the ray is inside it (DESIGN §2.4).
///
/// The frustum's near and far planes always come from a bounding sphere ([`ClipSphere`]):
/// the clip sphere itself, the box's circumscribed sphere, or, without clipping, the bounds
/// the scene gives (`[clip] center` and `radius`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ClipShape {
    /// Inside the bounding sphere (SURFER's clip sphere).
    #[default]
    Sphere,
    /// Inside the axis-aligned box [min, max].
    Box { min: Vec3, max: Vec3 },
    /// The whole frustum between the near and far planes.
    None,
}

impl ClipShape {
    /// Shader code of the shape (`View.clip_kind`).
    pub fn code(&self) -> u32 {
        match self {
            ClipShape::Sphere => 0,
            ClipShape::Box { .. } => 1,
            ClipShape::None => 2,
        }
    }
}

/// Why a camera, clip sphere and image size do not make a view.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ViewError {
    #[error("image size {0}x{1}: width and height must be at least 2")]
    ImageTooSmall(u32, u32),
    #[error("camera eye and target coincide")]
    EyeIsTarget,
    #[error("camera up vector is zero or parallel to the view direction")]
    DegenerateUp,
    #[error("fov_y_deg = {0}: the field of view must lie strictly between 0 and 180 degrees")]
    BadFov(f64),
    #[error("clip radius {0}: it must be a positive finite number")]
    BadClipRadius(f64),
    #[error("the clip sphere lies wholly behind the camera")]
    ClipBehindEye,
    #[error("camera or clip sphere has a non-finite coordinate")]
    NotFinite,
}

/// Everything needed to turn pixels into rays: the camera basis, the image size and the
/// near/far depths from the clip sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    pub eye: Vec3,
    pub fwd: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub tx: f64,
    pub ty: f64,
    pub width: u32,
    pub height: u32,
    pub z_near: f64,
    pub z_far: f64,
    /// The bounding sphere that gives z_near and z_far (and clips, for [`ClipShape::Sphere`]).
    pub clip: ClipSphere,
    pub shape: ClipShape,
    /// Where this frustum's coordinates have their origin, in world coordinates: points of
    /// the frustum map are world points minus this (a scene works about its bounding
    /// sphere's centre; see `Scene::frustum`).
    pub world_origin: Vec3,
}

impl Frustum {
    pub fn new(
        camera: &Camera,
        clip: &ClipSphere,
        width: u32,
        height: u32,
    ) -> Result<Frustum, ViewError> {
        if width < 2 || height < 2 {
            return Err(ViewError::ImageTooSmall(width, height));
        }
        if !(camera.eye.is_finite()
            && camera.target.is_finite()
            && camera.up.is_finite()
            && clip.center.is_finite())
        {
            return Err(ViewError::NotFinite);
        }
        if !(clip.radius > 0.0 && clip.radius.is_finite()) {
            return Err(ViewError::BadClipRadius(clip.radius));
        }
        if !(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0) {
            return Err(ViewError::BadFov(camera.fov_y_deg));
        }
        let fwd = (camera.target - camera.eye)
            .try_normalize()
            .ok_or(ViewError::EyeIsTarget)?;
        let right = fwd.cross(camera.up);
        // Up within ~1e-6 rad of the view direction leaves the basis meaningless.
        if right.length() <= 1e-6 * camera.up.length() {
            return Err(ViewError::DegenerateUp);
        }
        let right = right.try_normalize().ok_or(ViewError::DegenerateUp)?;
        let up = right.cross(fwd);
        let ty = (camera.fov_y_deg.to_radians() / 2.0).tan();
        let tx = ty * f64::from(width - 1) / f64::from(height - 1);
        let zc = (clip.center - camera.eye).dot(fwd);
        let z_near = (zc - clip.radius).max(1e-3 * clip.radius);
        let z_far = zc + clip.radius;
        if z_far <= z_near {
            return Err(ViewError::ClipBehindEye);
        }
        Ok(Frustum {
            eye: camera.eye,
            fwd,
            right,
            up,
            tx,
            ty,
            width,
            height,
            z_near,
            z_far,
            clip: *clip,
            shape: ClipShape::Sphere,
            world_origin: Vec3::ZERO,
        })
    }

    /// u of pixel column p: p / (W - 1).
    pub fn u_of_column(&self, p: u32) -> f64 {
        f64::from(p) / f64::from(self.width - 1)
    }

    /// v of pixel row r: 1 - r / (H - 1).
    pub fn v_of_row(&self, r: u32) -> f64 {
        1.0 - f64::from(r) / f64::from(self.height - 1)
    }

    /// D(u, v) = fwd + (2u - 1) tx right + (2v - 1) ty up; D·fwd = 1, so z is forward depth.
    pub fn direction(&self, u: f64, v: f64) -> Vec3 {
        self.fwd + self.right * ((2.0 * u - 1.0) * self.tx) + self.up * ((2.0 * v - 1.0) * self.ty)
    }

    /// Forward depth z of frustum coordinate w: z_near + w (z_far - z_near).
    pub fn depth(&self, w: f64) -> f64 {
        self.z_near + w * (self.z_far - self.z_near)
    }

    /// L(u, v, w) = e + depth(w) D(u, v).
    pub fn map(&self, u: f64, v: f64, w: f64) -> Vec3 {
        self.eye + self.direction(u, v) * self.depth(w)
    }

    /// The w-interval [w0, w1] ⊂ [0, 1] where the ray of (u, v) is inside the clip region, or
    /// `None` when the ray misses it (or only touches it). Without clipping it is [0, 1].
    pub fn clip_interval(&self, u: f64, v: f64) -> Option<(f64, f64)> {
        let (z0, z1) = self.clip_span(self.eye, self.direction(u, v))?;
        self.w_interval(z0, z1)
    }

    /// The depths [z0, z1] as frustum coordinates, cut to [0, 1]; `None` when nothing is left.
    #[inline(always)]
    pub(crate) fn w_interval(&self, z0: f64, z1: f64) -> Option<(f64, f64)> {
        let span = self.z_far - self.z_near;
        let w0 = ((z0 - self.z_near) / span).max(0.0);
        let w1 = ((z1 - self.z_near) / span).min(1.0);
        (w0 < w1).then_some((w0, w1))
    }

    /// The parameters (t0, t1), t0 < t1, between which the line o + t d is inside the clip
    /// region; `None` when it misses; (−∞, ∞) without clipping.
    ///
    /// Sphere: |o + t d − c|² = R², a quadratic in t, solved with the cancellation-free form
    /// of its roots. Box: the slab method, the intersection of the three axes' intervals
    /// (a line parallel to a slab is inside it or misses the box).
    pub fn clip_span(&self, o: Vec3, d: Vec3) -> Option<(f64, f64)> {
        match self.shape {
            ClipShape::Sphere => {
                let oc = o - self.clip.center;
                let c = oc.dot(oc) - self.clip.radius * self.clip.radius;
                sphere_span(d.dot(d), d.dot(oc), c)
            }
            ClipShape::Box { min, max } => {
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for ((o, d), (lo, hi)) in o
                    .to_array()
                    .into_iter()
                    .zip(d.to_array())
                    .zip(min.to_array().into_iter().zip(max.to_array()))
                {
                    if d == 0.0 {
                        if o < lo || o > hi {
                            return None;
                        }
                        continue;
                    }
                    let (a, b) = ((lo - o) / d, (hi - o) / d);
                    t0 = t0.max(a.min(b));
                    t1 = t1.min(a.max(b));
                }
                (t0 < t1).then_some((t0, t1))
            }
            ClipShape::None => Some((f64::NEG_INFINITY, f64::INFINITY)),
        }
    }
}

/// The roots t0 < t1 of a t² + 2 half_b t + c (the line o + t d against a sphere: a = d·d,
/// half_b = d·(o − centre), c = |o − centre|² − R²), or `None` without two; by the
/// cancellation-free form of the roots.
#[inline(always)]
pub(crate) fn sphere_span(a: f64, half_b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = half_b * half_b - a * c;
    if disc <= 0.0 || a == 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // q has the sign of -half_b, so neither formula subtracts nearly equal numbers.
    let q = -(half_b + half_b.signum() * sq);
    let (z0, z1) = if q == 0.0 {
        (-sq / a, sq / a)
    } else {
        (q / a, c / q)
    };
    Some((z0.min(z1), z0.max(z1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frustum(w: u32, h: u32) -> Frustum {
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 40.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 1.5,
        };
        Frustum::new(&camera, &clip, w, h).expect("valid view")
    }

    #[test]
    fn box_and_no_clipping() {
        let mut f = frustum(9, 9);
        f.shape = ClipShape::Box {
            min: Vec3::new(-0.5, -0.5, -1.0),
            max: Vec3::new(0.5, 0.5, 1.0),
        };
        // The central ray runs along -z through the box: depths 4 to 6.
        let (w0, w1) = f.clip_interval(0.5, 0.5).expect("hits the box");
        assert!((f.depth(w0) - 4.0).abs() < 1e-12 && (f.depth(w1) - 6.0).abs() < 1e-12);
        // A corner ray misses the box but would hit the bounding sphere.
        assert!(f.clip_interval(0.0, 0.0).is_none());
        assert!(f.clip_interval(0.5, 0.9).is_none());
        for (u, v) in [(0.45, 0.5), (0.6, 0.42)] {
            let (w0, w1) = f.clip_interval(u, v).expect("hits");
            for w in [w0, w1] {
                let p = f.map(u, v, w);
                let outside = (p.x.abs() - 0.5).max(p.y.abs() - 0.5).max(p.z.abs() - 1.0);
                assert!(outside.abs() < 1e-12, "{p:?} on the box surface");
            }
        }
        f.shape = ClipShape::None;
        assert_eq!(f.clip_interval(0.0, 0.0), Some((0.0, 1.0)));
    }

    #[test]
    fn pixel_centres_sit_on_frustum_corners() {
        let f = frustum(5, 3);
        assert_eq!((f.u_of_column(0), f.v_of_row(0)), (0.0, 1.0));
        assert_eq!((f.u_of_column(4), f.v_of_row(2)), (1.0, 0.0));
        // Top-left pixel: left (-x) and up (+y) when looking down -z with y up.
        let d = f.direction(0.0, 1.0);
        assert!(d.x < 0.0 && d.y > 0.0);
        // fov_y is the angle between the top and bottom rows' rays.
        let top = f.direction(0.5, 1.0).try_normalize().expect("nonzero");
        let bottom = f.direction(0.5, 0.0).try_normalize().expect("nonzero");
        assert!((top.dot(bottom).acos().to_degrees() - 40.0).abs() < 1e-12);
        // tx = ty (W-1)/(H-1): square pixels.
        assert!((f.tx / f.ty - 2.0).abs() < 1e-15);
    }

    #[test]
    fn near_far_and_clip_interval() {
        let f = frustum(3, 3);
        assert!((f.z_near - 3.5).abs() < 1e-15 && (f.z_far - 6.5).abs() < 1e-15);
        // The central ray crosses the sphere at depth 3.5 and 6.5: the whole [0, 1].
        let (w0, w1) = f.clip_interval(0.5, 0.5).expect("central ray hits");
        assert!(w0.abs() < 1e-15 && (w1 - 1.0).abs() < 1e-15);
        // Corner rays at 40° fov miss a sphere of radius 1.5 at distance 5? The corner's angle
        // is atan(sqrt(2) tan 20°) = 27.2°, and asin(1.5/5) = 17.5°: they miss.
        assert!(f.clip_interval(0.0, 0.0).is_none());
        // Every clipped point lies on the sphere.
        let (w0, w1) = f.clip_interval(0.6, 0.45).expect("hits");
        for w in [w0, w1] {
            let p = f.map(0.6, 0.45, w);
            assert!(((p - f.clip.center).length() - 1.5).abs() < 1e-12);
        }
        // Depth is forward depth: L(u, v, w)·fwd relative to the eye equals depth(w).
        let p = f.map(0.1, 0.9, 0.3);
        assert!(((p - f.eye).dot(f.fwd) - f.depth(0.3)).abs() < 1e-12);
    }

    #[test]
    fn camera_inside_sphere_clamps_near() {
        let camera = Camera {
            eye: Vec3::ZERO,
            target: Vec3::new(0.0, 0.0, -1.0),
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 60.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 2.0,
        };
        let f = Frustum::new(&camera, &clip, 4, 4).expect("valid");
        assert!((f.z_near - 2e-3).abs() < 1e-15);
        let (w0, _) = f.clip_interval(0.5, 0.5).expect("inside");
        assert_eq!(w0, 0.0);
    }

    #[test]
    fn bad_views_are_errors() {
        let good = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 1.0, 0.0),
            fov_y_deg: 40.0,
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        let bad = |c: Camera, s: ClipSphere, w, h| Frustum::new(&c, &s, w, h).expect_err("bad");
        assert_eq!(bad(good, clip, 1, 5), ViewError::ImageTooSmall(1, 5));
        let mut c = good;
        c.target = c.eye;
        assert_eq!(bad(c, clip, 4, 4), ViewError::EyeIsTarget);
        let mut c = good;
        c.up = Vec3::new(0.0, 0.0, 1.0);
        assert_eq!(bad(c, clip, 4, 4), ViewError::DegenerateUp);
        let mut c = good;
        c.fov_y_deg = 180.0;
        assert_eq!(bad(c, clip, 4, 4), ViewError::BadFov(180.0));
        let behind = ClipSphere {
            center: Vec3::new(0.0, 0.0, 10.0),
            radius: 1.0,
        };
        assert_eq!(bad(good, behind, 4, 4), ViewError::ClipBehindEye);
        let mut s = clip;
        s.radius = -1.0;
        assert_eq!(bad(good, s, 4, 4), ViewError::BadClipRadius(-1.0));
    }
}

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

    /// The columns of image row `r` whose rays can be inside the clip region, `None` where no
    /// ray of the row can be: every column whose [`clip_interval`](Self::clip_interval) is not
    /// `None` lies in the range, and so does every column whose f32 interval (the GPU's,
    /// `shaders/shared/clip_region.wgsl`) is not empty. The renderers work on these columns
    /// only.
    ///
    /// On row r the ray direction is D(u) = A + u B, with A = fwd − tx right + s up,
    /// s = (2v − 1) ty, and B = 2 tx right. The line e + t D(u) meets the sphere (c, R) where
    ///
    ///   q(u) = (D·oc)² − |D|² (|oc|² − R²) > 0,   oc = e − c,
    ///
    /// the discriminant the clip interval tests. f32 arithmetic changes it by a few ε32 S(u),
    /// S(u) = (D·oc)² + |D|² (|oc|² + R²), inputs included, so the range is where
    /// q + τ S ≥ 0 with τ = [`ROW_MARGIN`] (168 ε32). That is the quadratic
    /// α u² + 2β u + γ ≥ 0 with
    ///
    ///   α = (1 + τ) b₁² − K c₂,  β = (1 + τ) a₁ b₁ − K b₂,  γ = (1 + τ) a₁² − K a₂,
    ///   a₁ = A·oc, b₁ = B·oc, a₂ = A·A, b₂ = A·B, c₂ = B·B, K = |oc|² − R² − τ (|oc|² + R²).
    ///
    /// Where α < 0 it holds between its two roots, taken in columns and widened by two for
    /// the rounding of the roots and of u; where α ≥ 0 (the eye inside the sphere or level
    /// with it) the whole row is kept. A box is taken by its circumscribed sphere, which
    /// holds it; without clipping every column is kept. The cut to the near and far planes
    /// only shortens intervals, so the range ignores it.
    pub fn row_columns(&self, r: u32) -> Option<std::ops::Range<u32>> {
        let (centre, radius) = match self.shape {
            ClipShape::Sphere => (self.clip.center, self.clip.radius),
            ClipShape::Box { min, max } => ((min + max) * 0.5, (max - min).length() * 0.5),
            ClipShape::None => return Some(0..self.width),
        };
        let tau = ROW_MARGIN;
        let s = (2.0 * self.v_of_row(r) - 1.0) * self.ty;
        let a = self.fwd + self.right * (-self.tx) + self.up * s;
        let b = self.right * (2.0 * self.tx);
        let oc = self.eye - centre;
        let (oo, rr) = (oc.dot(oc), radius * radius);
        let k = oo - rr - tau * (oo + rr);
        let (a1, b1) = (a.dot(oc), b.dot(oc));
        let (a2, b2, c2) = (a.dot(a), a.dot(b), b.dot(b));
        let alpha = (1.0 + tau) * b1 * b1 - k * c2;
        let beta = (1.0 + tau) * a1 * b1 - k * b2;
        let gamma = (1.0 + tau) * a1 * a1 - k * a2;
        // NaN (from no finite input a frustum admits) keeps the row too.
        if alpha >= 0.0 || alpha.is_nan() {
            return Some(0..self.width);
        }
        // The roots, as the clip sphere's in t: a double root (Q ≥ 0 at one point only, so
        // q < 0 there by the margin) keeps no column.
        let (u0, u1) = sphere_span(alpha, beta, gamma)?;
        let columns = f64::from(self.width - 1);
        let first = (u0 * columns).floor() - 2.0;
        let last = (u1 * columns).ceil() + 2.0;
        if last < 0.0 || first > columns {
            return None;
        }
        Some(first.max(0.0) as u32..last.min(columns) as u32 + 1)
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

/// τ of [`Frustum::row_columns`]: the slack, relative to the discriminant's scale, by which
/// a row's columns include rays that rounding might bring inside the clip sphere.
pub const ROW_MARGIN: f64 = 1e-5;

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

    /// Whether pixel (p, r)'s interval is not empty in f32, computed as
    /// `shaders/shared/clip_region.wgsl` computes it (each operation rounded to f32, none
    /// fused): a stand-in for the GPU's arithmetic.
    fn f32_inside(f: &Frustum, p: u32, r: u32) -> bool {
        let v3 = |v: Vec3| [v.x as f32, v.y as f32, v.z as f32];
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let (eye, fwd, right, up) = (v3(f.eye), v3(f.fwd), v3(f.right), v3(f.up));
        let u = p as f32 / (f.width - 1) as f32;
        let v = 1.0 - r as f32 / (f.height - 1) as f32;
        let (s1, s2) = ((2.0 * u - 1.0) * f.tx as f32, (2.0 * v - 1.0) * f.ty as f32);
        let d: [f32; 3] = std::array::from_fn(|i| fwd[i] + s1 * right[i] + s2 * up[i]);
        let (z0, z1) = match f.shape {
            ClipShape::Sphere => {
                let centre = v3(f.clip.center);
                let oc: [f32; 3] = std::array::from_fn(|i| eye[i] - centre[i]);
                let a = dot(d, d);
                let half_b = dot(d, oc);
                let radius = f.clip.radius as f32;
                let c = dot(oc, oc) - radius * radius;
                let disc = half_b * half_b - a * c;
                if disc <= 0.0 || a == 0.0 {
                    return false;
                }
                let sq = disc.sqrt();
                let q = -(half_b + half_b.signum() * sq);
                let (z0, z1) = if q == 0.0 {
                    (-sq / a, sq / a)
                } else {
                    (q / a, c / q)
                };
                (z0.min(z1), z0.max(z1))
            }
            ClipShape::Box { min, max } => {
                let (lo, hi) = (v3(min), v3(max));
                let (mut t0, mut t1) = (-3.4e38f32, 3.4e38f32);
                for i in 0..3 {
                    if d[i] == 0.0 {
                        if eye[i] < lo[i] || eye[i] > hi[i] {
                            return false;
                        }
                        continue;
                    }
                    let (a, b) = ((lo[i] - eye[i]) / d[i], (hi[i] - eye[i]) / d[i]);
                    t0 = t0.max(a.min(b));
                    t1 = t1.min(a.max(b));
                }
                if t0 >= t1 || t0.is_nan() || t1.is_nan() {
                    return false;
                }
                (t0, t1)
            }
            ClipShape::None => return true,
        };
        let (near, span) = (f.z_near as f32, (f.z_far - f.z_near) as f32);
        ((z0 - near) / span).max(0.0) < ((z1 - near) / span).min(1.0)
    }

    /// Views for the row-column tests: far and near eyes, the eye inside the sphere, tilted
    /// and off-centre cameras, wide and narrow fields, boxes and no clipping (the gallery's
    /// views: `clip_rows_equal_clip_interval` in `packet`).
    fn views() -> Vec<(String, Frustum)> {
        let mut views = Vec::new();
        let view = |eye: Vec3, target: Vec3, up: Vec3, fov: f64, centre: Vec3, radius: f64| {
            let camera = Camera {
                eye,
                target,
                up,
                fov_y_deg: fov,
            };
            let clip = ClipSphere {
                center: centre,
                radius,
            };
            Frustum::new(&camera, &clip, 97, 61).expect("valid view")
        };
        let (o, y) = (Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0));
        let cases = [
            ("far", Vec3::new(0.0, 0.0, 5.0), o, y, 40.0, o, 1.5),
            ("near", Vec3::new(0.3, -0.2, 1.9), o, y, 60.0, o, 1.5),
            (
                "inside",
                Vec3::new(0.2, 0.1, 0.5),
                Vec3::new(0.0, 0.0, -1.0),
                y,
                50.0,
                o,
                1.5,
            ),
            (
                "level",
                Vec3::new(0.0, 0.0, 1.6),
                Vec3::new(1.0, 0.0, 1.6),
                y,
                90.0,
                o,
                1.5,
            ),
            (
                "tilted",
                Vec3::new(3.0, 2.0, -4.0),
                Vec3::new(0.4, -0.3, 0.2),
                Vec3::new(0.3, 1.0, 0.1),
                25.0,
                Vec3::new(0.5, -0.2, 0.1),
                1.1,
            ),
            ("narrow", Vec3::new(0.0, 0.0, 30.0), o, y, 4.0, o, 1.0),
            ("wide", Vec3::new(-2.0, 1.0, 2.5), o, y, 150.0, o, 1.0),
        ];
        for (name, eye, target, up, fov, centre, radius) in cases {
            let f = view(eye, target, up, fov, centre, radius);
            views.push((name.to_string(), f));
            let mut boxed = f;
            boxed.shape = ClipShape::Box {
                min: centre + Vec3::new(-0.9, -0.4, -0.7) * radius * 0.5,
                max: centre + Vec3::new(0.8, 0.5, 0.6) * radius * 0.5,
            };
            views.push((format!("{name} box"), boxed));
            let mut none = f;
            none.shape = ClipShape::None;
            views.push((format!("{name} unclipped"), none));
        }
        views
    }

    /// Every ray with a clip interval, in f64 or in f32, lies in its row's columns; and on
    /// clip spheres wholly in front of the eye, the columns exceed those rays by at most a
    /// few.
    #[test]
    fn row_columns_hold_every_ray_inside_and_little_else() {
        let (mut full_rows, mut exact_rows, mut checked) = (0, 0, 0);
        for (name, f) in views() {
            for r in 0..f.height {
                let inside: Vec<u32> = (0..f.width)
                    .filter(|&p| {
                        f.clip_interval(f.u_of_column(p), f.v_of_row(r)).is_some()
                            || f32_inside(&f, p, r)
                    })
                    .collect();
                let columns = f.row_columns(r);
                for &p in &inside {
                    assert!(
                        columns.as_ref().is_some_and(|c| c.contains(&p)),
                        "{name}: row {r}, column {p} is inside but not in {columns:?}"
                    );
                }
                // A sphere wholly in front of the eye has an ellipse for its outline, and a
                // bounded run of columns on each row; one reaching behind the eye's plane
                // makes rows whose lines meet it out to infinity, kept whole.
                let in_front = (f.clip.center - f.eye).dot(f.fwd) > 1.01 * f.clip.radius;
                if f.shape == ClipShape::Sphere && in_front {
                    let len = columns.map_or(0, |c| c.len());
                    let span = inside.last().map_or(0, |&l| (l - inside[0] + 1) as usize);
                    if len == f.width as usize && span < len {
                        full_rows += 1;
                    }
                    checked += 1;
                    exact_rows += usize::from(len <= span + 6);
                    // Rows next to the outline's top and bottom, where q + τ S ≥ 0 reaches
                    // further than q > 0, most of all in narrow fields of view.
                    let loose = span + 6 + f.width as usize / 8;
                    assert!(len <= loose, "{name}: row {r}: {len} columns for {span}");
                }
            }
        }
        assert!(
            full_rows == 0 && exact_rows >= checked * 9 / 10,
            "{exact_rows} of {checked} rows within 6 columns, {full_rows} whole"
        );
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

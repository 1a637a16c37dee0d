//! Two-sided Blinn-Phong shading (DESIGN §1.6), the CPU twin of the shading kernel.
//!
//! The normal at a hit is ∇f/‖∇f‖, turned to face the eye. The front material belongs to the
//! side ∇f points to (as in surf and SURFER), so a hit is on the back side exactly when the
//! normal had to be turned. Colours are given in sRGB; lighting is done in linear light.

use serde::{Deserialize, Serialize};

use crate::camera::Frustum;
use crate::vec3::Vec3;

/// A surface material (one per side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// sRGB colour, each channel in [0, 1].
    pub color: [f64; 3],
    pub ambient: f64,
    pub diffuse: f64,
    pub specular: f64,
    /// Blinn-Phong exponent.
    pub shininess: f64,
    /// Opacity of this side, used only when the scene enables transparency.
    pub alpha: f64,
}

impl Material {
    /// SURFER-like warm front side.
    pub const DEFAULT_FRONT: Material = Material {
        color: [0.96, 0.72, 0.26],
        ambient: 0.22,
        diffuse: 0.78,
        specular: 0.35,
        shininess: 40.0,
        alpha: 0.55,
    };
    /// Cool back side, so inside and outside are told apart at a glance.
    pub const DEFAULT_BACK: Material = Material {
        color: [0.36, 0.56, 0.86],
        ambient: 0.22,
        diffuse: 0.78,
        specular: 0.25,
        shininess: 40.0,
        alpha: 0.55,
    };
}

/// The frame a light's direction is given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightSpace {
    /// (right, up, towards the eye): the light turns with the camera, as in SURFER.
    #[default]
    Camera,
    /// World coordinates (x, y, z), as in POV-Ray.
    World,
}

/// A directional or point light, as written in a scene (`[[lights]]`).
///
/// Exactly one of `direction` and `position` is given (scene validation checks it). A point
/// light does not fade with distance (POV-Ray's default `fade_power 0`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Light {
    /// Direction from the surface towards the light (need not be unit length).
    #[serde(default, deserialize_with = "crate::triple::option")]
    pub direction: Option<[f64; 3]>,
    /// Position of a point light.
    #[serde(default, deserialize_with = "crate::triple::option")]
    pub position: Option<[f64; 3]>,
    #[serde(default = "white", deserialize_with = "crate::triple::deserialize")]
    pub color: [f64; 3],
    #[serde(default = "one")]
    pub intensity: f64,
    #[serde(default)]
    pub space: LightSpace,
    /// Whether the light casts hard shadows (one shadow ray per lit hit pixel).
    #[serde(default)]
    pub shadows: bool,
}

fn white() -> [f64; 3] {
    [1.0, 1.0, 1.0]
}

fn one() -> f64 {
    1.0
}

impl Light {
    /// A directional light towards `direction`, white, camera-relative, without shadows.
    pub fn directional(direction: [f64; 3], intensity: f64) -> Light {
        Light {
            direction: Some(direction),
            position: None,
            color: white(),
            intensity,
            space: LightSpace::Camera,
            shadows: false,
        }
    }

    /// A key light from the upper left and a dim fill from the right, both camera-relative, so
    /// that a bare equation renders well from any view.
    pub fn defaults() -> Vec<Light> {
        vec![
            Light::directional([-0.45, 0.65, 1.0], 0.85),
            Light::directional([0.9, -0.15, 0.5], 0.3),
        ]
    }

    /// The light in the frustum's coordinates (world coordinates less the frustum's
    /// `world_origin`) with linear-light radiance.
    ///
    /// Camera space has axes (right, up, towards the eye) and its origin at the eye, so a
    /// camera-space position (a, b, c) is e + a right + b up − c fwd.
    pub fn resolve(&self, frustum: &Frustum) -> ResolvedLight {
        let to_world = |[a, b, c]: [f64; 3]| match self.space {
            LightSpace::Camera => frustum.right * a + frustum.up * b - frustum.fwd * c,
            LightSpace::World => Vec3::new(a, b, c),
        };
        let lin = srgb_to_linear(self.color);
        let source = match (self.position, self.direction) {
            (Some(p), _) => LightSource::Point(match self.space {
                LightSpace::Camera => frustum.eye + to_world(p),
                LightSpace::World => to_world(p) - frustum.world_origin,
            }),
            (None, d) => LightSource::Directional(
                to_world(d.unwrap_or([0.0, 0.0, 1.0]))
                    .try_normalize()
                    .unwrap_or(-frustum.fwd),
            ),
        };
        ResolvedLight {
            source,
            radiance: lin.map(|x| x * self.intensity),
            shadows: self.shadows,
        }
    }
}

/// Where light comes from, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightSource {
    /// Unit direction towards the light.
    Directional(Vec3),
    /// Position of a point light.
    Point(Vec3),
}

/// A light ready for shading: world space, linear radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolvedLight {
    pub source: LightSource,
    pub radiance: [f64; 3],
    pub shadows: bool,
}

impl ResolvedLight {
    /// A white directional light of unit radiance towards the unit vector `direction`.
    pub fn directional(direction: Vec3) -> ResolvedLight {
        ResolvedLight {
            source: LightSource::Directional(direction),
            radiance: [1.0; 3],
            shadows: false,
        }
    }

    /// The unit vector from `point` towards the light and the distance to it (infinite for a
    /// directional light); `None` at the position of a point light.
    pub fn towards(&self, point: Vec3) -> Option<(Vec3, f64)> {
        match self.source {
            LightSource::Directional(d) => Some((d, f64::INFINITY)),
            LightSource::Point(p) => {
                let to = p - point;
                let distance = to.length();
                to.try_normalize().map(|l| (l, distance))
            }
        }
    }
}

/// sRGB transfer function, per channel.
pub fn srgb_to_linear(c: [f64; 3]) -> [f64; 3] {
    c.map(|x| {
        if x <= 0.04045 {
            x / 12.92
        } else {
            ((x + 0.055) / 1.055).powf(2.4)
        }
    })
}

/// Inverse sRGB transfer function, per channel, clamped to [0, 1].
pub fn linear_to_srgb(c: [f64; 3]) -> [f64; 3] {
    c.map(|x| {
        let x = x.clamp(0.0, 1.0);
        if x <= 0.0031308 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        }
    })
}

/// Quantises an sRGB colour in [0, 1] to 8 bits.
pub fn to_rgba8(c: [f64; 3]) -> [u8; 4] {
    let q = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c[0]), q(c[1]), q(c[2]), 255]
}

/// `to_rgba8(linear_to_srgb(c))` without the power function: each channel's code is the
/// number of the 255 linear-light values where the 8-bit sRGB code steps up (found once, to
/// the last bit, on the same function) that are ≤ the channel. A table over 4096 even buckets
/// of [0, 1] gives the count at the bucket's start, and at most two steps lie in a bucket (the
/// steps are ≥ 1/(255·12.92) ≈ 3.0e-4 apart, a bucket 2.4e-4 wide; the table's construction
/// checks it), so a channel costs one lookup and two compares, without a branch. The result
/// is the same byte for byte (the test `srgb8_table_matches_the_transfer_function` checks it
/// on a dense sample and at every step).
pub fn linear_to_srgb8(c: [f64; 3]) -> [u8; 4] {
    let table = Srgb8Table::get();
    [table.code(c[0]), table.code(c[1]), table.code(c[2]), 255]
}

/// The steps of [`linear_to_srgb8`] and the bucket index over them.
struct Srgb8Table {
    /// steps[j]: the smallest x with code(x) > j; the last two infinite, so that the two
    /// steps read after any bucket's start exist.
    steps: [f64; 257],
    /// bucket_start[b]: how many steps are ≤ b / BUCKETS, for b = 0..=BUCKETS (x = 1 is the
    /// last bucket's start).
    bucket_start: [u8; Srgb8Table::BUCKETS + 1],
}

impl Srgb8Table {
    const BUCKETS: usize = 4096;

    fn get() -> &'static Srgb8Table {
        static TABLE: std::sync::OnceLock<Srgb8Table> = std::sync::OnceLock::new();
        TABLE.get_or_init(Srgb8Table::new)
    }

    fn new() -> Srgb8Table {
        let code = |x: f64| to_rgba8(linear_to_srgb([x; 3]))[0];
        let mut steps = [f64::INFINITY; 257];
        for (j, step) in steps[..255].iter_mut().enumerate() {
            let above = |x: f64| code(x) > j as u8;
            // Bisect to the last bit, from a bracket a few thousand ulps around the step's
            // closed form (the linear value of the code boundary (j + ½)/255) when it holds,
            // else from [0, 1].
            let guess = srgb_to_linear([(j as f64 + 0.5) / 255.0; 3])[0];
            let (near_lo, near_hi) = (guess * (1.0 - 1e-12), guess * (1.0 + 1e-12));
            let (mut lo, mut hi) = if !above(near_lo) && above(near_hi) {
                (near_lo, near_hi)
            } else {
                (0.0f64, 1.0f64)
            };
            while next_up(lo) < hi {
                let mid = 0.5 * (lo + hi);
                let mid = if mid <= lo || mid >= hi {
                    next_up(lo)
                } else {
                    mid
                };
                if above(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            *step = hi;
        }
        let mut bucket_start = [0u8; Srgb8Table::BUCKETS + 1];
        for (b, start) in bucket_start.iter_mut().enumerate() {
            let x = b as f64 / Srgb8Table::BUCKETS as f64;
            *start = steps.partition_point(|&s| s <= x) as u8;
        }
        // `code` reads two steps past a bucket's start.
        assert!(
            bucket_start.windows(2).all(|b| b[1] - b[0] <= 2),
            "more than two sRGB steps in a bucket"
        );
        Srgb8Table {
            steps,
            bucket_start,
        }
    }

    #[inline]
    fn code(&self, x: f64) -> u8 {
        // Clamped to [0, 1], NaN to 0 (`f64::max` takes the number), as `to_rgba8`'s cast
        // takes NaN to 0. x·4096 is exact, so the bucket's start is ≤ x, a lower bound of
        // the count, and at most its next two steps are ≤ x too.
        #[allow(clippy::manual_clamp, reason = "clamp keeps NaN, and NaN must go to 0")]
        let x = x.max(0.0).min(1.0);
        let start = self.bucket_start[(x * Srgb8Table::BUCKETS as f64) as usize] as usize;
        let code =
            start + usize::from(self.steps[start] <= x) + usize::from(self.steps[start + 1] <= x);
        code as u8
    }
}

fn next_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

/// Blinn-Phong: ambient·base + Σ_lights L (diffuse·base·max(0, n·l) + specular·max(0, n·h)^s),
/// h = normalize(l + v), with n the unit normal facing the eye, v the unit vector to the eye
/// and l the unit vector from `point` to the light. Light i is skipped when bit i of
/// `shadowed` is set. Returns linear-light RGB.
pub fn blinn_phong(
    material: &Material,
    lights: &[ResolvedLight],
    point: Vec3,
    normal: Vec3,
    to_eye: Vec3,
    shadowed: u32,
) -> [f64; 3] {
    let base = srgb_to_linear(material.color);
    blinn_phong_on(material, base, lights, point, normal, to_eye, shadowed)
}

/// [`blinn_phong`] with the material's colour already in linear light (`base` =
/// `srgb_to_linear(material.color)`), for callers that shade many pixels of one material.
pub fn blinn_phong_on(
    material: &Material,
    base: [f64; 3],
    lights: &[ResolvedLight],
    point: Vec3,
    normal: Vec3,
    to_eye: Vec3,
    shadowed: u32,
) -> [f64; 3] {
    let mut out = base.map(|b| material.ambient * b);
    for (i, light) in lights.iter().enumerate() {
        if shadowed & (1 << i) != 0 {
            continue;
        }
        let Some((l, _)) = light.towards(point) else {
            continue;
        };
        let ndl = normal.dot(l);
        if ndl <= 0.0 {
            continue;
        }
        let h = (l + to_eye).try_normalize().unwrap_or(normal);
        let spec = material.specular * specular_power(normal.dot(h).max(0.0), material.shininess);
        for c in 0..3 {
            out[c] += light.radiance[c] * (material.diffuse * base[c] * ndl + spec);
        }
    }
    out
}

/// The largest whole shininess [`specular_power`] raises to by multiplication.
pub const WHOLE_SHININESS_MAX: f64 = 256.0;

/// Whether [`specular_power`] takes `shininess` by square-and-multiply.
#[inline(always)]
pub(crate) fn whole_shininess(shininess: f64) -> Option<u32> {
    (shininess.fract() == 0.0 && (1.0..=WHOLE_SHININESS_MAX).contains(&shininess))
        .then_some(shininess as u32)
}

/// x^shininess, the specular term's power, for x = n·h ∈ [0, 1]. A whole shininess n up to
/// [`WHOLE_SHININESS_MAX`] (the default 40 among them) goes by square-and-multiply
/// (`pow_int`; each squaring doubles its operand's relative error, so the result is
/// within about n ulp of x^n, 40 ulp ≈ 9e-15 at the default, where an 8-bit colour level is
/// 4e-3 wide), which the packet shading runs in vector lanes; any other by `powf`, a libm
/// call per lane. On the gallery's frames the two give the same bytes.
#[inline(always)]
pub fn specular_power(x: f64, shininess: f64) -> f64 {
    match whole_shininess(shininess) {
        Some(n) => pow_int(x, n),
        None => x.powf(shininess),
    }
}

/// a^n by square-and-multiply, the products of compiler-builtins' `__powidf2` in its order
/// (written out, so that every caller takes the same products whatever `powi` lowers to).
#[inline(always)]
pub(crate) fn pow_int(a: f64, n: u32) -> f64 {
    pow_int_lanes([a], n)[0]
}

/// [`pow_int`] on every lane, the exponent shared: its loop runs on n's bits, so the lanes'
/// products are vector multiplies.
#[inline(always)]
pub(crate) fn pow_int_lanes<const L: usize>(mut a: [f64; L], mut n: u32) -> [f64; L] {
    let mut product = [1.0; L];
    loop {
        if n & 1 != 0 {
            for l in 0..L {
                product[l] *= a[l];
            }
        }
        n >>= 1;
        if n == 0 {
            return product;
        }
        for l in 0..L {
            a[l] *= a[l];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The square-and-multiply power stays within 2n ulp of `powf` at every whole exponent n
    /// it takes, on [0, 1] (where n·h lies) and past it by rounding; other exponents are
    /// `powf`'s own bits.
    #[test]
    fn specular_power_is_powf_to_a_few_ulp() {
        let xs: Vec<f64> = (0..=2000)
            .map(|i| f64::from(i) / 2000.0)
            .chain([1.0 + f64::EPSILON, 1e-300, 0.999_999_999_7])
            .collect();
        for n in 1..=WHOLE_SHININESS_MAX as u32 {
            for &x in &xs {
                let exact = x.powf(f64::from(n));
                let ours = specular_power(x, f64::from(n));
                let ulp = (exact.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
                assert!(
                    (ours - exact).abs() <= 2.0 * f64::from(n) * ulp,
                    "{x}^{n}: {ours:e} against powf {exact:e}"
                );
            }
        }
        for s in [0.0, 0.5, 40.25, 257.0, 2048.0] {
            for &x in &xs {
                assert_eq!(
                    specular_power(x, s).to_bits(),
                    x.powf(s).to_bits(),
                    "{x}^{s}"
                );
            }
        }
    }

    #[test]
    fn srgb8_table_matches_the_transfer_function() {
        let reference = |x: f64| to_rgba8(linear_to_srgb([x; 3]))[0];
        let mut state = 1u64;
        let mut checked = 0;
        for i in 0..=200_000u32 {
            // An even grid over [-0.1, 1.1] and pseudo-random points.
            let x = -0.1 + 1.2 * f64::from(i) / 200_000.0;
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let y = (state >> 11) as f64 / (1u64 << 53) as f64;
            for v in [x, y] {
                assert_eq!(linear_to_srgb8([v; 3])[0], reference(v), "at {v:e}");
                checked += 1;
            }
        }
        // Around every step, to the last bit.
        for j in 1..=255u32 {
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if u32::from(reference(mid)) >= j {
                    hi = mid
                } else {
                    lo = mid
                }
            }
            for v in [lo, hi, next_up(hi), f64::from_bits(hi.to_bits() - 1)] {
                assert_eq!(linear_to_srgb8([v; 3])[0], reference(v), "at {v:e}");
            }
        }
        assert!(checked > 400_000);
        assert_eq!(linear_to_srgb8([f64::NAN, 2.0, -1.0])[..3], [0, 255, 0]);
    }

    #[test]
    fn srgb_round_trip_and_lighting_limits() {
        for x in [0.0, 0.01, 0.2, 0.5, 1.0] {
            let back = linear_to_srgb(srgb_to_linear([x; 3]))[0];
            assert!((back - x).abs() < 1e-12);
        }
        let m = Material::DEFAULT_FRONT;
        let n = Vec3::new(0.0, 0.0, 1.0);
        let head_on = [ResolvedLight::directional(n)];
        let lit = blinn_phong(&m, &head_on, Vec3::ZERO, n, n, 0);
        assert_eq!(blinn_phong(&m, &head_on, Vec3::ZERO, n, n, 1), {
            let behind = [ResolvedLight::directional(-n)];
            blinn_phong(&m, &behind, Vec3::ZERO, n, n, 0)
        });
        // A point light straight above the point lights it head on, whatever its distance.
        let point = [ResolvedLight {
            source: LightSource::Point(Vec3::new(0.0, 0.0, 7.0)),
            ..ResolvedLight::directional(n)
        }];
        assert_eq!(blinn_phong(&m, &point, Vec3::ZERO, n, n, 0), lit);
        let behind = [ResolvedLight::directional(-n)];
        let dark = blinn_phong(&m, &behind, Vec3::ZERO, n, n, 0);
        let base = srgb_to_linear(m.color);
        for c in 0..3 {
            assert!((dark[c] - m.ambient * base[c]).abs() < 1e-15);
            let full = m.ambient * base[c] + m.diffuse * base[c] + m.specular;
            assert!((lit[c] - full).abs() < 1e-12);
        }
    }
}

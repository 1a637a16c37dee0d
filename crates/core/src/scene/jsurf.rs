//! SURFER's `.jsurf` files → a [`SceneDescription`].
//!
//! A `.jsurf` file is a Java properties file, as written by IMAGINARY's SURFER and its
//! renderer jsurf. The keys read here:
//!
//! | key | meaning | here |
//! |---|---|---|
//! | `surface_equation` | the equation (`f` or `lhs = rhs`) | `[surface] equation` |
//! | `surface_parameter_NAME` | a parameter's value | `[surface] parameters` |
//! | `camera_type` | `PERSPECTIVE_CAMERA` or `ORTHOGRAPHIC_CAMERA` | see below |
//! | `camera_fov_y` | vertical field of view, degrees (default 60) | `fov_y_deg` |
//! | `camera_height` | an orthographic view's height (default 2) | see below |
//! | `camera_transform` | 4×4 matrix C (row-major) | the camera |
//! | `transform_matrix`, `rotation_matrix` | 4×4 matrices, T = transform · rotation | the camera |
//! | `surface_transform_matrix`, `scale_factor` | S = surface transform · 10^scale_factor | camera and clip sphere |
//! | `light_status_I` (`ON`/`OFF`), `light_position_I`, `light_color_I`, `light_intensity_I` | lights 0..8 | `[[lights]]`, point lights in camera space |
//! | `front_material_*`, `back_material_*`: `color`, `ambient_intensity`, `diffuse_intensity`, `specular_intensity`, `shininess` | materials | `[materials]` |
//! | `background_color` | r g b in [0, 1] | `[image] background` |
//!
//! Other keys (SURFER's antialiasing settings, window sizes) are ignored.
//!
//! # The camera and the clip sphere
//!
//! jsurf renders in *camera space*: the eye at the origin, looking along −z, with +y up.
//! A point p of camera space is the point q = T C⁻¹ p of *clipping space*, where only the
//! unit ball |q| ≤ 1 is drawn, and the point s = S q of *surface space*, where f is
//! evaluated. surfcast works in surface space throughout, so with M = S T C⁻¹:
//!
//! - the eye is M·(0, 0, 0, 1), the view direction M·(0, 0, −1, 0), up M·(0, 1, 0, 0);
//! - the clip sphere is the image of the unit ball under S: centre S·(0, 0, 0, 1), radius the
//!   scale of S (so a `scale_factor` of s alone gives radius 10^s, centred at the origin);
//! - the field of view is `camera_fov_y`. Both M and S must be similarities (rotation,
//!   uniform scale, translation): that is all SURFER writes, and what keeps angles.
//!
//! jsurf's horizontal extent is tan(fov_y / 2)·W/H where surfcast's is tan(fov_y / 2)·(W−1)/(H−1)
//! (pixel centres on the frustum's edges, DESIGN §2.1): the same picture up to half a pixel.
//!
//! An orthographic camera (`ORTHOGRAPHIC_CAMERA`, jsurf's own default) has no perspective
//! counterpart exactly; it is approximated by a perspective camera with a 0.5° field of
//! view, moved back along the view direction until the plane through the clip centre shows
//! `camera_height` (scaled by M). Sizes then vary by at most R / D over the clip sphere's
//! depth (R its radius, D the distance), about 0.4 % for a sphere as tall as the view.

use std::collections::BTreeMap;

use crate::scene::{MaterialPatch, SceneDescription, SceneError, SurfaceSection};
use crate::shade::{Light, LightSpace};
use crate::vec3::Vec3;

/// The most lines a `.jsurf` file may have (SURFER writes about 60): the properties map
/// holds an entry of about 100 bytes per line, so this bounds its memory as
/// [`crate::scene::MAX_TOML_NODES`] bounds a TOML scene's.
pub const MAX_JSURF_LINES: usize = 65_536;

/// Lights jsurf reads (`light_*_0` to `light_*_7`).
const LIGHTS: usize = 8;

/// The field of view that stands in for an orthographic camera.
const ORTHOGRAPHIC_FOV_DEG: f64 = 0.5;

/// Parses Java properties text: `key=value`, `key: value` or `key value` per logical line,
/// `#` and `!` comments, a trailing backslash continuing the line, and the escapes `\t`,
/// `\n`, `\r`, `\f`, `\uXXXX` and `\` before any other character. Later keys win. Each value
/// comes with the 1-based line it started on.
pub fn parse_properties(text: &str) -> BTreeMap<String, (String, usize)> {
    let mut out = BTreeMap::new();
    let mut lines = text.lines().enumerate().peekable();
    while let Some((index, first)) = lines.next() {
        let trimmed = first.trim_start();
        if trimmed.is_empty() || trimmed.starts_with('#') || trimmed.starts_with('!') {
            continue;
        }
        // Join continuation lines: an odd number of trailing backslashes continues.
        let mut logical = trimmed.to_string();
        while ends_in_odd_backslashes(&logical) {
            logical.pop();
            match lines.next() {
                Some((_, next)) => logical.push_str(next.trim_start()),
                None => break,
            }
        }
        let (key, value) = split_key_value(&logical);
        out.insert(unescape(&key), (unescape(&value), index + 1));
    }
    out
}

fn ends_in_odd_backslashes(s: &str) -> bool {
    s.chars().rev().take_while(|&c| c == '\\').count() % 2 == 1
}

/// Splits at the first unescaped `=`, `:` or whitespace; the separator's surrounding blanks
/// belong to neither part.
fn split_key_value(line: &str) -> (String, String) {
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '\\' => i += 2,
            '=' | ':' | ' ' | '\t' | '\u{c}' => break,
            _ => i += 1,
        }
    }
    let key: String = chars[..i.min(chars.len())].iter().collect();
    let mut j = i;
    while j < chars.len() && matches!(chars[j], ' ' | '\t' | '\u{c}') {
        j += 1;
    }
    if j < chars.len() && matches!(chars[j], '=' | ':') {
        j += 1;
        while j < chars.len() && matches!(chars[j], ' ' | '\t' | '\u{c}') {
            j += 1;
        }
    }
    (key, chars[j.min(chars.len())..].iter().collect())
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next() {
            Some('t') => out.push('\t'),
            Some('n') => out.push('\n'),
            Some('r') => out.push('\r'),
            Some('f') => out.push('\u{c}'),
            Some('u') => {
                let hex: String = chars.by_ref().take(4).collect();
                match u32::from_str_radix(&hex, 16).ok().and_then(char::from_u32) {
                    Some(u) => out.push(u),
                    None => out.push_str(&hex),
                }
            }
            Some(other) => out.push(other),
            None => {}
        }
    }
    out
}

/// A 4×4 matrix acting on column vectors, rows as jsurf writes them.
type Mat4 = [[f64; 4]; 4];

const IDENTITY: Mat4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn apply(m: &Mat4, v: [f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (o, row) in out.iter_mut().zip(m) {
        *o = row.iter().zip(&v).map(|(a, b)| a * b).sum();
    }
    out
}

/// Gauss–Jordan elimination with partial pivoting; `None` if singular.
fn invert(m: &Mat4) -> Option<Mat4> {
    let mut a = *m;
    let mut inv = IDENTITY;
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let p = a[col][col];
        for j in 0..4 {
            a[col][j] /= p;
            inv[col][j] /= p;
        }
        for i in 0..4 {
            if i != col {
                let f = a[i][col];
                for j in 0..4 {
                    a[i][j] -= f * a[col][j];
                    inv[i][j] -= f * inv[col][j];
                }
            }
        }
    }
    Some(inv)
}

/// The uniform scale of an affine similarity, or why `m` is not one.
fn similarity_scale(m: &Mat4) -> Result<f64, String> {
    if m[3][0] != 0.0 || m[3][1] != 0.0 || m[3][2] != 0.0 || m[3][3] != 1.0 {
        return Err("is projective (its last row is not 0 0 0 1)".into());
    }
    let column = |j: usize| Vec3::new(m[0][j], m[1][j], m[2][j]);
    let (a, b, c) = (column(0), column(1), column(2));
    let k = a.length();
    let tol = 1e-6 * k.max(f64::MIN_POSITIVE);
    let ok = k > 0.0
        && (b.length() - k).abs() <= tol
        && (c.length() - k).abs() <= tol
        && a.dot(b).abs() <= tol * k
        && a.dot(c).abs() <= tol * k
        && b.dot(c).abs() <= tol * k;
    if ok {
        Ok(k)
    } else {
        Err(
            "is not a similarity (only rotations, uniform scales and translations are supported)"
                .into(),
        )
    }
}

/// Reads `.jsurf` text (`origin` names it in errors) into a scene description; see the module
/// documentation for the mapping.
pub fn from_jsurf(text: &str, origin: &str) -> Result<SceneDescription, SceneError> {
    if let Some((index, _)) = text.lines().enumerate().nth(MAX_JSURF_LINES) {
        return Err(SceneError::Invalid {
            origin: format!("{origin}:{}", index + 1),
            message: format!("more than {MAX_JSURF_LINES} lines: this is not a SURFER file"),
        });
    }
    let props = parse_properties(text);
    let invalid = |line: usize, message: String| SceneError::Invalid {
        origin: if line > 0 {
            format!("{origin}:{line}")
        } else {
            origin.to_string()
        },
        // Messages quote keys and values: never raw control characters, never megabytes.
        message: crate::quote::message(&message),
    };
    let get = |key: &str| props.get(key).map(|(v, line)| (v.trim(), *line));
    let numbers = |key: &str, n: usize| -> Result<Option<Vec<f64>>, SceneError> {
        let Some((v, line)) = get(key) else {
            return Ok(None);
        };
        let parsed: Result<Vec<f64>, _> = v.split_whitespace().map(str::parse::<f64>).collect();
        match parsed {
            Ok(x) if x.len() == n && x.iter().all(|x| x.is_finite()) => Ok(Some(x)),
            _ => Err(invalid(
                line,
                format!("{key} = {v:?}: expected {n} finite numbers separated by spaces"),
            )),
        }
    };
    let number =
        |key: &str| -> Result<Option<f64>, SceneError> { Ok(numbers(key, 1)?.map(|x| x[0])) };
    let triple = |key: &str| -> Result<Option<[f64; 3]>, SceneError> {
        Ok(numbers(key, 3)?.map(|x| [x[0], x[1], x[2]]))
    };
    let matrix = |key: &str| -> Result<Mat4, SceneError> {
        Ok(numbers(key, 16)?.map_or(IDENTITY, |x| {
            let mut m = [[0.0; 4]; 4];
            for (i, v) in x.iter().enumerate() {
                m[i / 4][i % 4] = *v;
            }
            m
        }))
    };

    let Some((equation, _)) = get("surface_equation") else {
        return Err(invalid(
            0,
            "no surface_equation: not a SURFER (.jsurf) file".into(),
        ));
    };
    let mut parameters = BTreeMap::new();
    for (key, (value, line)) in &props {
        if let Some(name) = key.strip_prefix("surface_parameter_") {
            let v: f64 = value.trim().parse().map_err(
                |_| // The key is the file's: escaped, so that the message stays one line.
                invalid(
                    *line,
                    format!("{} = {value:?}: expected a number", key.escape_debug()),
                ),
            )?;
            parameters.insert(name.to_string(), v);
        }
    }

    // M = S T C⁻¹ maps camera space to surface space (module documentation).
    let camera = matrix("camera_transform")?;
    let transform = mul(&matrix("transform_matrix")?, &matrix("rotation_matrix")?);
    let scale = 10f64.powf(number("scale_factor")?.unwrap_or(0.0));
    let scaling = [
        [scale, 0.0, 0.0, 0.0],
        [0.0, scale, 0.0, 0.0],
        [0.0, 0.0, scale, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let surface = mul(&matrix("surface_transform_matrix")?, &scaling);
    let line_of = |key: &str| get(key).map_or(0, |(_, l)| l);
    let camera_inverse = invert(&camera).ok_or_else(|| {
        invalid(
            line_of("camera_transform"),
            "camera_transform is singular".into(),
        )
    })?;
    let to_surface = mul(&surface, &mul(&transform, &camera_inverse));
    let clip_radius = similarity_scale(&surface).map_err(|why| {
        invalid(
            line_of("surface_transform_matrix"),
            format!("the surface transform {why}"),
        )
    })?;
    let view_scale = similarity_scale(&to_surface).map_err(|why| {
        invalid(
            line_of("camera_transform"),
            format!("the product of the camera and rotation transforms {why}"),
        )
    })?;
    let point = |v: [f64; 4]| Vec3::new(v[0], v[1], v[2]);
    let centre = point(apply(&surface, [0.0, 0.0, 0.0, 1.0]));
    let mut eye = point(apply(&to_surface, [0.0, 0.0, 0.0, 1.0]));
    let fwd = point(apply(&to_surface, [0.0, 0.0, -1.0, 0.0])) * (1.0 / view_scale);
    let up = point(apply(&to_surface, [0.0, 1.0, 0.0, 0.0])) * (1.0 / view_scale);

    let camera_type = get("camera_type").map_or("ORTHOGRAPHIC_CAMERA", |(v, _)| v);
    let fov_y_deg = match camera_type {
        "PERSPECTIVE_CAMERA" => number("camera_fov_y")?.unwrap_or(60.0),
        "ORTHOGRAPHIC_CAMERA" => {
            let height = number("camera_height")?.unwrap_or(2.0);
            // A view of no height (or a negative one) puts the eye at the centre (or
            // behind it): refused, naming the key.
            if !(height > 0.0 && height.is_finite()) {
                return Err(invalid(
                    line_of("camera_height"),
                    format!("camera_height = {height}: expected a positive number"),
                ));
            }
            let height = height * view_scale;
            let distance = 0.5 * height / (0.5 * ORTHOGRAPHIC_FOV_DEG).to_radians().tan();
            let depth = (centre - eye).dot(fwd);
            eye = eye + fwd * (depth - distance);
            ORTHOGRAPHIC_FOV_DEG
        }
        other => {
            return Err(invalid(
                line_of("camera_type"),
                format!(
                    "camera_type {other:?}: expected PERSPECTIVE_CAMERA or ORTHOGRAPHIC_CAMERA"
                ),
            ));
        }
    };
    if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
        return Err(invalid(
            line_of("camera_fov_y"),
            format!("camera_fov_y = {fov_y_deg}: it must lie in (0, 180)"),
        ));
    }
    let target = eye + fwd * (centre - eye).dot(fwd).abs().max(clip_radius);

    let mut d = SceneDescription {
        surface: SurfaceSection {
            equation: equation.to_string(),
            parameters,
            ..SurfaceSection::default()
        },
        ..SceneDescription::default()
    };
    d.camera.eye = Some(eye.to_array());
    d.camera.target = Some(target.to_array());
    d.camera.up = Some(up.to_array());
    d.camera.fov_y_deg = Some(fov_y_deg);
    d.clip.center = Some(centre.to_array());
    d.clip.radius = Some(clip_radius);
    d.image.background = triple("background_color")?;

    for i in 0..LIGHTS {
        let key = |what: &str| format!("light_{what}_{i}");
        match get(&key("status")) {
            Some(("ON", _)) => {}
            Some(("OFF", _)) | None => continue,
            Some((other, line)) => {
                return Err(invalid(
                    line,
                    format!("{} = {other:?}: expected ON or OFF", key("status")),
                ));
            }
        }
        // Camera space, as SURFER's lights turn with the view; our camera space is in world
        // units, jsurf's in camera units.
        let position = triple(&key("position"))?.unwrap_or([0.0; 3]);
        d.lights.push(Light {
            direction: None,
            position: Some(position.map(|x| x * view_scale)),
            color: triple(&key("color"))?.unwrap_or([1.0; 3]),
            intensity: number(&key("intensity"))?.unwrap_or(1.0),
            space: LightSpace::Camera,
            shadows: false,
        });
    }
    let material = |side: &str| -> Result<Option<MaterialPatch>, SceneError> {
        let key = |what: &str| format!("{side}_material_{what}");
        let patch = MaterialPatch {
            color: triple(&key("color"))?,
            ambient: number(&key("ambient_intensity"))?,
            diffuse: number(&key("diffuse_intensity"))?,
            specular: number(&key("specular_intensity"))?,
            shininess: number(&key("shininess"))?,
            alpha: None,
        };
        Ok((patch != MaterialPatch::default()).then_some(patch))
    };
    d.materials.front = material("front")?;
    d.materials.back = material("back")?;
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn properties_follow_the_java_rules() {
        let p = parse_properties(
            "# comment\n! also\n  a = 1\nb:2\nc 3\nlong = x^2 + \\\n    y^2\nesc = tab\\tu\\u00e9\\=\n\nempty\n",
        );
        let v = |k: &str| p.get(k).map(|(v, _)| v.as_str());
        assert_eq!(v("a"), Some("1"));
        assert_eq!(v("b"), Some("2"));
        assert_eq!(v("c"), Some("3"));
        assert_eq!(v("long"), Some("x^2 + y^2"));
        assert_eq!(v("esc"), Some("tab\tué="));
        assert_eq!(v("empty"), Some(""));
        assert_eq!(p.get("long").map(|(_, l)| *l), Some(6));
    }

    #[test]
    fn inverse_and_similarity() {
        let m: Mat4 = [
            [0.0, -2.0, 0.0, 1.0],
            [2.0, 0.0, 0.0, 2.0],
            [0.0, 0.0, 2.0, 3.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let inv = invert(&m).expect("invertible");
        let id = mul(&m, &inv);
        for i in 0..4 {
            for j in 0..4 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((id[i][j] - want).abs() < 1e-12, "{id:?}");
            }
        }
        assert_eq!(similarity_scale(&m), Ok(2.0));
        let mut sheared = m;
        sheared[0][2] = 0.5;
        assert!(similarity_scale(&sheared).is_err());
    }
}

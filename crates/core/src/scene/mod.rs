//! Scene files (TOML) and their validation.
//!
//! ```toml
//! [surface]
//! equation = "(x^2+y^2+z^2+a)^2 - 4*(x^2+y^2)"
//! parameters = { a = 0.84 }
//! [camera]                      # every field optional
//! eye = [0, -4, 2]
//! target = [0, 0, 0]
//! up = [0, 0, 1]
//! fov_y_deg = 40                # vertical: between the top and bottom rows' rays
//! [clip]
//! center = [0, 0, 0]
//! radius = 1.6
//! [image]
//! width = 512
//! height = 512
//! background = [1, 1, 1]        # sRGB in [0, 1]
//! [render]
//! root_finder = "knot_insertion" # or "bezier_subdivision"
//! tolerance = 1e-9              # in the frustum's w (0 = near plane, 1 = far plane)
//! max_iterations = 200
//! [material.front]              # the side ∇f points to
//! color = [0.96, 0.72, 0.26]
//! [material.back]
//! color = [0.36, 0.56, 0.86]
//! [[light]]                     # none given: a key and a fill light
//! direction = [-0.5, 0.7, 1]    # towards the light; camera space unless space = "world"
//! [effects]                     # post-processing, each off unless enabled
//! singularities = true          # flag singular points (DESIGN §1.7)
//! singular_epsilon = 0.75       # per pixel, relative to max|g_ijk| (scale invariant)
//! singular_color = [0.9, 0.1, 0.45]
//! antialias = true              # antialias silhouettes and creases
//! crease_cos = 0.5              # neighbouring normals with n1·n2 below this are an edge
//! fog = true                    # depth cueing: hits fade towards fog_color with depth
//! fog_color = [1, 1, 1]         # default: the background
//! fog_density = 0.7             # share of the fog colour at the far plane
//! ```
//!
//! Unknown keys are errors that name the key and the file.

pub mod jsurf;
pub(crate) mod overrides;

pub use crate::triple::parse_triple;
pub use overrides::SceneOverrides;

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::camera::{Camera, ClipShape, ClipSphere, Frustum, ViewError};
use crate::effects::{Effects, EffectsSection};
use crate::parse::{ParseError, parse_equation_about};
use crate::poly::Polynomial;
use crate::roots::{RootFinder, RootSettings};
use crate::shade::{Light, Material, linear_to_srgb, srgb_to_linear};
use crate::vec3::Vec3;

/// The PNG text keyword under which surfcast stores a frame's scene (TOML): `surfcast
/// render picture.png` and the viewer read it back.
pub const SCENE_KEYWORD: &str = "surfcast-scene";

/// What the image shows: the shaded surface, or one of the numbers behind it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ViewMode {
    /// The lit surface (the default).
    #[default]
    Shaded,
    /// Forward depth: white at the near plane, black at the far plane.
    Depth,
    /// The unit normal n as the colour (n + 1)/2.
    Normals,
    /// Root-finder iterations, log2(1 + k)/log2(1 + cap) on a heat map.
    Iterations,
    /// Flags: grey hits, blue back sides, yellow edges, magenta singular points, dimmed
    /// shadowed pixels.
    Flags,
}

impl ViewMode {
    pub const ALL: [ViewMode; 5] = [
        ViewMode::Shaded,
        ViewMode::Depth,
        ViewMode::Normals,
        ViewMode::Iterations,
        ViewMode::Flags,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ViewMode::Shaded => "shaded",
            ViewMode::Depth => "depth",
            ViewMode::Normals => "normals",
            ViewMode::Iterations => "iterations",
            ViewMode::Flags => "flags",
        }
    }

    /// The shader code (`View.view_mode`).
    pub fn code(self) -> u32 {
        self as u32
    }
}

/// Largest image side accepted.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Largest pixel count accepted (a frame holds about 25 bytes of buffers per pixel).
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;
/// Most lights a scene may have.
pub const MAX_LIGHTS: usize = 8;
/// Most surface layers transparency blends per pixel.
pub const MAX_LAYERS: u32 = 32;
/// Most steps of sign marching.
pub const MAX_MARCHING_STEPS: u32 = 1 << 16;
/// Largest iteration cap accepted.
pub const MAX_ITERATION_CAP: u32 = 100_000;

/// A scene as written in a file: everything optional except the equation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDescription {
    pub surface: SurfaceSection,
    #[serde(default)]
    pub camera: CameraSection,
    #[serde(default)]
    pub clip: ClipSection,
    #[serde(default)]
    pub image: ImageSection,
    #[serde(default)]
    pub render: RenderSection,
    /// `[materials.front]`, `[materials.back]` (`[material.*]` is accepted too).
    #[serde(default, alias = "material")]
    pub materials: MaterialSection,
    /// `[[lights]]` (`[[light]]` is accepted too); none given: a key and a fill light.
    #[serde(default, alias = "light")]
    pub lights: Vec<Light>,
    #[serde(default)]
    pub effects: EffectsSection,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSection {
    pub equation: String,
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// Short identifier (gallery scenes).
    pub name: Option<String>,
    pub title: Option<String>,
    /// A line about what is special.
    pub note: Option<String>,
}

/// `[camera]`. With the `cli` feature each key is also a flag of the `surfcast` command, with
/// the doc comment as its help (so a new key is one edit here).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// The camera's position, in the equation's coordinates (default: the target moved back
    /// along +z by 3 clip radii).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub eye: Option<[f64; 3]>,
    /// The point the camera looks at, the image's centre (default: the clip centre).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub target: Option<[f64; 3]>,
    /// The direction that is up in the image; it need not be at right angles to the view
    /// (default: 0,1,0).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub up: Option<[f64; 3]>,
    /// Vertical field of view in degrees, between the top and bottom rows' rays (default:
    /// the clip sphere fills 90% of the image height).
    #[cfg_attr(
        feature = "cli",
        arg(long = "fov", value_name = "DEG", allow_negative_numbers = true)
    )]
    pub fov_y_deg: Option<f64>,
}

/// `[clip]` (flags `--clip-kind`, `--clip-center`, …; see [`CameraSection`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct ClipSection {
    /// Clip region: sphere (default), box (with min and max) or none. Choosing one from
    /// outside the scene file (a flag, [`SceneOverrides`]) drops the other shape's keys.
    #[cfg_attr(
        feature = "cli",
        arg(long = "clip-kind", id = "clip_kind", value_name = "KIND")
    )]
    pub kind: Option<ClipKind>,
    /// Centre of the clip sphere (with no clipping: of the sphere whose near and far planes
    /// bound the view); f is expanded about it (default: the origin).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long = "clip-center", id = "clip_center", value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub center: Option<[f64; 3]>,
    /// Radius of the clip sphere, in the equation's units: only the surface inside is drawn
    /// (default: 2; gallery scenes set their own).
    #[cfg_attr(
        feature = "cli",
        arg(
            long = "clip-radius",
            id = "clip_radius",
            value_name = "R",
            allow_negative_numbers = true
        )
    )]
    pub radius: Option<f64>,
    /// Lowest corner of a clip box (implies the box).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long = "clip-min", id = "clip_min", value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub min: Option<[f64; 3]>,
    /// Highest corner of a clip box (implies the box).
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long = "clip-max", id = "clip_max", value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub max: Option<[f64; 3]>,
}

/// `[clip] kind`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ClipKind {
    /// Only the part inside the sphere (center, radius) is drawn, as in SURFER.
    #[default]
    Sphere,
    /// Only the part inside the axis-aligned box [min, max]; near and far planes come from the
    /// box's circumscribed sphere.
    Box,
    /// No clipping: everything between the near and far planes of the sphere (center, radius).
    None,
}

/// `[image]` (flags `--background`, `--mode`, …; the size is the command's `--size WxH`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct ImageSection {
    /// Default 512.
    #[cfg_attr(feature = "cli", arg(skip))]
    pub width: Option<u32>,
    /// Default 512.
    #[cfg_attr(feature = "cli", arg(skip))]
    pub height: Option<u32>,
    /// Colour of pixels that miss the surface, sRGB in [0, 1] (default: 1,1,1, white); with
    /// a background top, the bottom row's colour.
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "R,G,B", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub background: Option<[f64; 3]>,
    /// Top row's colour of a vertical background gradient down to the background, sRGB in
    /// [0, 1], blended in linear light.
    #[serde(default, deserialize_with = "crate::triple::option")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "R,G,B", value_parser = parse_triple, allow_hyphen_values = true)
    )]
    pub background_top: Option<[f64; 3]>,
    /// What the image shows: the shaded surface (default), or depth, normals, iterations or
    /// flags.
    #[cfg_attr(feature = "cli", arg(long))]
    pub mode: Option<ViewMode>,
}

/// `[render]` (flags `--root-finder`, `--tolerance`, …).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    /// How each ray's first root is found. Unnamed, each renderer takes its fastest exact
    /// search: the GPU kernels Bézier subdivision, the CPU fast path its packets, the f64
    /// reference knot insertion. Named, the GPU kernels and the reference run it; the CPU
    /// fast path searches by its own exact packet method whichever exact finder is named.
    #[cfg_attr(feature = "cli", arg(long, value_name = "FINDER"))]
    pub root_finder: Option<RootFinder>,
    /// Root-finder tolerance in the frustum's w, 0 at the near plane and 1 at the far one
    /// (default: 1e-9).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "W", allow_negative_numbers = true)
    )]
    pub tolerance: Option<f64>,
    /// Most steps of the root search per ray; a ray that reaches it is counted as stopped at
    /// the cap (default: 200).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub max_iterations: Option<u32>,
    /// Steps of the sign-marching finder (default: 64).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub marching_steps: Option<u32>,
    /// Precision of the GPU's roots: f32, or f32 polished in f64 (the default, where the
    /// device has SHADER_F64).
    #[cfg_attr(feature = "cli", arg(long, value_name = "PRECISION"))]
    pub gpu_precision: Option<GpuPrecision>,
}

/// `[render] gpu_precision`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum GpuPrecision {
    /// Roots in f32 only.
    F32,
    /// Roots in f32, then Newton steps in f64 on f itself, where the device has
    /// `SHADER_F64` (elsewhere the same as f32).
    #[default]
    F64Polish,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    pub front: Option<MaterialPatch>,
    pub back: Option<MaterialPatch>,
}

/// A material as written in a scene: the fields given replace the side's defaults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialPatch {
    #[serde(default, deserialize_with = "crate::triple::option")]
    pub color: Option<[f64; 3]>,
    pub ambient: Option<f64>,
    pub diffuse: Option<f64>,
    pub specular: Option<f64>,
    pub shininess: Option<f64>,
    /// Opacity in [0, 1], used only with `[effects] transparency = true`.
    pub alpha: Option<f64>,
}

impl MaterialPatch {
    pub fn apply(&self, base: Material) -> Material {
        Material {
            color: self.color.unwrap_or(base.color),
            ambient: self.ambient.unwrap_or(base.ambient),
            diffuse: self.diffuse.unwrap_or(base.diffuse),
            specular: self.specular.unwrap_or(base.specular),
            shininess: self.shininess.unwrap_or(base.shininess),
            alpha: self.alpha.unwrap_or(base.alpha),
        }
    }
}

/// A scene that failed to load or validate; every message names its source.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    #[error("cannot read {origin}: {source}")]
    Read {
        origin: String,
        source: std::io::Error,
    },
    #[error("{origin}:{line}:{column}: {message}")]
    Toml {
        origin: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{}equation: {source}", prefix(origin))]
    Equation { origin: String, source: ParseError },
    #[error("{}{source}", prefix(origin))]
    View { origin: String, source: ViewError },
    #[error("{}{message}", prefix(origin))]
    Invalid { origin: String, message: String },
}

/// A validated scene, ready to render.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Where the scene came from (a path, `gallery:NAME` or `command line`), for messages.
    pub origin: String,
    pub description: SceneDescription,
    /// f expanded about the bounding sphere's centre c: g(X) = f(c + X), the polynomial every
    /// stage evaluates, in the coordinates of [`Scene::frustum`] (world minus c).
    pub polynomial: Polynomial,
    pub camera: Camera,
    /// The bounding sphere: near and far planes, and the clip region for a sphere.
    pub clip: ClipSphere,
    pub clip_shape: ClipShape,
    pub width: u32,
    pub height: u32,
    pub background: [f64; 3],
    /// The top row's colour of a vertical background gradient.
    pub background_top: Option<[f64; 3]>,
    pub render: RootSettings,
    pub gpu_precision: GpuPrecision,
    /// What the image shows.
    pub view_mode: ViewMode,
    pub front: Material,
    pub back: Material,
    pub lights: Vec<Light>,
    /// Post-processing effects: each runs only when enabled here.
    pub effects: Effects,
}

impl SceneDescription {
    /// Parses TOML text; `origin` names the source in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<SceneDescription, SceneError> {
        check_toml_structure(text).map_err(|(at, message)| {
            let (line, column) = line_column(text, at);
            SceneError::Toml {
                origin: origin.to_string(),
                line,
                column,
                message,
            }
        })?;
        toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| line_column(text, s.start))
                .unwrap_or((1, 1));
            SceneError::Toml {
                origin: origin.to_string(),
                line,
                column,
                message: crate::quote::message(&e.message().replace('\n', " ")),
            }
        })
    }

    /// Reads a scene file by its extension: `.jsurf` is a SURFER file ([`crate::jsurf`]),
    /// `.png` a picture surfcast wrote (the scene in its text chunk), anything else TOML.
    pub fn from_file(path: &Path) -> Result<SceneDescription, SceneError> {
        let origin = path.display().to_string();
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if extension.as_deref() == Some("png") {
            return SceneDescription::from_png(path);
        }
        let text = read_limited(path, MAX_SCENE_BYTES).map_err(|source| SceneError::Read {
            origin: origin.clone(),
            source,
        })?;
        match extension.as_deref() {
            Some("jsurf") => crate::jsurf::from_jsurf(&text, &origin),
            _ => SceneDescription::from_toml(&text, &origin),
        }
    }

    /// The scene a PNG written by surfcast carries in its [`SCENE_KEYWORD`] text chunk. Only
    /// the chunks before the image data are read.
    pub fn from_png(path: &Path) -> Result<SceneDescription, SceneError> {
        let origin = path.display().to_string();
        let read = |source| SceneError::Read {
            origin: origin.clone(),
            source,
        };
        // A PNG is read with seeks, which a FIFO or device cannot do (and opening a FIFO
        // without a writer would block).
        if !std::fs::metadata(path).map_err(read)?.is_file() {
            return Err(read(std::io::Error::other(
                "not a regular file (a PNG scene must be a file)",
            )));
        }
        let file = std::fs::File::open(path).map_err(read)?;
        SceneDescription::from_png_reader(std::io::BufReader::new(file), &origin)
    }

    /// As [`SceneDescription::from_png`], from PNG bytes; `origin` names them in errors.
    pub fn from_png_reader(
        reader: impl std::io::BufRead + std::io::Seek,
        origin: &str,
    ) -> Result<SceneDescription, SceneError> {
        let read = |message: String| SceneError::Read {
            origin: origin.to_string(),
            source: std::io::Error::other(message),
        };
        // The chunks before the image data are held compressed, within `PNG_CHUNK_BYTES`;
        // the scene is inflated only up to one byte past its limit, so a zlib bomb costs
        // at most that much memory and the time to inflate 8 MiB.
        let mut decoder = png::Decoder::new_with_limits(
            reader,
            png::Limits {
                bytes: PNG_CHUNK_BYTES,
            },
        );
        decoder.set_ignore_text_chunk(false);
        let png = decoder.read_info().map_err(|e| read(e.to_string()))?;
        let text = png
            .info()
            .utf8_text
            .iter()
            .find(|chunk| chunk.keyword == SCENE_KEYWORD)
            .map(|chunk| {
                let mut chunk = chunk.clone();
                match chunk.decompress_text_with_limit(MAX_SCENE_BYTES as usize + 1) {
                    Err(png::DecodingError::Format(e))
                        if e.to_string().contains("decompression space") =>
                    {
                        Err(format!(
                            "its scene is longer than the {MAX_SCENE_BYTES} bytes allowed"
                        ))
                    }
                    Err(e) => Err(e.to_string()),
                    Ok(()) => chunk.get_text().map_err(|e| e.to_string()),
                }
            })
            .transpose()
            .map_err(read)?;
        let Some(text) = text else {
            return Err(SceneError::Invalid {
                origin: origin.to_string(),
                message: "this PNG carries no surfcast scene (surfcast stores one in the \
                          pictures it writes)"
                    .into(),
            });
        };
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(read(format!(
                "its scene is longer than the {MAX_SCENE_BYTES} bytes allowed"
            )));
        }
        SceneDescription::from_toml(&text, &format!("{origin} (its scene)"))
    }

    /// A scene from an equation alone, every other field defaulted.
    pub fn from_equation(equation: &str) -> SceneDescription {
        SceneDescription {
            surface: SurfaceSection {
                equation: equation.to_string(),
                ..Default::default()
            },
            ..Default::default()
        }
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// The smallest and largest clip radius: the view's quantities (squared distances, the
/// frustum form's scales) stay within f64's range between them.
pub const MIN_CLIP_RADIUS: f64 = 1e-100;
pub const MAX_CLIP_RADIUS: f64 = 1e100;

/// The farthest the eye may be from the clip centre, in clip radii: beyond it the clip
/// region subtends less than f64's resolution of a direction (1e-16).
pub const MAX_EYE_DISTANCE_IN_RADII: f64 = 1e12;

/// `"{origin}: "`, or nothing for a scene made from an equation alone.
fn prefix(origin: &str) -> String {
    if origin.is_empty() {
        String::new()
    } else {
        format!("{origin}: ")
    }
}

/// Scene files longer than this (8 MiB: the longest equation and room for the rest) are
/// refused.
pub const MAX_SCENE_BYTES: u64 = 8 << 20;

/// The most lines, tables, arrays, keys and array elements a scene's TOML may hold. A scene
/// uses a few dozen; the toml crate keeps a node of 200–300 bytes for each (comment lines
/// included) before the scene's schema is checked, so without this an 8 MiB file of `a={}`
/// lines took 540 MB.
pub const MAX_TOML_NODES: usize = 65_536;

/// Refuses TOML with more than [`MAX_TOML_NODES`] structural tokens (`{`, `[`, `=`, `,`
/// and line ends outside strings and comments), before the toml crate builds its tree: the byte offset
/// and message of the refusal.
fn check_toml_structure(text: &str) -> Result<(), (usize, String)> {
    let bytes = text.as_bytes();
    let mut nodes = 0;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'#' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            quote @ (b'"' | b'\'') => {
                let triple = bytes[i..].starts_with(if quote == b'"' { b"\"\"\"" } else { b"'''" });
                let width = if triple { 3 } else { 1 };
                i += width;
                while i < bytes.len() {
                    if quote == b'"' && bytes[i] == b'\\' {
                        i += 2;
                        continue;
                    }
                    if bytes[i] == quote
                        && bytes[i..].len() >= width
                        && bytes[i..i + width].iter().all(|&b| b == quote)
                    {
                        break;
                    }
                    if !triple && bytes[i] == b'\n' {
                        break;
                    }
                    i += 1;
                }
                i += width;
                continue;
            }
            b'{' | b'[' | b'=' | b',' | b'\n' => {
                nodes += 1;
                if nodes > MAX_TOML_NODES {
                    return Err((
                        i,
                        format!(
                            "more than {MAX_TOML_NODES} lines, tables, arrays, keys and \
                             elements: this is not a surfcast scene"
                        ),
                    ));
                }
            }
            _ => {}
        }
        i += 1;
    }
    Ok(())
}

/// What a PNG's chunks before its image data may hold in memory while its scene is read
/// (the png crate's allocation limit): room for a scene of [`MAX_SCENE_BYTES`] stored
/// uncompressed, and its copies.
pub const PNG_CHUNK_BYTES: usize = 4 * MAX_SCENE_BYTES as usize;

/// The UTF-8 text of `path`, refused if longer than `limit` bytes. At most `limit + 1` bytes
/// are read, so a device or pipe that never ends (`/dev/zero`) is refused too.
///
/// A path that is not a regular file (a FIFO, as from `<(…)`, or a device) is read on a
/// thread of its own, for at most [`NON_FILE_READ_TIMEOUT`]: opening a FIFO that has no
/// writer blocks forever, and then the read fails instead of hanging.
pub fn read_limited(path: &Path, limit: u64) -> std::io::Result<String> {
    let read = move |path: &Path| -> std::io::Result<String> {
        use std::io::Read;
        let mut text = String::new();
        std::fs::File::open(path)?
            .take(limit + 1)
            .read_to_string(&mut text)?;
        if text.len() as u64 > limit {
            return Err(std::io::Error::other(format!(
                "longer than the {limit} bytes allowed"
            )));
        }
        Ok(text)
    };
    if std::fs::metadata(path)?.is_file() {
        return read(path);
    }
    let (send, receive) = std::sync::mpsc::channel();
    let owned = path.to_path_buf();
    std::thread::Builder::new()
        .name("surfcast-read".into())
        .spawn(move || {
            let _ = send.send(read(&owned));
        })?;
    receive
        .recv_timeout(NON_FILE_READ_TIMEOUT)
        .unwrap_or_else(|_| {
            Err(std::io::Error::other(format!(
                "not a regular file, and nothing could be read from it within {} s (a pipe \
                 with no writer?)",
                NON_FILE_READ_TIMEOUT.as_secs()
            )))
        })
}

/// How long [`read_limited`] waits for a path that is not a regular file.
pub const NON_FILE_READ_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Images larger than [`MAX_IMAGE_SIDE`] per side or [`MAX_IMAGE_PIXELS`] are refused.
fn check_image_size(width: u32, height: u32) -> Result<(), String> {
    if width > MAX_IMAGE_SIDE
        || height > MAX_IMAGE_SIDE
        || u64::from(width) * u64::from(height) > MAX_IMAGE_PIXELS
    {
        return Err(format!(
            "image {width}x{height} is too large (at most {MAX_IMAGE_SIDE} per side and {MAX_IMAGE_PIXELS} pixels)"
        ));
    }
    Ok(())
}

impl Scene {
    /// The scene of `equation` with every default (a 512 × 512 image; resize it with
    /// [`Scene::with_size`]).
    pub fn from_equation(equation: &str) -> Result<Scene, SceneError> {
        // Errors read "the equation: unknown name 'q' at 6", not "equation: equation: …".
        Scene::new(SceneDescription::from_equation(equation), "")
    }

    /// The same scene at `width` × `height` pixels (its description says so too), without
    /// parsing the equation again; sizes beyond the limits are refused as [`Scene::new`]
    /// refuses them.
    pub fn with_size(&self, width: u32, height: u32) -> Result<Scene, SceneError> {
        check_image_size(width, height).map_err(|message| SceneError::Invalid {
            origin: self.origin.clone(),
            message,
        })?;
        let mut scene = self.clone();
        scene.width = width;
        scene.height = height;
        scene.description.image.width = Some(width);
        scene.description.image.height = Some(height);
        Ok(scene)
    }

    /// The same scene with `finder` named (its description says so too): the GPU kernels,
    /// which run their fastest exact search for a scene that names none, then run `finder`.
    pub fn with_finder(&self, finder: RootFinder) -> Scene {
        let mut scene = self.clone();
        scene.render.finder = finder;
        scene.description.render.root_finder = Some(finder);
        scene
    }

    /// The same scene with these root-finder dials, all of them named in its description too
    /// (so its finder runs as named on the GPU, as with [`Scene::with_finder`]).
    pub fn with_root_settings(&self, settings: RootSettings) -> Scene {
        let mut scene = self.with_finder(settings.finder);
        scene.render = settings;
        let named = &mut scene.description.render;
        named.tolerance = Some(settings.tolerance);
        named.max_iterations = Some(settings.max_iterations);
        named.marching_steps = Some(settings.marching_steps);
        scene
    }

    /// Validates a description: parses the equation, applies the defaults, checks the view.
    pub fn new(description: SceneDescription, origin: &str) -> Result<Scene, SceneError> {
        let invalid = |message: String| SceneError::Invalid {
            origin: origin.to_string(),
            message,
        };
        let d = &description;
        let params: std::collections::HashMap<String, f64> = d
            .surface
            .parameters
            .iter()
            .map(|(k, v)| (k.clone(), *v))
            .collect();
        for name in params.keys() {
            if crate::parse::is_reserved(name) {
                return Err(invalid(format!("parameter name '{name}' is reserved")));
            }
        }
        let (clip, clip_shape) = clip_region(&d.clip).map_err(invalid)?;
        // The view is computed in f64 (and f32 on the GPU) relative to the clip region:
        // sizes and places beyond these make every derived quantity underflow or overflow,
        // and the errors would name fields the user never set.
        if clip.radius > 0.0
            && clip.radius.is_finite()
            && !(MIN_CLIP_RADIUS..=MAX_CLIP_RADIUS).contains(&clip.radius)
        {
            return Err(invalid(format!(
                "clip.radius = {:e}: it must lie in [{MIN_CLIP_RADIUS:e}, {MAX_CLIP_RADIUS:e}]",
                clip.radius
            )));
        }
        // f is expanded about the bounding sphere's centre, where it is drawn.
        let polynomial = parse_equation_about(&d.surface.equation, &params, clip.center.to_array())
            .map_err(|source| {
                if clip.center != Vec3::ZERO && source.message.contains("overflows") {
                    invalid(format!(
                        "clip.center = {:?}: the equation expanded about the clip centre \
                         overflows f64 ({source}); move the surface nearer the origin",
                        clip.center.to_array()
                    ))
                } else {
                    SceneError::Equation {
                        origin: origin.to_string(),
                        source,
                    }
                }
            })?
            .normalized()
            .0;
        let target = d.camera.target.map_or(clip.center, Vec3::from_array);
        let eye = d.camera.eye.map_or_else(
            || target + Vec3::new(0.0, 0.0, 3.0 * clip.radius),
            Vec3::from_array,
        );
        // A length that overflows (an eye at 1e300) is infinite, so beyond too.
        if clip.radius > 0.0
            && (eye - clip.center).length() > MAX_EYE_DISTANCE_IN_RADII * clip.radius
        {
            return Err(invalid(format!(
                "camera.eye = {:?} is more than {MAX_EYE_DISTANCE_IN_RADII:e} clip radii from \
                 the clip centre: the clip region would be smaller than f64 can resolve",
                eye.to_array()
            )));
        }
        let fov_y_deg = d.camera.fov_y_deg.unwrap_or_else(|| {
            let dist = (clip.center - eye).length();
            if dist > clip.radius * 1.05 {
                (2.0 * (clip.radius / dist).asin() / 0.9)
                    .to_degrees()
                    .min(120.0)
            } else {
                60.0
            }
        });
        let camera = Camera {
            eye,
            target,
            up: Vec3::from_array(d.camera.up.unwrap_or([0.0, 1.0, 0.0])),
            fov_y_deg,
        };
        let width = d.image.width.unwrap_or(512);
        let height = d.image.height.unwrap_or(512);
        check_image_size(width, height).map_err(invalid)?;
        let background = d.image.background.unwrap_or([1.0; 3]);
        check_color("image.background", background).map_err(invalid)?;
        if let Some(top) = d.image.background_top {
            check_color("image.background_top", top).map_err(invalid)?;
        }

        let defaults = RootSettings::default();
        let render = RootSettings {
            finder: d.render.root_finder.unwrap_or(defaults.finder),
            tolerance: d.render.tolerance.unwrap_or(defaults.tolerance),
            max_iterations: d.render.max_iterations.unwrap_or(defaults.max_iterations),
            marching_steps: d.render.marching_steps.unwrap_or(defaults.marching_steps),
        };
        if !(1..=MAX_MARCHING_STEPS).contains(&render.marching_steps) {
            return Err(invalid(format!(
                "render.marching_steps = {}: it must lie in 1..={MAX_MARCHING_STEPS}",
                render.marching_steps
            )));
        }
        if !(render.tolerance > 0.0 && render.tolerance < 1.0) {
            return Err(invalid(format!(
                "render.tolerance = {}: it must lie in (0, 1)",
                render.tolerance
            )));
        }
        if !(1..=MAX_ITERATION_CAP).contains(&render.max_iterations) {
            return Err(invalid(format!(
                "render.max_iterations = {}: it must lie in 1..={MAX_ITERATION_CAP}",
                render.max_iterations
            )));
        }
        let front = d
            .materials
            .front
            .unwrap_or_default()
            .apply(Material::DEFAULT_FRONT);
        let back = d
            .materials
            .back
            .unwrap_or_default()
            .apply(Material::DEFAULT_BACK);
        for (side, m) in [("front", &front), ("back", &back)] {
            check_color(&format!("materials.{side}.color"), m.color).map_err(invalid)?;
            if !(0.0..=1.0).contains(&m.alpha) {
                return Err(invalid(format!(
                    "materials.{side}.alpha = {}: it must lie in [0, 1]",
                    m.alpha
                )));
            }
            for (what, x) in [
                ("ambient", m.ambient),
                ("diffuse", m.diffuse),
                ("specular", m.specular),
                ("shininess", m.shininess),
            ] {
                if !(x >= 0.0 && x.is_finite()) {
                    return Err(invalid(format!(
                        "materials.{side}.{what} = {x}: it must be a non-negative number"
                    )));
                }
            }
        }
        let lights = if d.lights.is_empty() {
            Light::defaults()
        } else {
            d.lights.clone()
        };
        if lights.len() > MAX_LIGHTS {
            return Err(invalid(format!(
                "{} lights: at most {MAX_LIGHTS} are supported",
                lights.len()
            )));
        }
        for (i, l) in lights.iter().enumerate() {
            check_color(&format!("lights[{i}].color"), l.color).map_err(invalid)?;
            match (l.direction, l.position) {
                (Some(_), Some(_)) => {
                    return Err(invalid(format!(
                        "lights[{i}]: give direction (a directional light) or position (a point light), not both"
                    )));
                }
                (None, None) => {
                    return Err(invalid(format!(
                        "lights[{i}]: give direction (a directional light) or position (a point light)"
                    )));
                }
                (Some(dir), None) if Vec3::from_array(dir).try_normalize().is_none() => {
                    return Err(invalid(format!(
                        "lights[{i}].direction = {dir:?}: it must be non-zero and finite"
                    )));
                }
                (None, Some(p)) if !Vec3::from_array(p).is_finite() => {
                    return Err(invalid(format!(
                        "lights[{i}].position = {p:?}: it must be finite"
                    )));
                }
                _ => {}
            }
            if !(l.intensity >= 0.0 && l.intensity.is_finite()) {
                return Err(invalid(format!(
                    "lights[{i}].intensity = {}: it must be a non-negative number",
                    l.intensity
                )));
            }
        }
        let effects = d.effects.apply(Effects::default());
        check_color("effects.singular_color", effects.singular_color).map_err(invalid)?;
        if !(effects.singular_epsilon > 0.0 && effects.singular_epsilon.is_finite()) {
            return Err(invalid(format!(
                "effects.singular_epsilon = {}: it must be a positive number",
                effects.singular_epsilon
            )));
        }
        if let Some(c) = effects.fog_color {
            check_color("effects.fog_color", c).map_err(invalid)?;
        }
        if !(0.0..=1.0).contains(&effects.fog_density) {
            return Err(invalid(format!(
                "effects.fog_density = {}: it must lie in [0, 1]",
                effects.fog_density
            )));
        }
        if !(-1.0..=1.0).contains(&effects.crease_cos) {
            return Err(invalid(format!(
                "effects.crease_cos = {}: it must lie in [-1, 1]",
                effects.crease_cos
            )));
        }
        if !(1..=MAX_LAYERS).contains(&effects.layers) {
            return Err(invalid(format!(
                "effects.layers = {}: it must lie in 1..={MAX_LAYERS}",
                effects.layers
            )));
        }
        let scene = Scene {
            origin: origin.to_string(),
            clip_shape,
            background_top: d.image.background_top,
            gpu_precision: d.render.gpu_precision.unwrap_or_default(),
            view_mode: d.image.mode.unwrap_or_default(),
            effects,
            polynomial,
            camera,
            clip,
            width,
            height,
            background,
            render,
            front,
            back,
            lights,
            description,
        };
        scene.frustum().map_err(|source| SceneError::View {
            origin: origin.to_string(),
            source,
        })?;
        Ok(scene)
    }

    /// Loads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let d = SceneDescription::from_file(path)?;
        Scene::new(d, &path.display().to_string())
    }

    /// The view's frustum. [`Scene::new`] has checked it, so this fails only if the public
    /// fields were changed since.
    ///
    /// Its coordinates are world coordinates less the bounding sphere's centre c (its
    /// `world_origin`), the frame [`Scene::polynomial`] is expanded in; depth, normals and
    /// the picture do not depend on the frame.
    pub fn frustum(&self) -> Result<Frustum, ViewError> {
        let c = self.clip.center;
        let camera = Camera {
            eye: self.camera.eye - c,
            target: self.camera.target - c,
            ..self.camera
        };
        let clip = ClipSphere {
            center: Vec3::ZERO,
            ..self.clip
        };
        let mut frustum = Frustum::new(&camera, &clip, self.width, self.height)?;
        frustum.shape = match self.clip_shape {
            ClipShape::Box { min, max } => ClipShape::Box {
                min: min - c,
                max: max - c,
            },
            other => other,
        };
        frustum.world_origin = c;
        Ok(frustum)
    }

    /// The background of image row `row` in 8 bits, as the image stores it.
    pub fn background_rgba8(&self, row: u32) -> [u8; 4] {
        crate::shade::to_rgba8(self.background_at(row))
    }

    /// The sRGB background of image row `row`: the solid colour, or the vertical gradient
    /// from `background_top` (row 0) to `background` (the last row) in linear light.
    pub fn background_at(&self, row: u32) -> [f64; 3] {
        let Some(top) = self.background_top else {
            return self.background;
        };
        let t = f64::from(row) / f64::from(self.height.max(2) - 1);
        let (a, b) = (srgb_to_linear(top), srgb_to_linear(self.background));
        linear_to_srgb([0, 1, 2].map(|k| (1.0 - t) * a[k] + t * b[k]))
    }

    /// The surface's degree.
    pub fn degree(&self) -> u32 {
        self.polynomial.degree()
    }
}

/// The bounding sphere and clip shape of a `[clip]` section; keys that do not belong to its
/// kind are errors that name them.
fn clip_region(c: &ClipSection) -> Result<(ClipSphere, ClipShape), String> {
    let kind = c.kind.unwrap_or_default();
    let unused =
        |key: &str, kind: &str| Err(format!("clip.{key} is not used with kind = \"{kind}\""));
    let sphere = || ClipSphere {
        center: Vec3::from_array(c.center.unwrap_or([0.0; 3])),
        radius: c.radius.unwrap_or(2.0),
    };
    match kind {
        ClipKind::Sphere | ClipKind::None => {
            let name = if kind == ClipKind::Sphere {
                "sphere"
            } else {
                "none"
            };
            if c.min.is_some() {
                return unused("min", name);
            }
            if c.max.is_some() {
                return unused("max", name);
            }
            let shape = if kind == ClipKind::Sphere {
                ClipShape::Sphere
            } else {
                ClipShape::None
            };
            Ok((sphere(), shape))
        }
        ClipKind::Box => {
            if c.center.is_some() {
                return unused("center", "box");
            }
            if c.radius.is_some() {
                return unused("radius", "box");
            }
            let (Some(min), Some(max)) = (c.min, c.max) else {
                return Err(
                    "clip kind = \"box\" needs min and max (--clip-min, --clip-max)".into(),
                );
            };
            let (min, max) = (Vec3::from_array(min), Vec3::from_array(max));
            if !(min.is_finite()
                && max.is_finite()
                && min.x < max.x
                && min.y < max.y
                && min.z < max.z)
            {
                return Err(format!(
                    "clip.min = {:?}, clip.max = {:?}: min must be below max in every coordinate",
                    min.to_array(),
                    max.to_array()
                ));
            }
            let bounds = ClipSphere {
                center: (min + max) * 0.5,
                radius: (max - min).length() * 0.5,
            };
            Ok((bounds, ClipShape::Box { min, max }))
        }
    }
}

fn check_color(what: &str, c: [f64; 3]) -> Result<(), String> {
    if c.iter().all(|x| (0.0..=1.0).contains(x)) {
        Ok(())
    } else {
        Err(format!(
            "{what} = {c:?}: colour channels must lie in [0, 1]"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_name_the_key_and_file() {
        let text = "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[camera]\nfov = 40\n";
        let e = SceneDescription::from_toml(text, "s.toml").expect_err("unknown key");
        let msg = e.to_string();
        assert!(msg.starts_with("s.toml:4:1: unknown field `fov`"), "{msg}");
        assert!(!msg.contains('\n'));
        let e = SceneDescription::from_toml("[surfac]\nequation=\"x\"", "t.toml").expect_err("x");
        assert!(e.to_string().contains("unknown field `surfac`"), "{e}");
    }

    #[test]
    fn defaults_frame_the_clip_sphere() {
        let s = Scene::new(SceneDescription::from_equation("x^2+y^2+z^2-1"), "test").expect("ok");
        assert_eq!((s.width, s.height), (512, 512));
        assert_eq!(s.clip.radius, 2.0);
        let f = s.frustum().expect("valid");
        // The clip sphere subtends 90% of the vertical field of view.
        let half = (s.clip.radius / 6.0).asin();
        assert!((f.ty.atan() * 0.9 - half).abs() < 1e-12);
        assert_eq!(s.lights.len(), 2);
    }

    #[test]
    fn invalid_fields_are_reported() {
        let bad = |toml_text: &str| {
            let d = SceneDescription::from_toml(toml_text, "b.toml").expect("toml parses");
            Scene::new(d, "b.toml").expect_err("invalid").to_string()
        };
        assert_eq!(
            bad("[surface]\nequation = \"x^2 + q\""),
            "b.toml: equation: unknown name 'q' at 6"
        );
        assert!(bad("[surface]\nequation = \"x\"\n[image]\nwidth = 100000").contains("too large"));
        assert!(bad("[surface]\nequation = \"x\"\n[render]\ntolerance = 0").contains("tolerance"));
        assert!(bad("[surface]\nequation = \"x\"\n[clip]\nradius = -1").contains("clip radius"));
        assert!(
            bad("[surface]\nequation = \"x\"\n[material.front]\ncolor = [2, 0, 0]")
                .contains("colour")
        );
        assert!(bad("[surface]\nequation = \"a*x\"\nparameters = { x = 1 }").contains("reserved"));
    }

    #[test]
    fn contradictory_keys_are_errors_naming_them() {
        let bad = |toml_text: &str| {
            let d = SceneDescription::from_toml(toml_text, "c.toml")?;
            Scene::new(d, "c.toml").map(|_| ())
        };
        let eq = "[surface]\nequation = \"x^2+y^2+z^2-1\"\n";
        let msg = |extra: &str| {
            bad(&format!("{eq}{extra}"))
                .expect_err("contradictory")
                .to_string()
        };
        assert_eq!(
            msg("[[lights]]\ndirection = [0, 0, 1]\nposition = [1, 2, 3]\n"),
            "c.toml: lights[0]: give direction (a directional light) or position (a point light), not both"
        );
        assert!(msg("[[lights]]\ncolor = [1, 1, 1]\n").contains("lights[0]: give direction"));
        assert_eq!(
            msg("[clip]\nkind = \"box\"\nradius = 2\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"),
            "c.toml: clip.radius is not used with kind = \"box\""
        );
        assert!(
            msg("[clip]\nmin = [0, 0, 0]\n")
                .contains("clip.min is not used with kind = \"sphere\"")
        );
        assert!(msg("[clip]\nkind = \"box\"\nmin = [0, 0, 0]\n").contains("needs min and max"));
        assert!(
            msg("[clip]\nkind = \"box\"\nmin = [0, 0, 0]\nmax = [1, -1, 1]\n")
                .contains("below max")
        );
        assert!(msg("[clip]\nkind = \"cube\"\n").contains("unknown variant `cube`"));
        // The singular and plural section names are one key: both at once is a duplicate.
        assert!(
            msg("[material.front]\ncolor = [1, 0, 0]\n[materials.back]\ncolor = [0, 0, 1]\n")
                .contains("duplicate field `materials`")
        );
        assert!(msg("[materials.front]\nalpha = 1.5\n").contains("materials.front.alpha = 1.5"));
        assert!(msg("[effects]\nlayers = 0\n").contains("effects.layers = 0"));
        assert!(
            msg("[[lights]]\nposition = [1, 2, 3]\nshadow = true\n")
                .contains("unknown field `shadow`")
        );
        // Both spellings of the sections work.
        for text in [
            "[material.front]\ncolor = [1, 0, 0]\n[[light]]\ndirection = [0, 0, 1]\n",
            "[materials.front]\ncolor = [1, 0, 0]\n[[lights]]\nposition = [0, 0, 5]\nshadows = true\n",
        ] {
            bad(&format!("{eq}{text}")).expect("valid");
        }
    }

    /// docs/scene-format.md documents every key: a description with every field set is
    /// serialised, and each of its keys must appear in the reference as `key`.
    #[test]
    fn the_reference_names_every_key() {
        let reference = include_str!("../../../../docs/scene-format.md");
        let patch = MaterialPatch {
            color: Some([0.5; 3]),
            ambient: Some(0.1),
            diffuse: Some(0.1),
            specular: Some(0.1),
            shininess: Some(1.0),
            alpha: Some(0.5),
        };
        let mut light = Light::directional([0.0, 0.0, 1.0], 1.0);
        light.position = Some([1.0; 3]);
        let d = SceneDescription {
            surface: SurfaceSection {
                equation: "x".into(),
                parameters: [("a".to_string(), 1.0)].into(),
                name: Some("n".into()),
                title: Some("t".into()),
                note: Some("n".into()),
            },
            camera: CameraSection {
                eye: Some([1.0; 3]),
                target: Some([0.0; 3]),
                up: Some([0.0, 1.0, 0.0]),
                fov_y_deg: Some(40.0),
            },
            clip: ClipSection {
                kind: Some(ClipKind::Box),
                center: Some([0.0; 3]),
                radius: Some(1.0),
                min: Some([0.0; 3]),
                max: Some([1.0; 3]),
            },
            image: ImageSection {
                width: Some(2),
                height: Some(2),
                background: Some([1.0; 3]),
                background_top: Some([1.0; 3]),
                mode: Some(ViewMode::Depth),
            },
            render: RenderSection {
                root_finder: Some(RootFinder::KnotInsertion),
                tolerance: Some(1e-9),
                max_iterations: Some(1),
                marching_steps: Some(64),
                gpu_precision: Some(GpuPrecision::F32),
            },
            materials: MaterialSection {
                front: Some(patch),
                back: Some(patch),
            },
            lights: vec![light],
            effects: EffectsSection {
                singularities: Some(true),
                singular_epsilon: Some(1.0),
                singular_color: Some([1.0; 3]),
                antialias: Some(true),
                crease_cos: Some(0.5),
                fog: Some(true),
                fog_color: Some([1.0; 3]),
                fog_density: Some(0.5),
                transparency: Some(true),
                layers: Some(8),
            },
        };
        let value: toml::Table = toml::from_str(&d.to_toml()).expect("serialised scene parses");
        let mut missing = Vec::new();
        for (section, body) in &value {
            let heading = match body {
                toml::Value::Array(_) => format!("[[{section}]]"),
                _ => format!("[{section}]"),
            };
            let tables: Vec<(String, &toml::Table)> = match body {
                toml::Value::Table(t) if section == "materials" => t
                    .iter()
                    .filter_map(|(side, v)| Some((format!("[{section}.{side}]"), v.as_table()?)))
                    .collect(),
                toml::Value::Table(t) => vec![(heading, t)],
                toml::Value::Array(a) => a
                    .iter()
                    .filter_map(|v| Some((heading.clone(), v.as_table()?)))
                    .collect(),
                _ => vec![],
            };
            for (heading, table) in tables {
                if !reference.contains(&format!("`{heading}`"))
                    && !reference.contains(&format!("## `{heading}`"))
                {
                    missing.push(heading.clone());
                }
                for key in table.keys().filter(|k| *k != "a") {
                    if !reference.contains(&format!("`{key}`")) {
                        missing.push(format!("{heading} {key}"));
                    }
                }
            }
        }
        assert!(missing.is_empty(), "docs/scene-format.md lacks {missing:?}");
    }

    #[test]
    fn description_round_trips_through_toml() {
        let mut d = SceneDescription::from_equation("x^2 - a*y");
        d.surface.parameters.insert("a".into(), 0.5);
        d.camera.eye = Some([1.0, 2.0, 3.0]);
        d.render.root_finder = Some(RootFinder::BezierSubdivision);
        let back = SceneDescription::from_toml(&d.to_toml(), "x").expect("round trip");
        assert_eq!(back, d);
    }
}

//! A rendered frame: the RGBA8 image and the per-pixel AOV buffers (DESIGN §2.5), with the
//! per-stage timings and root-finder statistics, and its PNG and EXR writers.

pub use crate::output::OutputError;
pub use crate::scene::{SCENE_KEYWORD, ViewMode};
use std::path::{Path, PathBuf};

use crate::output::{StagedFile, write_atomically};

/// The PNG writers' compression: the png crate's `Fast` (fdeflate with the Up filter),
/// chosen by the `cpu_frame` benchmark (`png_write`): see the README for time and size.
pub const PNG_COMPRESSION: png::Compression = png::Compression::Fast;

/// Per-pixel flag bits.

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PixelFlags(pub u8);

impl PixelFlags {
    pub const HIT: u8 = 1;
    /// The hit is on the back side (the normal was turned to face the eye).
    pub const BACK: u8 = 2;
    pub const SINGULAR: u8 = 4;
    pub const EDGE: u8 = 8;
    /// At least one shadow-casting light is blocked at the hit.
    pub const SHADOWED: u8 = 16;

    pub fn hit(self) -> bool {
        self.0 & Self::HIT != 0
    }

    pub fn back(self) -> bool {
        self.0 & Self::BACK != 0
    }

    pub fn has(self, bit: u8) -> bool {
        self.0 & bit != 0
    }
}

/// The view-mode pass's twin: the colour of pixel `i` of `frame` in `mode` (not for
/// [`ViewMode::Shaded`], which keeps the image). Misses are black.
pub fn view_mode_color(
    frame: &Frame,
    i: usize,
    mode: ViewMode,
    (z_near, z_far): (f64, f64),
    cap: u32,
) -> [u8; 4] {
    let f = frame.flags[i];
    let q = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    let shown = f.hit()
        || f.has(PixelFlags::SINGULAR)
        || (mode == ViewMode::Iterations && frame.iterations[i] > 0);
    if !shown {
        return [0, 0, 0, 255];
    }
    match mode {
        ViewMode::Shaded => [
            frame.rgba[4 * i],
            frame.rgba[4 * i + 1],
            frame.rgba[4 * i + 2],
            255,
        ],
        ViewMode::Depth => {
            let t = 1.0 - (f64::from(frame.depth[i]) - z_near) / (z_far - z_near);
            [q(t), q(t), q(t), 255]
        }
        ViewMode::Normals => {
            let n = frame.normal[i].map(|x| 0.5 * (f64::from(x) + 1.0));
            [q(n[0]), q(n[1]), q(n[2]), 255]
        }
        ViewMode::Iterations => {
            let t = f64::from(frame.iterations[i] + 1).log2() / f64::from(cap + 1).log2();
            let c = heat_color(t);
            [c[0], c[1], c[2], 255]
        }
        ViewMode::Flags => {
            let mut c = if f.has(PixelFlags::SINGULAR) {
                [230.0, 40.0, 160.0]
            } else if f.has(PixelFlags::EDGE) {
                [240.0, 210.0, 40.0]
            } else if f.back() {
                [70.0, 110.0, 220.0]
            } else {
                [200.0, 200.0, 200.0]
            };
            if f.has(PixelFlags::SHADOWED) {
                c = c.map(|x| x * 0.5);
            }
            [c[0] as u8, c[1] as u8, c[2] as u8, 255]
        }
    }
}

/// Replaces the image of `frame` by its `mode` view (the CPU twin of `view_mode.wgsl`).
pub fn apply_view_mode(frame: &mut Frame, mode: ViewMode, depth_range: (f64, f64), cap: u32) {
    if mode == ViewMode::Shaded {
        return;
    }
    for i in 0..frame.pixel_count() {
        let c = view_mode_color(frame, i, mode, depth_range, cap);
        frame.rgba[4 * i..4 * i + 4].copy_from_slice(&c);
    }
}

/// How long one stage took.
#[derive(Clone, Debug, PartialEq)]
pub struct StageTiming {
    pub stage: &'static str,
    pub seconds: f64,
}

/// Root-finder statistics over the rays that were searched (those inside the clip sphere).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct IterationStats {
    pub rays_searched: u64,
    pub hits: u64,
    /// Searches stopped by the iteration cap.
    pub not_converged: u64,
    pub total_iterations: u64,
    pub max_iterations: u32,
}

impl IterationStats {
    /// Counts one searched ray (the twin of `iteration_stats.wgsl`).
    pub fn add(&mut self, iterations: u32, hit: bool, converged: bool) {
        self.rays_searched += 1;
        self.hits += u64::from(hit);
        self.not_converged += u64::from(!converged);
        self.total_iterations += u64::from(iterations);
        self.max_iterations = self.max_iterations.max(iterations);
    }

    pub fn mean(&self) -> f64 {
        if self.rays_searched == 0 {
            0.0
        } else {
            self.total_iterations as f64 / self.rays_searched as f64
        }
    }

    pub fn merge(&mut self, o: &IterationStats) {
        self.rays_searched += o.rays_searched;
        self.hits += o.hits;
        self.not_converged += o.not_converged;
        self.total_iterations += o.total_iterations;
        self.max_iterations = self.max_iterations.max(o.max_iterations);
    }
}

/// A rendered image with its AOVs, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// sRGB, 4 bytes per pixel.
    pub rgba: Vec<u8>,
    /// Forward depth z of the first hit (DESIGN §2.2), +inf where nothing is hit.
    pub depth: Vec<f32>,
    /// Unit world-space normal ∇f/‖∇f‖ turned to face the eye; zero where nothing is hit.
    pub normal: Vec<[f32; 3]>,
    /// Root-finder steps per pixel (0 for rays outside the clip sphere).
    pub iterations: Vec<u32>,
    pub flags: Vec<PixelFlags>,
    pub timings: Vec<StageTiming>,
    pub stats: IterationStats,
    /// Pixels the antialiasing pass worked on (0 when it did not run).
    pub edge_pixels: u64,
    /// Set when the renderer found f32 insufficient for this view and rendered it another
    /// way (see `surfcast_core::accuracy::f32_risk`).
    pub remedy: Option<Remedy>,
}

/// What a renderer did about a view that f32 cannot resolve.
#[derive(Clone, Debug, PartialEq)]
pub struct Remedy {
    /// Sampled rays whose f32 result the estimate calls ambiguous, of those sampled.
    pub ambiguous_rays: usize,
    pub sampled_rays: usize,
    /// What was done instead, e.g. "roots in f64 on the CPU".
    pub action: &'static str,
}

impl Frame {
    /// A frame of `width` × `height` background pixels.
    pub fn new(width: u32, height: u32, background: [u8; 4]) -> Frame {
        let n = width as usize * height as usize;
        Frame {
            width,
            height,
            rgba: background.repeat(n),
            depth: vec![f32::INFINITY; n],
            normal: vec![[0.0; 3]; n],
            iterations: vec![0; n],
            flags: vec![PixelFlags::default(); n],
            timings: Vec::new(),
            stats: IterationStats::default(),
            edge_pixels: 0,
            remedy: None,
        }
    }

    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    pub fn index(&self, column: u32, row: u32) -> usize {
        row as usize * self.width as usize + column as usize
    }

    /// Fraction of pixels that hit the surface.
    pub fn hit_fraction(&self) -> f64 {
        self.flags.iter().filter(|f| f.hit()).count() as f64 / self.pixel_count() as f64
    }

    /// Writes the RGBA8 image as a PNG, completely or not at all.
    pub fn write_png(&self, path: &Path) -> Result<(), OutputError> {
        self.write_png_with_text(path, &[])
    }

    /// Writes the RGBA8 image as a PNG that carries `scene` (TOML, under [`SCENE_KEYWORD`]:
    /// `surfcast render picture.png` renders it again), with surfcast as its `Software`, the
    /// scene's title as `Title` and its equation as `Description`.
    pub fn write_png_with_scene(
        &self,
        path: &Path,
        scene: &crate::scene::SceneDescription,
    ) -> Result<(), OutputError> {
        let mut staged = StagedFile::create(path)?;
        self.write_png_with_scene_to(&mut staged, scene)?;
        staged.commit()
    }

    /// [`Frame::write_png_with_scene`] into a staged output, committed by the caller (with
    /// the run's other outputs: [`crate::output::commit_all`]).
    pub fn write_png_with_scene_to(
        &self,
        staged: &mut StagedFile,
        scene: &crate::scene::SceneDescription,
    ) -> Result<(), OutputError> {
        let software = format!("surfcast {}", env!("CARGO_PKG_VERSION"));
        let toml = scene.to_toml();
        let mut text = vec![
            ("Software", software.as_str()),
            (SCENE_KEYWORD, toml.as_str()),
            ("Description", scene.surface.equation.as_str()),
        ];
        if let Some(title) = &scene.surface.title {
            text.push(("Title", title.as_str()));
        }
        staged.write(|file| self.encode_png(file, &text, PNG_COMPRESSION))
    }

    /// Writes the RGBA8 image as a PNG with `text` as (keyword, UTF-8 text) chunks (`iTXt`,
    /// before the image data, so readers find them without decoding it), completely or not
    /// at all. surfcast stores its scene under [`SCENE_KEYWORD`] and names itself in
    /// `Software`, as the PNG specification's keywords suggest.
    pub fn write_png_with_text(
        &self,
        path: &Path,
        text: &[(&str, &str)],
    ) -> Result<(), OutputError> {
        write_atomically(path, |file| self.encode_png(file, text, PNG_COMPRESSION))
    }

    /// Encodes the RGBA8 image as a PNG into `out` with `compression` (the writers use
    /// [`PNG_COMPRESSION`]; the `cpu_frame` benchmark compares the others).
    pub fn encode_png(
        &self,
        out: &mut impl std::io::Write,
        text: &[(&str, &str)],
        compression: png::Compression,
    ) -> Result<(), String> {
        {
            let mut encoder = rgba8_encoder(out, self.width, self.height);
            encoder.set_compression(compression);
            for (keyword, value) in text {
                encoder
                    .add_itxt_chunk((*keyword).to_string(), (*value).to_string())
                    .map_err(|e| e.to_string())?;
            }
            let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
            writer
                .write_image_data(&self.rgba)
                .map_err(|e| e.to_string())?;
            writer.finish().map_err(|e| e.to_string())
        }
    }

    /// Writes the AOVs as f32 channels of an EXR: `Z`, `N.x`, `N.y`, `N.z`, `iterations`, and
    /// 0/1 flag channels `hit`, `back`, `singular`, `edge`. Completely or not at all.
    pub fn write_exr(&self, path: &Path) -> Result<(), OutputError> {
        let mut staged = StagedFile::create(path)?;
        self.write_exr_to(&mut staged)?;
        staged.commit()
    }

    /// [`Frame::write_exr`] into a staged output, committed by the caller.
    pub fn write_exr_to(&self, staged: &mut StagedFile) -> Result<(), OutputError> {
        use exr::prelude::*;
        let size = (self.width as usize, self.height as usize);
        let flag = |bit: u8| -> Vec<f32> {
            self.flags
                .iter()
                .map(|f| if f.has(bit) { 1.0 } else { 0.0 })
                .collect()
        };
        let normal = |c: usize| -> Vec<f32> { self.normal.iter().map(|n| n[c]).collect() };
        let channel = |name: &str, data: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(data));
        let channels = AnyChannels::sort(SmallVec::from_vec(vec![
            channel("Z", self.depth.clone()),
            channel("N.x", normal(0)),
            channel("N.y", normal(1)),
            channel("N.z", normal(2)),
            channel(
                "iterations",
                self.iterations.iter().map(|&i| i as f32).collect(),
            ),
            channel("hit", flag(PixelFlags::HIT)),
            channel("back", flag(PixelFlags::BACK)),
            channel("singular", flag(PixelFlags::SINGULAR)),
            channel("edge", flag(PixelFlags::EDGE)),
        ]));
        let layer = Layer::new(
            size,
            LayerAttributes::named("surfcast"),
            Encoding::SMALL_LOSSLESS,
            channels,
        );
        let image = Image::from_layer(layer);
        staged.write(|file| image.write().to_buffered(file).map_err(|e| e.to_string()))
    }
}

/// A PNG encoder for sRGB RGBA8 images of `width` × `height` into `out`.
fn rgba8_encoder<W: std::io::Write>(out: W, width: u32, height: u32) -> png::Encoder<'static, W> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    encoder
}

/// An animated PNG (APNG) written frame by frame into a stream, so that no frame is held
/// after it is written; it plays at `fps` and loops. Viewers without APNG support show the
/// first frame.
#[allow(missing_debug_implementations)]
pub struct ApngWriter<'a> {
    writer: png::Writer<&'a mut std::io::BufWriter<std::fs::File>>,
    path: PathBuf,
}

impl<'a> ApngWriter<'a> {
    /// Starts an APNG of `frames` RGBA8 images of `width` × `height` in `out` (the stream of
    /// the staged output `path`).
    pub fn new(
        out: &'a mut std::io::BufWriter<std::fs::File>,
        path: &Path,
        width: u32,
        height: u32,
        frames: u32,
        fps: u16,
    ) -> Result<ApngWriter<'a>, OutputError> {
        let encode = |e: png::EncodingError| OutputError::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut encoder = rgba8_encoder(out, width, height);
        encoder.set_compression(PNG_COMPRESSION);
        encoder.set_animated(frames, 0).map_err(encode)?;
        encoder.set_frame_delay(1, fps.max(1)).map_err(encode)?;
        Ok(ApngWriter {
            writer: encoder.write_header().map_err(encode)?,
            path: path.to_path_buf(),
        })
    }

    /// Appends the next frame.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), OutputError> {
        self.writer
            .write_image_data(rgba)
            .map_err(|e| OutputError::Encode {
                path: self.path.clone(),
                message: e.to_string(),
            })
    }

    /// Ends the stream (every frame announced must have been pushed).
    pub fn finish(self) -> Result<(), OutputError> {
        let path = self.path;
        self.writer.finish().map_err(|e| OutputError::Encode {
            path,
            message: e.to_string(),
        })
    }
}

/// Writes `bytes` to `path` through a temporary file beside it (as `write_atomically`):
/// the file is complete or untouched.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    use std::io::Write as _;
    write_atomically(path, |out| out.write_all(bytes).map_err(|e| e.to_string()))
}

/// A colour map for t in [0, 1]: dark blue → cyan → yellow → white, readable on screen.
pub fn heat_color(t: f64) -> [u8; 4] {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        [20.0, 20.0, 80.0],
        [30.0, 150.0, 200.0],
        [250.0, 220.0, 60.0],
        [255.0, 255.0, 255.0],
    ];
    let x = t * 3.0;
    let k = (x.floor() as usize).min(2);
    let f = x - k as f64;
    let c = [0, 1, 2].map(|j| (stops[k][j] * (1.0 - f) + stops[k + 1][j] * f).round() as u8);
    [c[0], c[1], c[2], 255]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_and_exr_round_trip() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut f = Frame::new(3, 2, [10, 20, 30, 255]);
        let i = f.index(1, 0);
        f.depth[i] = 4.5;
        f.normal[i] = [0.0, 0.6, 0.8];
        f.iterations[i] = 7;
        f.flags[i] = PixelFlags(PixelFlags::HIT | PixelFlags::BACK);
        f.rgba[4 * i] = 200;
        let png = dir.path().join("a.png");
        let exr = dir.path().join("a.exr");
        f.write_png(&png).expect("png");
        f.write_exr(&exr).expect("exr");
        let img = image::open(&png).expect("read png").to_rgba8();
        assert_eq!(img.get_pixel(1, 0).0, [200, 20, 30, 255]);
        assert_eq!(img.get_pixel(0, 1).0, [10, 20, 30, 255]);
        let read = exr::prelude::read_all_flat_layers_from_file(&exr).expect("read exr");
        let layer = &read.layer_data[0];
        let get = |name: &str| -> Vec<f32> {
            let ch = layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap_or_else(|| panic!("channel {name}"));
            ch.sample_data.values_as_f32().collect()
        };
        assert_eq!(get("Z")[1], 4.5);
        assert_eq!(get("Z")[0], f32::INFINITY);
        assert_eq!(get("N.z")[1], 0.8);
        assert_eq!(get("iterations")[1], 7.0);
        assert_eq!(get("hit")[1], 1.0);
        assert_eq!(get("back")[1], 1.0);
        assert_eq!(get("singular")[1], 0.0);
        // No temporary files are left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn a_write_that_fails_halfway_keeps_the_old_file() {
        let dir = tempfile::tempdir().expect("tempdir");
        let target = dir.path().join("scene.toml");
        std::fs::write(&target, "old").expect("write");
        let e = write_atomically(&target, |out| {
            use std::io::Write as _;
            out.write_all(b"half a new fi").map_err(|e| e.to_string())?;
            Err("the disk is full".into())
        })
        .expect_err("fails");
        assert!(e.to_string().contains("the disk is full"), "{e}");
        assert_eq!(std::fs::read_to_string(&target).expect("read"), "old");
        // The temporary file is gone too.
        assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
    }

    #[test]
    fn failed_write_leaves_target_untouched() {
        let dir = tempfile::tempdir().expect("tempdir");
        let f = Frame::new(2, 2, [0, 0, 0, 255]);
        let missing = dir.path().join("no/such/dir/a.png");
        let e = f.write_png(&missing).expect_err("missing directory");
        assert!(e.to_string().starts_with("cannot write"), "{e}");
        // A directory in the way of the target: the rename fails, the directory stays.
        let blocker = dir.path().join("b.png");
        std::fs::create_dir(&blocker).expect("mkdir");
        std::fs::write(blocker.join("keep"), b"x").expect("write");
        assert!(f.write_png(&blocker).is_err());
        assert!(blocker.join("keep").exists());
        assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
    }
}

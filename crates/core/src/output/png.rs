//! PNG and APNG: a frame's RGBA8 image with text chunks (surfcast's scene among them), and
//! animations written frame by frame.

use std::path::{Path, PathBuf};

use super::{OutputError, StagedFile, write_atomically};
use crate::frame::Frame;
use crate::scene::SCENE_KEYWORD;

/// How a PNG's image data is filtered and compressed.
#[derive(Clone, Copy, Debug)]
pub enum PngEncoding {
    /// One of the png crate's presets (`png::Encoder::set_compression`).
    Preset(png::Compression),
    /// A DEFLATE setting and one filter for every row.
    Custom {
        deflate: png::DeflateCompression,
        filter: png::Filter,
    },
}

/// The PNG writers' encoding: fdeflate with the Paeth filter on every row, chosen by the
/// `cpu_frame` benchmark (`png_write`). Over the 17 gallery frames at 512², against the
/// preset `Fast` (fdeflate, the filter chosen row by row among all five) it encoded in 19%
/// less time for files 0.9% smaller in all (−5% to +5% each; the Barth sextic 0.77 against
/// 1.03 ms, 94.5 against 95.2 KB): the scenes' smooth shading is what Paeth predicts best.
/// See the README for the presets' times and sizes.
pub const PNG_ENCODING: PngEncoding = PngEncoding::Custom {
    deflate: png::DeflateCompression::FdeflateUltraFast,
    filter: png::Filter::Paeth,
};

impl PngEncoding {
    fn apply<W: std::io::Write>(self, encoder: &mut png::Encoder<'_, W>) {
        match self {
            PngEncoding::Preset(compression) => encoder.set_compression(compression),
            PngEncoding::Custom { deflate, filter } => {
                encoder.set_deflate_compression(deflate);
                encoder.set_filter(filter);
            }
        }
    }
}

impl Frame {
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
        staged.write(|file| self.encode_png(file, &text, PNG_ENCODING))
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
        write_atomically(path, |file| self.encode_png(file, text, PNG_ENCODING))
    }

    /// Encodes the RGBA8 image as a PNG into `out` with `encoding` (the writers use
    /// [`PNG_ENCODING`]; the `cpu_frame` benchmark compares the others).
    pub fn encode_png(
        &self,
        out: &mut impl std::io::Write,
        text: &[(&str, &str)],
        encoding: PngEncoding,
    ) -> Result<(), String> {
        {
            let mut encoder = rgba8_encoder(out, self.width, self.height);
            encoding.apply(&mut encoder);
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
        PNG_ENCODING.apply(&mut encoder);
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

//! Rendering into a texture on the renderer's device, for apps that show the image directly
//! (the viewer): the passes run as for [`Renderer::render`], then the image buffer is copied
//! into the texture on the GPU. Nothing of the image is read back; only the pass timestamps
//! and the iteration statistics (24 bytes, reduced on the GPU by `iteration_stats.wgsl`) are.
//! A view that f32 cannot resolve is rendered on the CPU, as by `render`, and uploaded.

use std::time::Instant;

use surfcast_core::frame::{IterationStats, StageTiming};
use surfcast_core::scene::Scene;
use surfcast_core::vff::FrustumForm;

use crate::GpuError;
use crate::renderer::{PassTimes, Renderer};
use crate::shaders::Kernel;

/// Widths [`Renderer::render_to_texture`] accepts are multiples of this: a texture copy's
/// rows must be multiples of 256 bytes, 64 RGBA8 pixels.
pub const TEXTURE_WIDTH_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT / 4;

/// What [`Renderer::render_to_texture`] reports of a frame it drew into a texture.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct TextureFrame {
    /// Stage timings: the frustum form on the CPU, then the passes that ran.
    pub timings: Vec<StageTiming>,
    /// The root finder's statistics over the searched rays, as [`surfcast_core::Frame::stats`].
    pub stats: IterationStats,
    /// Set when f32 could not resolve the view and the frame was rendered on the CPU (with
    /// [`crate::RendererOptions::auto_f64`]) and uploaded.
    pub remedy: Option<surfcast_core::Remedy>,
}

impl Renderer {
    /// Renders `scene` into `target`, a 2D RGBA8 texture (sRGB or not: the bytes are sRGB)
    /// of the scene's size with `COPY_DST` usage, created on this renderer's device. The width
    /// must be a multiple of [`TEXTURE_WIDTH_ALIGNMENT`] and the image must fit one tile.
    /// Returns the stage timings and the iteration statistics.
    ///
    /// # Errors
    /// Besides the frame's own errors: a texture of the wrong size or of another device
    /// ([`GpuError::Validation`], naming both devices). A texture of another wgpu *instance*
    /// cannot be told apart through wgpu's API (its ids are per instance, and wgpu-core
    /// panics on an unknown one), so `target` must come from this renderer's instance.
    pub fn render_to_texture(
        &self,
        scene: &Scene,
        target: &wgpu::Texture,
    ) -> Result<TextureFrame, GpuError> {
        let frustum = scene.frustum()?;
        let (width, height) = (frustum.width, frustum.height);
        if !width.is_multiple_of(TEXTURE_WIDTH_ALIGNMENT)
            || target.width() != width
            || target.height() != height
        {
            return Err(GpuError::Device(format!(
                "render_to_texture: a {}x{} texture for a {width}x{height} image (widths must be multiples of {TEXTURE_WIDTH_ALIGNMENT})",
                target.width(),
                target.height()
            )));
        }
        if self.options().cpu_texture_frames {
            // Only the image goes to the texture: no depth, normals or iteration counts to fill.
            let options = surfcast_core::packet::FastOptions::default()
                .with_buffers(surfcast_core::FrameBuffers::IMAGE);
            let fast = surfcast_core::render_fast_with(scene, &options)?;
            let t = Instant::now();
            self.upload(&fast.frame.rgba, target)?;
            let mut timings = fast.frame.timings;
            timings.push(StageTiming {
                stage: "upload",
                seconds: t.elapsed().as_secs_f64(),
            });
            return Ok(TextureFrame {
                timings,
                stats: fast.frame.stats,
                remedy: None,
            });
        }
        let t = Instant::now();
        let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
        let mut timings = vec![StageTiming {
            stage: "frustum_form",
            seconds: t.elapsed().as_secs_f64(),
        }];
        let (risk_seconds, fallback) = self.f64_fallback(scene, &form, &frustum)?;
        if let Some(frame) = fallback {
            // f32 cannot resolve the view: the f64 CPU frame is uploaded instead.
            self.upload(&frame.rgba, target)?;
            return Ok(TextureFrame {
                timings: frame.timings,
                stats: frame.stats,
                remedy: frame.remedy,
            });
        }
        if let Some(seconds) = risk_seconds {
            timings.push(StageTiming {
                stage: "f32_risk",
                seconds,
            });
        }
        let degree = form.degree();
        if self.tile_rows(width, height, degree) < height {
            return Err(GpuError::ImageTooLarge(format!(
                "{width}x{height} needs tiles; a texture frame must fit one"
            )));
        }
        let plan = self.plan(scene);
        let (view, shading) = self.uniforms(scene, &frustum, &form, &plan);
        let mut times = PassTimes::default();
        let mut stats = IterationStats::default();
        self.scoped(|| {
            // With the ray coefficients' buffer: the tile check above sized the frame with it.
            let buffers = self.buffers(scene, &frustum, &form, &view, &shading, height, true);
            let mut kernels: Vec<Kernel> = plan.iter().map(|p| p.kernel).collect();
            kernels.push(Kernel::IterationStats);
            self.run(&kernels, &buffers, &view, degree, &mut times)?;
            let totals: Vec<u32> =
                self.read(buffers.get(crate::graph::Resource::IterationStats), 6)?;
            stats = IterationStats {
                rays_searched: u64::from(totals[0]),
                hits: u64::from(totals[1]),
                not_converged: u64::from(totals[2]),
                total_iterations: u64::from(totals[3]) | (u64::from(totals[4]) << 32),
                max_iterations: totals[5],
            };
            let device = &self.context().device;
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("image to texture"),
            });
            encoder.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: buffers.get(crate::graph::Resource::Image),
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(4 * width),
                        rows_per_image: Some(height),
                    },
                },
                target.as_image_copy(),
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
            self.context().queue.submit([encoder.finish()]);
            self.recycle(buffers);
            Ok(())
        })?;
        timings.extend(times.into_timings());
        Ok(TextureFrame {
            timings,
            stats,
            remedy: None,
        })
    }

    /// Writes an RGBA8 image of `target`'s size into it, inside the renderer's error scopes
    /// so that a texture of another device is an error rather than an uncaptured one.
    fn upload(&self, rgba: &[u8], target: &wgpu::Texture) -> Result<(), GpuError> {
        self.scoped(|| {
            self.context().queue.write_texture(
                target.as_image_copy(),
                rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * target.width()),
                    rows_per_image: Some(target.height()),
                },
                target.size(),
            );
            Ok(())
        })
    }
}

//! Rendering into a texture on the renderer's device, for apps that show the image directly
//! (the viewer): the passes run as for [`Renderer::render`], then the image buffer is copied
//! into the texture on the GPU. Nothing of the image is read back; only the pass timestamps
//! are.

use std::time::Instant;

use surfcast_core::frame::StageTiming;
use surfcast_core::scene::Scene;
use surfcast_core::vff::FrustumForm;

use crate::GpuError;
use crate::renderer::{PassTimes, Renderer};
use crate::shaders::Kernel;

/// Widths [`Renderer::render_to_texture`] accepts are multiples of this: a texture copy's
/// rows must be multiples of 256 bytes, 64 RGBA8 pixels.
pub const TEXTURE_WIDTH_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT / 4;

impl Renderer {
    /// Renders `scene` into `target`, a 2D RGBA8 texture (sRGB or not: the bytes are sRGB)
    /// of the scene's size with `COPY_DST` usage, created on this renderer's device. The width
    /// must be a multiple of [`TEXTURE_WIDTH_ALIGNMENT`] and the image must fit one tile.
    /// Returns the stage timings.
    pub fn render_to_texture(
        &self,
        scene: &Scene,
        target: &wgpu::Texture,
    ) -> Result<Vec<StageTiming>, GpuError> {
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
        let t = Instant::now();
        let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
        let mut timings = vec![StageTiming {
            stage: "frustum_form",
            seconds: t.elapsed().as_secs_f64(),
        }];
        let degree = form.degree();
        if self.tile_rows(width, height, degree) < height {
            return Err(GpuError::ImageTooLarge(format!(
                "{width}x{height} needs tiles; a texture frame must fit one"
            )));
        }
        let (view, shading) = self.uniforms(scene, &frustum, &form);
        let mut times = PassTimes::default();
        self.scoped(|| {
            let buffers = self.buffers(scene, &frustum, &form, &view, &shading, height);
            let plan = self.plan(scene);
            let kernels: Vec<Kernel> = plan.iter().map(|p| p.kernel).collect();
            self.run(&kernels, &buffers, &view, degree, &mut times)?;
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
            Ok(())
        })?;
        timings.extend(times.into_timings());
        Ok(timings)
    }
}

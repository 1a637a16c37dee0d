//! The viewer's GPU side on the UI thread: the renderer on egui's own device, the render
//! worker, and the textures egui shows.

use std::sync::Arc;

use eframe::egui;
use eframe::egui_wgpu;
use surfcast_gpu::{Context, Renderer, RendererOptions};

use crate::worker::Worker;

/// The renderer's options in the viewer: the defaults (f64 polish, the f64 CPU fallback
/// where f32 cannot resolve the view), with passes timed on the wall clock. Measured under
/// eframe on lavapipe: GPU timestamps read near zero there (roots 2.3 ms where the wall clock
/// says 163 ms), while the same device reads right from the CLI and under kittest. On a
/// software adapter (lavapipe, llvmpipe), as `surfcast render --backend auto` does, frames
/// are drawn by the CPU fast path on the render thread and uploaded into the texture.
fn renderer_options(cpu_frames: bool) -> RendererOptions {
    RendererOptions {
        gpu_timestamps: false,
        cpu_texture_frames: cpu_frames,
        ..RendererOptions::default()
    }
}

pub struct Gpu {
    pub render_state: egui_wgpu::RenderState,
    pub context: Context,
    /// Shared with the worker; exports run on it from the UI thread.
    pub renderer: Arc<Renderer>,
    pub worker: Worker,
    pub adapter: String,
    /// The texture egui shows as the view, and its size.
    pub shown: Option<(wgpu::Texture, egui::TextureId)>,
    /// Textures of the view's size that are not shown, to draw the next frame into.
    spare: Vec<wgpu::Texture>,
    /// The context the worker wakes when a job is done.
    egui_context: egui::Context,
    /// Frames are drawn by the CPU fast path and uploaded (on a software adapter).
    cpu_frames: bool,
}

fn describe(context: &Context, cpu_frames: bool) -> String {
    if cpu_frames {
        format!(
            "{} (frames on the CPU fast path)",
            context.adapter_description()
        )
    } else {
        context.adapter_description()
    }
}

impl Gpu {
    /// The renderer (with the f64 fallback where f32 cannot resolve a view) and its worker
    /// on egui's device.
    pub fn new(render_state: &egui_wgpu::RenderState, ctx: &egui::Context) -> Result<Gpu, String> {
        let context = Context::from_device(
            render_state.device.clone(),
            render_state.queue.clone(),
            render_state.adapter.get_info(),
        );
        let cpu_frames = !surfcast_gpu::is_hardware(&context.info);
        let renderer = Arc::new(
            Renderer::new(&context, renderer_options(cpu_frames))
                .map_err(|e| format!("cannot start the GPU renderer: {e}"))?,
        );
        Ok(Gpu {
            render_state: render_state.clone(),
            adapter: describe(&context, cpu_frames),
            cpu_frames,
            worker: Worker::start(renderer.clone(), ctx.clone()),
            renderer,
            context,
            shown: None,
            spare: Vec::new(),
            egui_context: ctx.clone(),
        })
    }

    /// A new renderer and worker on the same device, after a GPU error: pipelines and
    /// buffers are rebuilt, the shown texture stays.
    pub fn restart(&mut self) -> Result<(), String> {
        let renderer = Arc::new(
            Renderer::new(&self.context, renderer_options(self.cpu_frames))
                .map_err(|e| format!("cannot restart the GPU renderer: {e}"))?,
        );
        self.worker = Worker::start(renderer.clone(), self.egui_context.clone());
        self.renderer = renderer;
        Ok(())
    }

    /// Draws frames with the GPU kernels (`false`) or the CPU fast path (`true`) from now
    /// on, whatever the adapter (the default: the CPU on a software adapter).
    pub fn set_cpu_frames(&mut self, cpu_frames: bool) -> Result<(), String> {
        self.cpu_frames = cpu_frames;
        self.adapter = describe(&self.context, cpu_frames);
        self.restart()
    }

    pub fn cpu_frames(&self) -> bool {
        self.cpu_frames
    }

    pub fn has_f64(&self) -> bool {
        self.context.has_f64()
    }

    /// The largest side a texture of this device may have.
    pub fn max_texture_side(&self) -> u32 {
        self.render_state.device.limits().max_texture_dimension_2d
    }

    /// A texture to draw a frame of `size` into: a spare one of that size, else a new one.
    pub fn view_texture(&mut self, size: [u32; 2]) -> wgpu::Texture {
        self.spare
            .retain(|t| t.width() == size[0] && t.height() == size[1]);
        self.spare
            .pop()
            .unwrap_or_else(|| self.texture(size, "surfcast view"))
    }

    /// A texture egui can show and the renderer can write.
    pub fn texture(&self, size: [u32; 2], label: &str) -> wgpu::Texture {
        self.render_state
            .device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                // The bytes are sRGB-encoded already, which is what egui expects of its
                // textures (an sRGB format would decode them a second time).
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
    }

    /// Shows `texture` as the view; the texture shown before becomes a spare.
    pub fn show(&mut self, texture: wgpu::Texture) {
        let id = self.point(self.shown.as_ref().map(|(_, id)| *id), &texture);
        if let Some((old, _)) = self.shown.replace((texture, id)) {
            self.spare.push(old);
        }
    }

    /// The egui id that shows `texture`: `id` pointed at it, or a new one.
    pub fn point(&self, id: Option<egui::TextureId>, texture: &wgpu::Texture) -> egui::TextureId {
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut egui_renderer = self.render_state.renderer.write();
        match id {
            Some(id) => {
                egui_renderer.update_egui_texture_from_wgpu_texture(
                    &self.render_state.device,
                    &view,
                    wgpu::FilterMode::Linear,
                    id,
                );
                id
            }
            None => egui_renderer.register_native_texture(
                &self.render_state.device,
                &view,
                wgpu::FilterMode::Linear,
            ),
        }
    }
}

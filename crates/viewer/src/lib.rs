//! The surfcast viewer: an eframe app that ray casts on egui's own wgpu device.
//!
//! A render worker thread (`worker.rs`) draws each frame with
//! `surfcast_gpu::Renderer::render_to_texture` into a texture that egui shows directly (no
//! CPU readback of the image), so the UI thread never waits for the GPU. The app sends a
//! frame only when the scene or the view size changed, so an idle window costs nothing.
//! `surfcast view` (the binary) calls [`run`]; tests drive [`ViewerApp`] through
//! egui_kittest.

mod app;
mod gpu;
mod orbit;
mod panels;
mod thumbnails;
mod worker;

use std::sync::Arc;

use eframe::egui;
use eframe::egui_wgpu;
use surfcast_core::scene::SceneDescription;

pub use app::{ParameterSlider, REFERENCE_SIDE, SWEEP_SECONDS, ShownFrame, ViewerApp};
pub use orbit::Orbit;
pub use panels::SHORTCUTS;
pub use thumbnails::THUMBNAIL_SIDE;

/// `setup` with its device created as surfcast's renderer wants it
/// ([`surfcast_gpu::Context::device_descriptor`]: f64 polish and pass timestamps where the
/// adapter has them); other setups are returned as they are.
pub fn with_surfcast_device(setup: egui_wgpu::WgpuSetup) -> egui_wgpu::WgpuSetup {
    match setup {
        egui_wgpu::WgpuSetup::CreateNew(mut create) => {
            create.device_descriptor = Arc::new(surfcast_gpu::Context::device_descriptor);
            egui_wgpu::WgpuSetup::CreateNew(create)
        }
        other => other,
    }
}

/// Opens the viewer window on `description`, `size` points wide and high (default
/// 1100×720); the scene is autosaved to [`autosave_path`] on every valid change.
pub fn run(
    description: SceneDescription,
    origin: &str,
    size: Option<[f32; 2]>,
) -> Result<(), eframe::Error> {
    run_with_frames(description, origin, size, None)
}

/// [`run`], with the view drawn by the CPU fast path (`Some(true)`) or the GPU kernels
/// (`Some(false)`) whatever the adapter; `None` chooses as [`ViewerApp::set_cpu_frames`]
/// documents (the CPU on a software adapter).
pub fn run_with_frames(
    description: SceneDescription,
    origin: &str,
    size: Option<[f32; 2]>,
    cpu_frames: Option<bool>,
) -> Result<(), eframe::Error> {
    let origin = origin.to_string();
    let mut options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("surfcast")
            .with_inner_size(size.unwrap_or([1100.0, 720.0])),
        ..Default::default()
    };
    options.wgpu_options.wgpu_setup = with_surfcast_device(options.wgpu_options.wgpu_setup);
    eframe::run_native(
        "surfcast",
        options,
        Box::new(move |cc| {
            let mut app = ViewerApp::new(cc, description, &origin);
            if let Some(cpu) = cpu_frames {
                // Without a device the app already shows why; there is nothing to switch.
                let _ = app.set_cpu_frames(cpu);
            }
            Ok(Box::new(match autosave_path() {
                Some(path) => app.with_autosave(path),
                None => app,
            }))
        }),
    )
}

/// Where the viewer keeps the last session's scene: `$XDG_STATE_HOME/surfcast/last-scene.toml`
/// or `~/.local/state/surfcast/last-scene.toml`.
pub fn autosave_path() -> Option<std::path::PathBuf> {
    let base = std::env::var_os("XDG_STATE_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".local/state"))
        })?;
    Some(base.join("surfcast").join("last-scene.toml"))
}

//! surfcast-gpu: the per-pixel stages of surfcast as WGSL compute kernels on wgpu.
//!
//! [`Context`] owns (or wraps) a wgpu device; [`Renderer`] runs the kernels in `shaders/` on
//! it and returns the same [`Frame`](surfcast_core::Frame) as the CPU reference renderer
//! [`surfcast_core::render_cpu`]. Each kernel has a CPU twin in surfcast-core (see
//! ARCHITECTURE.md); the tests compare them.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let scene = surfcast_core::gallery::scene("barth_sextic")?;
//! let context = surfcast_gpu::Context::new()?;
//! let renderer = surfcast_gpu::Renderer::new(&context, Default::default())?;
//! let frame = renderer.render(&scene)?;
//! frame.write_png("barth.png".as_ref())?;
//! # Ok(())
//! # }
//! ```

mod context;
pub mod generated;
pub mod graph;
pub mod layout;
mod preprocess;
mod present;
mod quiet_wayland;
mod renderer;
mod reuse;
pub mod roofline;
pub mod shaders;
/// Test helpers (the adapter or a skip), for this workspace's tests: behind the `testing`
/// feature, not part of the public API.
#[cfg(feature = "testing")]
pub mod testing;

pub use context::{AutoBackend, Context, auto_backend, check_backend_env, is_hardware};
pub use present::{TEXTURE_WIDTH_ALIGNMENT, TextureFrame};
#[cfg(feature = "testing")]
pub use renderer::FusedOutput;
pub use renderer::{F32_TOLERANCE_FLOOR, Renderer, RendererOptions, ShadeOutput};
pub use reuse::FrameCache;
pub use shaders::ConstantSpace;

/// Why the GPU could not render.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    #[error("no GPU adapter found ({0})")]
    NoAdapter(String),
    #[error("cannot create the GPU device: {0}")]
    Device(String),
    #[error("the GPU ran out of memory: {0}")]
    OutOfMemory(String),
    #[error("GPU validation error: {0}")]
    Validation(String),
    #[error("the GPU device was lost: {0}")]
    DeviceLost(String),
    #[error("cannot read GPU results back: {0}")]
    Map(String),
    #[error("image too large: {0}")]
    ImageTooLarge(String),
    #[error(transparent)]
    View(#[from] surfcast_core::ViewError),
}

#[cfg(test)]
mod tests;

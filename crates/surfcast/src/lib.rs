//! surfcast draws real algebraic surfaces f(x, y, z) = 0 exactly, by ray casting.
//!
//! An equation is expanded once into a polynomial of degree d and composed with a map of the
//! camera's view frustum onto the unit cube: the *view frustum form*, a tensor-product
//! Bernstein polynomial whose (d + 1)³ coefficients are found once per view. Each pixel's ray
//! then has a univariate Bernstein polynomial, and its smallest root inside the clip region
//! is found by Mørken–Reimers knot insertion — on the GPU (WGSL compute kernels on wgpu) or
//! on the CPU in f64, the reference every GPU kernel is tested against.
//!
//! This crate is the one to depend on: a [`Scene`] (from an equation, a scene file, a SURFER
//! `.jsurf` file, a PNG surfcast wrote, or the built-in [`gallery`]), a [`Renderer`], and
//! the [`Frame`] it returns: the picture, and per pixel the depth, normal, root-finder
//! iterations and flags, with the time each stage took.
//!
//! ```
//! use surfcast::{Renderer, Scene};
//!
//! let scene = Scene::from_equation("x^2 + y^2 + z^2 - 1")?.with_size(64, 48)?;
//! let frame = Renderer::cpu().render(&scene)?;
//! // The default view frames the clip sphere (radius 2): the unit sphere fills its middle.
//! assert!(frame.hit_fraction() > 0.1);
//! let centre = frame.index(32, 24);
//! assert!(frame.flags[centre].hit() && frame.depth[centre].is_finite());
//! for stage in &frame.timings {
//!     println!("{}: {:.2} ms", stage.stage, stage.seconds * 1e3);
//! }
//! frame.write_png(&std::env::temp_dir().join("surfcast-doc-sphere.png"))?;
//! # Ok::<(), surfcast::Error>(())
//! ```
//!
//! On the GPU, with a device surfcast creates or one the application already has:
//!
//! ```no_run
//! # fn main() -> Result<(), surfcast::Error> {
//! let scene = surfcast::gallery::scene("barth_sextic")?;
//! let renderer = surfcast::Renderer::new()?; // the adapter WGPU_BACKEND etc. choose
//! let frame = renderer.render(&scene)?;
//! frame.write_exr("barth.exr".as_ref())?; // depth, normals, iterations, flags
//! # Ok(())
//! # }
//! ```
//!
//! `examples/` in the repository shows a headless render to PNG, rendering into a texture of
//! the application's own wgpu device, and an accuracy sweep. The two crates underneath are
//! re-exported whole as [`core`] (no GPU: parsing, the view frustum form, the CPU renderer,
//! accuracy tools) and [`gpu`] (the kernels, the frame graph, reuse between frames).

pub use surfcast_core as core;
pub use surfcast_gpu as gpu;
/// The wgpu version surfcast is built against, for applications that share its device.
pub use wgpu;

pub use surfcast_core::frame::ViewMode;
pub use surfcast_core::output::OutputError;
pub use surfcast_core::scene::{SceneDescription, SceneError};
pub use surfcast_core::{
    Frame, FrameBuffers, PixelFlags, Polynomial, RootFinder, RootSettings, Scene, StageTiming,
    ViewError, gallery, jsurf,
};
pub use surfcast_gpu::{
    ConstantSpace, Context, FrameCache, GpuError, RendererOptions, TEXTURE_WIDTH_ALIGNMENT,
    TextureFrame,
};

/// Anything surfcast's library can fail with; every variant's message is one line that
/// names its source.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    View(#[from] ViewError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A GPU-only call on a CPU renderer.
    #[error("{0} needs a GPU renderer; this one renders on the CPU")]
    NeedsGpu(&'static str),
}

/// The options of every backend, for the constructors that choose one
/// ([`Renderer::auto_with`], [`Renderer::gpu_or_cpu_with`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    pub gpu: RendererOptions,
    pub cpu: surfcast_core::packet::FastOptions,
}

/// What rendered a frame ([`Renderer::render_reporting`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RanOn {
    /// The GPU kernels on `adapter`; `timestamps`: the stage times are GPU timestamps (else
    /// wall clock); `polished`: the f64 polish ran; `finder`: the search the kernels ran
    /// (`surfcast_gpu::Renderer::finder`).
    Gpu {
        adapter: String,
        timestamps: bool,
        polished: bool,
        finder: surfcast_core::RootFinder,
    },
    /// The CPU, described: "cpu (f32 packets avx2, f64 polish)", "cpu (f64 reference)", or
    /// why the fast path handed the scene to the reference.
    Cpu(String),
}

/// Renders scenes, on the GPU or on the CPU.
///
/// The GPU renderer keeps its pipelines (one per kernel and degree) between frames; create
/// one and reuse it. [`Renderer::auto`] picks what `surfcast render` picks. The CPU fast
/// path and the f64 reference agree to the reference's tolerance; the reference is what the
/// others are checked against.
#[derive(Debug)]
pub struct Renderer {
    backend: Backend,
    chosen: Option<String>,
}

#[derive(Debug)]
enum Backend {
    Gpu(Box<surfcast_gpu::Renderer>),
    /// The CPU fast path (packets of rays in SIMD registers, f64 polish).
    Cpu(surfcast_core::packet::FastOptions),
    /// The f64 reference renderer.
    Reference,
}

impl Renderer {
    /// A GPU renderer on the adapter the environment chooses (`WGPU_BACKEND`,
    /// `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF`), with the default options; fails without an
    /// adapter ([`GpuError::NoAdapter`]).
    pub fn new() -> Result<Renderer, Error> {
        Renderer::with_options(&Context::new()?, RendererOptions::default())
    }

    /// The renderer `surfcast render` uses by default: the GPU kernels on a hardware
    /// adapter (discrete, integrated or virtual GPU), the CPU fast path where the only
    /// adapter is a software one (lavapipe, llvmpipe, SwiftShader), is GL-only, fails to
    /// create a device, or there is none. [`Renderer::describe`] and [`Renderer::chosen`]
    /// say which and why.
    pub fn auto() -> Renderer {
        Renderer::auto_with(&Options::default())
    }

    /// [`Renderer::auto`] with the options of either backend.
    pub fn auto_with(options: &Options) -> Renderer {
        match surfcast_gpu::auto_backend() {
            surfcast_gpu::AutoBackend::Gpu(context) => {
                let why = format!("gpu ({})", context.adapter_description());
                match Renderer::with_options(&context, options.gpu) {
                    Ok(r) => r.because(why),
                    Err(e) => Renderer::cpu_with(options.cpu).because(format!("cpu, as {e}")),
                }
            }
            surfcast_gpu::AutoBackend::Cpu { reason } => {
                Renderer::cpu_with(options.cpu).because(format!("cpu, as {reason}"))
            }
        }
    }

    /// A GPU renderer where there is a usable adapter, else the CPU fast path.
    pub fn gpu_or_cpu() -> Renderer {
        Renderer::gpu_or_cpu_with(&Options::default())
            .unwrap_or_else(|e| Renderer::cpu().because(e.to_string()))
    }

    /// What `surfcast render --backend gpu` does: the GPU kernels on the adapter the
    /// environment chooses, whatever kind it is; the CPU fast path where there is none, it
    /// is GL-only or its device fails, with the reason in [`Renderer::chosen`] (`None` on
    /// the GPU). Errors other than those (a driver's validation error) are errors.
    pub fn gpu_or_cpu_with(options: &Options) -> Result<Renderer, Error> {
        match Context::new() {
            Ok(context) => Renderer::with_options(&context, options.gpu),
            Err(e @ (GpuError::NoAdapter(_) | GpuError::Device(_))) => {
                Ok(Renderer::cpu_with(options.cpu).because(e.to_string()))
            }
            Err(e) => Err(e.into()),
        }
    }

    fn because(mut self, why: String) -> Renderer {
        self.chosen = Some(why);
        self
    }

    /// Why [`Renderer::auto`] chose this backend ("gpu (ADAPTER)" or "cpu, as REASON"), or
    /// why [`Renderer::gpu_or_cpu_with`] fell back to the CPU; `None` otherwise.
    pub fn chosen(&self) -> Option<&str> {
        self.chosen.as_deref()
    }

    /// A GPU renderer on the application's own device and queue. Create the device with
    /// [`Context::device_descriptor`] to give surfcast the features and limits it uses
    /// where the adapter has them (f64 polishing, timestamps, storage-buffer constants);
    /// any device works without them.
    pub fn with_device(device: wgpu::Device, queue: wgpu::Queue) -> Result<Renderer, Error> {
        Renderer::with_options(&Context::wrap(device, queue), RendererOptions::default())
    }

    /// A GPU renderer on `context` with `options`.
    pub fn with_options(context: &Context, options: RendererOptions) -> Result<Renderer, Error> {
        Ok(Renderer {
            backend: Backend::Gpu(Box::new(surfcast_gpu::Renderer::new(context, options)?)),
            chosen: None,
        })
    }

    /// The CPU fast path: rows of rays fused from coefficients to shading, the root search
    /// in packets of rays in SIMD registers (f32 where the view allows, else f64), every hit
    /// polished in f64; the same pictures as [`Renderer::reference`] to its tolerance.
    pub fn cpu() -> Renderer {
        Renderer::cpu_with(surfcast_core::packet::FastOptions::default())
    }

    /// The CPU fast path with a chosen search precision or instruction set.
    pub fn cpu_with(options: surfcast_core::packet::FastOptions) -> Renderer {
        Renderer {
            backend: Backend::Cpu(options),
            chosen: None,
        }
    }

    /// The f64 CPU reference renderer (one ray at a time, the scene's root finder): what
    /// every other path is tested against.
    pub fn reference() -> Renderer {
        Renderer {
            backend: Backend::Reference,
            chosen: None,
        }
    }

    /// Renders `scene`: the picture and every per-pixel output, with stage timings.
    pub fn render(&self, scene: &Scene) -> Result<Frame, Error> {
        self.render_reporting(scene).map(|(frame, _)| frame)
    }

    /// [`Renderer::render`], and what rendered the frame: the GPU may hand a view f32
    /// cannot resolve to the CPU fast path (the frame's `remedy` says why), and the fast
    /// path hands scenes it does not cover to the reference.
    pub fn render_reporting(&self, scene: &Scene) -> Result<(Frame, RanOn), Error> {
        Ok(match &self.backend {
            Backend::Gpu(r) => {
                let frame = r.render(scene)?;
                let ran = if frame.remedy.is_some() {
                    // The GPU renderer's fallback is the CPU fast path with its defaults.
                    RanOn::Cpu(
                        surfcast_core::packet::path_for(scene, &Default::default()).describe(),
                    )
                } else {
                    RanOn::Gpu {
                        adapter: r.context().adapter_description(),
                        timestamps: r.context().has_timestamps(),
                        polished: frame.timings.iter().any(|t| t.stage == "polish"),
                        finder: r.finder(scene),
                    }
                };
                (frame, ran)
            }
            Backend::Cpu(options) => {
                let fast = surfcast_core::render_fast_with(scene, options)?;
                let c = &fast.counts;
                log::info!(
                    "cpu fast path: {} rays searched, {} queued, {} with a doubtful piece \
                     proved empty in f64, {} unsure and {} unbracketed searched again in f64 \
                     ({} by the reference finder); the search executed {} lane-steps, {:.0}% \
                     of them on lanes still searching",
                    c.searched,
                    c.queued,
                    c.doubts_proved,
                    c.unsure,
                    c.polish_failed,
                    c.reference,
                    c.search_lane_steps,
                    100.0 * c.live_share()
                );
                (fast.frame, RanOn::Cpu(fast.path.describe()))
            }
            Backend::Reference => (
                surfcast_core::render_cpu(scene)?,
                RanOn::Cpu("cpu (f64 reference)".into()),
            ),
        })
    }

    /// Renders `scene` into the application's texture (on this renderer's device, RGBA8,
    /// the scene's size, `COPY_DST`, width a multiple of [`TEXTURE_WIDTH_ALIGNMENT`]),
    /// without reading the image back.
    pub fn render_to_texture(
        &self,
        scene: &Scene,
        target: &wgpu::Texture,
    ) -> Result<TextureFrame, Error> {
        match &self.backend {
            Backend::Gpu(r) => Ok(r.render_to_texture(scene, target)?),
            Backend::Cpu(_) | Backend::Reference => Err(Error::NeedsGpu("render_to_texture")),
        }
    }

    /// The GPU renderer underneath (single passes, reuse between frames, the plan), if
    /// this renders on the GPU.
    pub fn gpu(&self) -> Option<&surfcast_gpu::Renderer> {
        match &self.backend {
            Backend::Gpu(r) => Some(r),
            Backend::Cpu(_) | Backend::Reference => None,
        }
    }

    /// "gpu: ADAPTER", "cpu (packets, f64 polish)" or "cpu (f64 reference)".
    pub fn describe(&self) -> String {
        match &self.backend {
            Backend::Gpu(r) => format!("gpu: {}", r.context().adapter_description()),
            Backend::Cpu(_) => "cpu (packets, f64 polish)".into(),
            Backend::Reference => "cpu (f64 reference)".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_convert_and_stay_one_line() {
        let e: Error = Scene::from_equation("x^2 + q")
            .expect_err("unknown name")
            .into();
        assert!(matches!(e, Error::Scene(_)));
        assert_eq!(e.to_string(), "equation: unknown name 'q' at 6");
        assert_eq!(Renderer::cpu().describe(), "cpu (packets, f64 polish)");
        assert_eq!(Renderer::reference().describe(), "cpu (f64 reference)");
        assert!(Renderer::cpu().gpu().is_none() && Renderer::cpu().chosen().is_none());
    }
}

/// The README's and the user guide's code blocks, compiled (and, unless marked `no_run`, run)
/// as doctests, so that what a newcomer copies builds.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
#[doc = include_str!("../../../docs/guide.md")]
pub struct ReadmeAndGuide;

//! surfcast-core: everything surfcast computes without a GPU.
//!
//! Data flows one way (see ARCHITECTURE.md): equation text → [`Polynomial`] ([`parse`]) →
//! view ([`camera`]) → view frustum form G ([`vff`]) → per pixel ray coefficients, clip
//! restriction and smallest root ([`ray`], [`roots`]) → shading ([`shade`]) → [`Frame`]
//! ([`frame`]) → PNG / EXR. [`render`] runs the whole chain in f64 on the CPU; it is the
//! reference that the GPU kernels are compared against, and each of its stages is the CPU twin
//! of one GPU kernel. [`scene`] reads scene files and the built-in [`gallery`].

pub mod accuracy;
pub mod bernstein;
pub mod camera;
pub mod cull;
pub mod effects;
pub mod frame;
#[cfg(feature = "fuzzing")]
pub mod fuzz_targets;
pub mod gallery;
pub mod hit;
pub mod layers;
pub mod output;
pub mod packet;
pub mod parse;
pub mod peers;
pub mod poly;
pub mod quote;
pub mod ray;
pub mod render;
pub mod roots;
pub mod scene;
/// SURFER's `.jsurf` files, read into scenes (`scene::jsurf`).
pub use scene::jsurf;
pub mod shade;
pub mod shadows;
mod triple;
pub mod vec3;
pub mod vff;

pub use camera::{Camera, ClipShape, ClipSphere, Frustum, ViewError};
pub use frame::{Frame, FrameBuffers, PixelFlags, Remedy, StageTiming};
pub use packet::{render_fast, render_fast_with};
pub use parse::{ParseError, parse_equation};
pub use poly::{MAX_DEGREE, Polynomial};
pub use render::render_cpu;
pub use roots::{RootFinder, RootResult, RootSettings};
pub use scene::{Scene, SceneError};
pub use vec3::Vec3;
pub use vff::FrustumForm;

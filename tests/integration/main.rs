//! Cross-crate integration tests: the CPU reference renderer against independent geometry,
//! and the GPU renderer against the CPU reference.

mod accuracy;
mod antialias;
mod constant_factor;
mod cull;
mod gpu_vs_cpu;
mod hard_cases;
mod lighting;
mod reference;
mod reuse;
mod sign_scan;
mod singular;
mod soak;

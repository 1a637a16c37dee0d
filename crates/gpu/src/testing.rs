//! Test support shared by the GPU test binaries.

use crate::{Context, GpuError};

/// The GPU context for a test, or `None` when the test should be skipped.
///
/// Without an adapter, a test fails with a message saying how to install lavapipe, unless
/// `SURFCAST_SKIP_GPU=1` is set; then it prints that it skipped. CI never sets it.
///
/// # Panics
/// When no adapter is found and `SURFCAST_SKIP_GPU` is not `1`: that is the test failing.
pub fn context_or_skip(test: &str) -> Option<Context> {
    match Context::new() {
        Ok(ctx) => Some(ctx),
        Err(e @ (GpuError::NoAdapter(_) | GpuError::Device(_))) => {
            if std::env::var("SURFCAST_SKIP_GPU").as_deref() == Ok("1") {
                eprintln!("{test}: skipped, no GPU ({e}) and SURFCAST_SKIP_GPU=1");
                None
            } else {
                panic!(
                    "{test}: {e}. Install lavapipe (apt-get install mesa-vulkan-drivers \
                     libvulkan1) or set SURFCAST_SKIP_GPU=1 to skip GPU tests"
                )
            }
        }
        Err(e) => panic!("{test}: {e}"),
    }
}

//! Links the `surfcast` binary as a position-dependent executable on x86-64 Linux (glibc).
//!
//! Why: the binary carries the whole GPU and viewer stack (wgpu, naga, egui, winit), whose
//! vtables and tables are about 28,000 relative relocations (0.67 MB of `.rela.dyn`, 0.5 MB
//! of `.data.rel.ro` copied on write). As a position-independent executable the dynamic
//! loader applies them at every start, also for a render that never touches that stack:
//! measured on the project's 2-core AMD EPYC, `surfcast --version` took 3.0 ms with 300 page
//! faults, and 2.2 ms with 168 linked this way; about 3% of a 512² Barth sextic process
//! (README, "Where a whole process goes"). The linker resolves those addresses once instead.
//! The cost is address-space layout randomisation of the binary's own image (the libraries,
//! heap, stacks and mappings stay randomised); the workspace has no unsafe code. Set
//! `SURFCAST_PIE=1` when building to keep the usual position-independent executable.

fn main() {
    println!("cargo:rerun-if-env-changed=SURFCAST_PIE");
    let var = |name: &str| std::env::var(name).unwrap_or_default();
    let linux_gnu_x86_64 = var("CARGO_CFG_TARGET_OS") == "linux"
        && var("CARGO_CFG_TARGET_ENV") == "gnu"
        && var("CARGO_CFG_TARGET_ARCH") == "x86_64";
    if linux_gnu_x86_64 && var("SURFCAST_PIE") != "1" {
        // After rustc's own `-pie`: the driver (cc or clang) takes the last of the two.
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}

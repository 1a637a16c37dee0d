//! Prints the WGSL that runs for one kernel, as the renderer compiles it (imports resolved,
//! arrays sized for the degree, the kernels of `surfcast_gpu::generated` generated):
//!
//! ```text
//! cargo run -p surfcast-gpu --example print_kernel -- roots_knot_insertion 6
//! cargo run -p surfcast-gpu --example print_kernel -- shade barth_sextic
//! ```
//!
//! With a degree, the kernel for that degree; with a gallery scene's name, the kernel compiled
//! for its polynomial (degree and term exponents); with neither, the run-time-degree kernel.
//! Without arguments it lists the kernels.

use surfcast_gpu::shaders::Kernel;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name_of = Kernel::name;
    let Some(name) = args.first() else {
        println!("usage: print_kernel KERNEL [DEGREE | GALLERY_SCENE]; kernels:");
        for k in Kernel::ALL {
            println!("  {}", name_of(k));
        }
        return Ok(());
    };
    let kernel = Kernel::ALL
        .into_iter()
        .find(|&k| name_of(k) == *name)
        .ok_or_else(|| {
            anyhow::anyhow!("no kernel named {name}; run without arguments for the list")
        })?;
    let source = match args.get(1) {
        Some(arg) if arg.chars().all(|c| c.is_ascii_digit()) => {
            let degree: u32 = arg
                .parse()
                .map_err(|_| anyhow::anyhow!("DEGREE: expected 1 to 32"))?;
            if !(1..=surfcast_gpu::layout::MAX_DEGREE).contains(&degree) {
                anyhow::bail!("DEGREE: expected 1 to 32");
            }
            kernel.source_for_degree(degree)
        }
        Some(scene) => {
            let scene = surfcast_core::gallery::scene(scene).map_err(|e| anyhow::anyhow!("{e}"))?;
            let exponents: Vec<[u32; 3]> = surfcast_gpu::layout::terms(&scene.polynomial)
                .iter()
                .map(|t| [t.x, t.y, t.z])
                .collect();
            kernel.source_for_polynomial(scene.degree(), &exponents)
        }
        None => kernel.source(),
    };
    println!("{source}");
    Ok(())
}

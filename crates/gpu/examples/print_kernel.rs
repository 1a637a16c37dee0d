//! Prints the WGSL that runs for one kernel at one degree, as the renderer compiles it
//! (imports resolved, arrays sized for the degree; Bézier subdivision's roots pass generated
//! with the ray in registers):
//!
//! ```text
//! cargo run -p surfcast-gpu --example print_kernel -- roots_bezier_subdivision 6
//! ```
//!
//! Without arguments it lists the kernels.

use surfcast_gpu::shaders::Kernel;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name_of = |k: Kernel| k.file().trim_end_matches(".wgsl").to_owned();
    let Some(name) = args.first() else {
        println!("usage: print_kernel KERNEL [DEGREE]; kernels:");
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
        Some(d) => {
            let degree: u32 = d
                .parse()
                .map_err(|_| anyhow::anyhow!("DEGREE: expected 1 to 32"))?;
            if !(1..=surfcast_gpu::layout::MAX_DEGREE).contains(&degree) {
                anyhow::bail!("DEGREE: expected 1 to 32");
            }
            kernel.source_for_degree(degree)
        }
        None => kernel.source(),
    };
    println!("{source}");
    Ok(())
}

//! Per-pass GPU times against the CPU renderer for a few gallery scenes, after warm-up.
//!
//! `cargo run --release -p surfcast-examples --example gpu_passes -- [SIZE] [SCENE...]`
//! prints the median of 5 frames per pass. The criterion benchmark `gpu_frame` measures the
//! same with statistics; this is the quick look.

use std::time::Instant;

use anyhow::Context as _;
use surfcast_core::{gallery, render_cpu};
use surfcast_gpu::{Context, Renderer, RendererOptions};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let size: u32 = args.next().map_or(Ok(512), |s| s.parse()).context("SIZE")?;
    let mut names: Vec<String> = args.collect();
    if names.is_empty() {
        names = ["sphere", "torus", "barth_sextic", "chmutov_octic"]
            .map(String::from)
            .to_vec();
    }
    let context = Context::new()?;
    println!("adapter: {}", context.adapter_description());
    for specialize_degree in [true, false] {
        let renderer = Renderer::new(
            &context,
            RendererOptions {
                specialize_degree,
                ..Default::default()
            },
        )?;
        println!("specialize_degree = {specialize_degree}");
        for name in &names {
            let mut scene = gallery::scene(name)?;
            scene.width = size;
            scene.height = size;
            renderer.render(&scene)?; // warm-up: pipeline compilation
            let mut passes: Vec<(&str, Vec<f64>)> = Vec::new();
            let mut gpu = Vec::new();
            for _ in 0..5 {
                let t = Instant::now();
                let frame = renderer.render(&scene)?;
                gpu.push(t.elapsed().as_secs_f64() * 1e3);
                for s in &frame.timings {
                    match passes.iter_mut().find(|(p, _)| *p == s.stage) {
                        Some((_, v)) => v.push(s.seconds * 1e3),
                        None => passes.push((s.stage, vec![s.seconds * 1e3])),
                    }
                }
            }
            let mut cpu = Vec::new();
            for _ in 0..3 {
                let t = Instant::now();
                render_cpu(&scene)?;
                cpu.push(t.elapsed().as_secs_f64() * 1e3);
            }
            let (g, c) = (median(gpu), median(cpu));
            let split: Vec<String> = passes
                .into_iter()
                .map(|(p, v)| format!("{p} {:.2}", median(v)))
                .collect();
            println!(
                "  {name} {size}x{size}: gpu {g:.1} ms, cpu {c:.1} ms, cpu/gpu {:.2}; {}",
                c / g,
                split.join(", ")
            );
        }
    }
    Ok(())
}

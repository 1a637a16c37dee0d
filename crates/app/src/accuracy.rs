//! `surfcast accuracy`: what each accuracy dial costs in time, for given scenes and views.
//!
//! For every scene the sweep renders a high-accuracy reference (CPU, f64, knot insertion at
//! 1e-14 in w; see `surfcast_core::accuracy`), checks it against an independent double-double
//! scan on a subset of rays, and then renders every configuration of the dials: backend and
//! precision (GPU f32, GPU f32 with the f64 polish, CPU f64), root finder, tolerance, iteration
//! cap and marching steps. Each configuration's time is the median of several frames after
//! one warm-up; its error is measured against the reference. Outputs, all in `--out`:
//! `results.csv`, `report.md`, `plots/<scene>.png` (error against time, one curve per method,
//! the Pareto front marked) and `heatmaps/<scene>_worst.png` (per-pixel error of the worst
//! configuration).

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, bail};
use clap::Args;
use surfcast_core::accuracy::{self, ErrorStats};
use surfcast_core::roots::{RootFinder, RootSettings};
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{Frame, gallery, render_cpu};
use surfcast_gpu::{Context, Renderer, RendererOptions};

#[derive(Args, Debug)]
pub struct AccuracyArgs {
    /// Gallery scene names or scene files (default: every gallery surface).
    scenes: Vec<String>,
    /// Output directory.
    #[arg(long, default_value = "accuracy", value_name = "DIR")]
    out: PathBuf,
    /// Image width and height in pixels (default 96; 256 with --large).
    #[arg(long, value_name = "N")]
    size: Option<u32>,
    /// A larger image (256×256): slower, resolves thinner features.
    #[arg(long)]
    large: bool,
    /// Timed frames per configuration, after one warm-up.
    #[arg(long, default_value_t = 3, value_name = "N")]
    runs: u32,
    /// A handful of configurations only (a smoke test).
    #[arg(long)]
    quick: bool,
    /// CPU configurations only (no GPU).
    #[arg(long)]
    cpu_only: bool,
}

/// Where and how precisely a configuration renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Precision {
    GpuF32,
    /// f32 roots polished by Newton steps in f64 (needs `SHADER_F64`).
    GpuF64Polish,
    CpuF64,
}

impl Precision {
    fn name(self) -> &'static str {
        match self {
            Precision::GpuF32 => "gpu f32",
            Precision::GpuF64Polish => "gpu f32+f64 polish",
            Precision::CpuF64 => "cpu f64",
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Config {
    precision: Precision,
    settings: RootSettings,
}

impl Config {
    /// The curve a configuration belongs to: precision and finder.
    fn method(&self) -> String {
        format!("{} {}", self.precision.name(), self.settings.finder.name())
    }

    /// The dial that varies along a curve.
    fn dial(&self) -> String {
        let s = &self.settings;
        match s.finder {
            RootFinder::SignMarching => format!("{} steps", s.marching_steps),
            _ if s.max_iterations < RootSettings::default().max_iterations => {
                format!("tol {:.0e}, cap {}", s.tolerance, s.max_iterations)
            }
            _ => format!("tol {:.0e}", s.tolerance),
        }
    }
}

/// The configurations of the sweep.
fn configs(gpu: bool, f64_polish: bool, quick: bool) -> Vec<Config> {
    let settings = |finder, tolerance, max_iterations, marching_steps| RootSettings {
        finder,
        tolerance,
        max_iterations,
        marching_steps,
    };
    let cap = RootSettings::default().max_iterations;
    let exact = [
        RootFinder::KnotInsertion,
        RootFinder::BezierSubdivision,
        RootFinder::Hybrid,
    ];
    let mut out = Vec::new();
    let mut precisions = Vec::new();
    if gpu {
        precisions.push(Precision::GpuF32);
        if f64_polish {
            precisions.push(Precision::GpuF64Polish);
        }
    }
    precisions.push(Precision::CpuF64);
    for &precision in &precisions {
        let tolerances: &[f64] = match (precision, quick) {
            (_, true) => &[1e-4],
            (Precision::CpuF64, false) => &[1e-4, 1e-7, 1e-10],
            _ => &[1e-3, 1e-4, 1e-5, 1e-6],
        };
        let finders: &[RootFinder] = if quick { &exact[..1] } else { &exact };
        for &finder in finders {
            for &tolerance in tolerances {
                out.push(Config {
                    precision,
                    settings: settings(finder, tolerance, cap, 64),
                });
            }
        }
        let steps: &[u32] = match (precision, quick) {
            (_, true) => &[64],
            (Precision::CpuF64, false) => &[64, 1024],
            _ => &[16, 64, 256, 1024],
        };
        for &n in steps {
            out.push(Config {
                precision,
                settings: settings(RootFinder::SignMarching, 1e-6, cap, n),
            });
        }
        if precision == Precision::GpuF32 && !quick {
            for cap in [4, 16] {
                out.push(Config {
                    precision,
                    settings: settings(RootFinder::KnotInsertion, 1e-6, cap, 64),
                });
            }
        }
    }
    out
}

/// One configuration's measurements on one scene.
struct Row {
    scene: String,
    degree: u32,
    config: Config,
    median_ms: f64,
    stats: ErrorStats,
}

impl Row {
    /// The error the plots and the Pareto front use: depth p99 plus the mask disagreement as a
    /// fraction (a wrong hit/miss counts like a depth error of the whole range).
    fn error(&self) -> f64 {
        self.stats.depth_p99 + self.stats.mask_percent / 100.0
    }
}

/// Indices of the Pareto-optimal rows (no other row is both faster and more accurate).
fn pareto(rows: &[&Row]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| {
        rows[a]
            .median_ms
            .total_cmp(&rows[b].median_ms)
            .then(rows[a].error().total_cmp(&rows[b].error()))
    });
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for i in order {
        if rows[i].error() < best {
            best = rows[i].error();
            front.push(i);
        }
    }
    front
}

fn load(name: &str) -> anyhow::Result<(String, SceneDescription)> {
    if gallery::source(name).is_some() {
        return Ok((name.to_string(), gallery::description(name)?));
    }
    let path = Path::new(name);
    let d = SceneDescription::from_file(path)?;
    let stem = path
        .file_stem()
        .map_or_else(|| name.to_string(), |s| s.to_string_lossy().into_owned());
    Ok((stem, d))
}

/// Writes `bytes` to `path`, complete or not at all.
fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    Ok(surfcast_core::output::write_bytes_atomically(path, bytes)?)
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// Renders `scene` under `config`: the warm-up frame and the median time of `runs` more.
fn measure(
    scene: &Scene,
    config: &Config,
    renderers: &[Option<Renderer>; 2],
    runs: u32,
) -> anyhow::Result<(Frame, f64)> {
    // Named, so that the GPU runs the configuration's finder (not its default search).
    let s = scene.with_root_settings(config.settings);
    let render = || -> anyhow::Result<Frame> {
        Ok(match config.precision {
            Precision::CpuF64 => render_cpu(&s)?,
            Precision::GpuF32 => renderers[0]
                .as_ref()
                .context("no GPU renderer")?
                .render(&s)?,
            Precision::GpuF64Polish => renderers[1]
                .as_ref()
                .context("no f64 GPU renderer")?
                .render(&s)?,
        })
    };
    let frame = render()?;
    let mut times = Vec::new();
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        render()?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((frame, median(times)))
}

/// Per-scene facts for the report: the reference's cross-check and the view frustum form's
/// conditioning.
struct SceneFacts {
    name: String,
    degree: u32,
    check: accuracy::CrossCheck,
    nodes: accuracy::NodeStudy,
    form_f32_gap: f64,
    hit_percent: f64,
}

pub fn run(args: AccuracyArgs, out: &mut impl Write) -> anyhow::Result<()> {
    let size = args.size.unwrap_or(if args.large { 256 } else { 96 });
    if !(8..=1024).contains(&size) {
        bail!("--size {size}: it must lie in 8..=1024");
    }
    let names: Vec<String> = if args.scenes.is_empty() {
        gallery::names().map(str::to_string).collect()
    } else {
        args.scenes.clone()
    };
    let scenes = names
        .iter()
        .map(|n| load(n))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (renderers, adapter) = if args.cpu_only {
        ([None, None], "none (--cpu-only)".to_string())
    } else {
        match Context::new() {
            Ok(ctx) => {
                let plain = RendererOptions {
                    polish: false,
                    ..RendererOptions::gpu_only()
                };
                let f32_only = Renderer::new(&ctx, plain)?;
                let polished = ctx
                    .has_f64()
                    .then(|| Renderer::new(&ctx, RendererOptions::gpu_only()))
                    .transpose()?;
                ([Some(f32_only), polished], ctx.adapter_description())
            }
            Err(e) => {
                eprintln!("warning: no GPU ({e}); measuring the CPU configurations only");
                ([None, None], "none".to_string())
            }
        }
    };
    let configs = configs(renderers[0].is_some(), renderers[1].is_some(), args.quick);
    std::fs::create_dir_all(args.out.join("plots"))
        .and_then(|_| std::fs::create_dir_all(args.out.join("heatmaps")))
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    writeln!(
        out,
        "accuracy: {} scenes × {} configurations at {size}×{size}, {} timed runs each; GPU: {adapter}",
        scenes.len(),
        configs.len(),
        args.runs
    )?;
    let bar = indicatif::ProgressBar::new((scenes.len() * configs.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} configurations, {elapsed} elapsed, ~{eta} left  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if crate::progress::quiet() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut facts = Vec::new();
    for (name, mut d) in scenes {
        d.image.width = Some(size);
        d.image.height = Some(size);
        let scene = Scene::new(d, &name)?;
        let frustum = scene.frustum()?;
        bar.set_message(format!("{name}: reference"));
        if bar.is_hidden() {
            writeln!(out, "  {name} (degree {})", scene.degree())?;
        }
        let reference = render_cpu(&accuracy::reference_scene(&scene))?;
        facts.push(SceneFacts {
            name: name.clone(),
            degree: scene.degree(),
            check: accuracy::cross_check(&scene, (size / 24).max(1)),
            nodes: accuracy::node_study(&scene.polynomial, &frustum),
            form_f32_gap: accuracy::form_f32_difference(&scene.polynomial, &frustum),
            hit_percent: 100.0 * reference.hit_fraction(),
        });
        let mut worst: Option<(f64, Frame, String)> = None;
        for config in &configs {
            bar.set_message(format!("{name}: {} {}", config.method(), config.dial()));
            let (frame, median_ms) = measure(&scene, config, &renderers, args.runs)?;
            let stats = accuracy::compare(&frame, &reference, &frustum);
            let row = Row {
                scene: name.clone(),
                degree: scene.degree(),
                config: *config,
                median_ms,
                stats,
            };
            if worst.as_ref().is_none_or(|(e, _, _)| row.error() > *e) {
                worst = Some((
                    row.error(),
                    frame,
                    format!("{} {}", config.method(), config.dial()),
                ));
            }
            rows.push(row);
            bar.inc(1);
        }
        let scene_rows: Vec<&Row> = rows.iter().filter(|r| r.scene == name).collect();
        plot(
            &args.out.join("plots").join(format!("{name}.png")),
            &name,
            &scene_rows,
        )?;
        if let Some((_, frame, what)) = worst {
            let mut image = Frame::new(frame.width, frame.height, [0, 0, 0, 255]);
            image.rgba = accuracy::error_image(&frame, &reference, &frustum);
            let path = args.out.join("heatmaps").join(format!("{name}_worst.png"));
            image.write_png(&path)?;
            let line = format!("{name}: worst configuration {what} → {}", path.display());
            if bar.is_hidden() {
                writeln!(out, "    {line}")?;
            } else {
                bar.println(line);
            }
        }
    }
    bar.finish_and_clear();
    write_atomic(&args.out.join("results.csv"), csv(&rows).as_bytes())?;
    let report = report(&rows, &facts, &adapter, size, args.runs);
    write_atomic(&args.out.join("report.md"), report.as_bytes())?;
    writeln!(
        out,
        "wrote {}/results.csv, report.md, plots/ and heatmaps/ ({} rows)",
        args.out.display(),
        rows.len()
    )?;
    Ok(())
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,degree,precision,finder,tolerance,max_iterations,marching_steps,median_ms,mask_percent,depth_p50,depth_p99,depth_max,iterations_mean,iterations_p99\n",
    );
    for r in rows {
        let c = &r.config.settings;
        let _ = writeln!(
            s,
            "{},{},{},{},{:e},{},{},{:.3},{:.4},{:.3e},{:.3e},{:.3e},{:.2},{}",
            r.scene,
            r.degree,
            r.config.precision.name(),
            c.finder.name(),
            c.tolerance,
            c.max_iterations,
            c.marching_steps,
            r.median_ms,
            r.stats.mask_percent,
            r.stats.depth_p50,
            r.stats.depth_p99,
            r.stats.depth_max,
            r.stats.iterations_mean,
            r.stats.iterations_p99
        );
    }
    s
}

fn report(rows: &[Row], facts: &[SceneFacts], adapter: &str, size: u32, runs: u32) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# What accuracy costs\n");
    let _ = writeln!(
        s,
        "{size}×{size} pixels per scene; time = median of {runs} frames after a warm-up (wall \
         clock, including the frustum form and readback); GPU adapter: {adapter}. Error against \
         the reference (CPU f64, knot insertion at 1e-14 in w): mask = % of pixels hit by only \
         one; depth = |ΔZ|/(z_far − z_near) over pixels both hit (depth is stored in f32, so \
         about 6e-8 is the floor). \"error\" = depth p99 + mask fraction.\n"
    );
    let _ = writeln!(s, "## Summary: Pareto-optimal configurations per scene\n");
    let _ = writeln!(
        s,
        "| scene | d | fastest with depth p99 ≤ 1e-4 and mask ≤ 0.5% | ms | most accurate | ms | error | Pareto front (fast → accurate) | Pareto front of the GPU configurations |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for f in facts {
        let scene_rows: Vec<&Row> = rows.iter().filter(|r| r.scene == f.name).collect();
        if scene_rows.is_empty() {
            continue;
        }
        let label = |r: &Row| format!("{} {}", r.config.method(), r.config.dial());
        let good = scene_rows
            .iter()
            .filter(|r| r.stats.depth_p99 <= 1e-4 && r.stats.mask_percent <= 0.5)
            .min_by(|a, b| a.median_ms.total_cmp(&b.median_ms));
        let best = scene_rows
            .iter()
            .min_by(|a, b| a.error().total_cmp(&b.error()))
            .expect("non-empty");
        let front_of = |rows: &[&Row]| -> String {
            let list: Vec<String> = pareto(rows)
                .into_iter()
                .map(|i| {
                    let r = rows[i];
                    format!("{} ({:.1} ms, {:.1e})", label(r), r.median_ms, r.error())
                })
                .collect();
            if list.is_empty() {
                "—".into()
            } else {
                list.join("; ")
            }
        };
        let gpu_rows: Vec<&Row> = scene_rows
            .iter()
            .copied()
            .filter(|r| r.config.precision != Precision::CpuF64)
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.1} | {:.1e} | {} | {} |",
            f.name,
            f.degree,
            good.map_or("none".into(), |r| label(r)),
            good.map_or("—".into(), |r| format!("{:.1}", r.median_ms)),
            label(best),
            best.median_ms,
            best.error(),
            front_of(&scene_rows),
            front_of(&gpu_rows)
        );
    }
    let _ = writeln!(s, "\n## How far the reference is trusted\n");
    let _ = writeln!(
        s,
        "Every few pixels, the reference's f64 root is compared with an independent one: f \
         itself evaluated in double-double along the ray at 4096 points of the clip interval, \
         the first sign change bisected to 1e-15.\n"
    );
    let _ = writeln!(
        s,
        "| scene | hit % | rays checked | both hit | max \\|Δw\\| | both miss | scan too coarse, reference root confirmed by a sign change within ±1e-12 | disagree |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for f in facts {
        let c = &f.check;
        let _ = writeln!(
            s,
            "| {} | {:.1} | {} | {} | {:.1e} | {} | {} | {} |",
            f.name,
            f.hit_percent,
            c.rays,
            c.both_hit,
            c.max_dw,
            c.both_miss,
            c.confirmed_by_bracket,
            c.disagree
        );
    }
    let _ = writeln!(s, "\n## The view frustum form: nodes and precision\n");
    let _ = writeln!(
        s,
        "κ∞(Ω) of the collocation matrix at Chebyshev and equispaced nodes, the error of G by \
         interpolation against the independent power-basis composition (relative to max|g|), \
         and how far G computed in f32 is from G computed in f64 and rounded to f32.\n"
    );
    let _ = writeln!(
        s,
        "| scene | d | κ Chebyshev | κ equispaced | G error Chebyshev | G error equispaced | G in f32 vs f64→f32 |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for f in facts {
        let n = &f.nodes;
        let _ = writeln!(
            s,
            "| {} | {} | {:.2e} | {:.2e} | {:.1e} | {:.1e} | {:.1e} |",
            f.name,
            f.degree,
            n.chebyshev_condition,
            n.equispaced_condition,
            n.chebyshev_error,
            n.equispaced_error,
            f.form_f32_gap
        );
    }
    let _ = writeln!(s, "\n## Every configuration\n");
    let _ = writeln!(
        s,
        "| scene | method | dial | ms | mask % | depth p50 | depth p99 | depth max | iterations mean | p99 |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.3} | {:.1e} | {:.1e} | {:.1e} | {:.1} | {} |",
            r.scene,
            r.config.method(),
            r.config.dial(),
            r.median_ms,
            r.stats.mask_percent,
            r.stats.depth_p50,
            r.stats.depth_p99,
            r.stats.depth_max,
            r.stats.iterations_mean,
            r.stats.iterations_p99
        );
    }
    s
}

/// Error against time on log axes, one curve per method, the Pareto front in black.
fn plot(path: &Path, name: &str, rows: &[&Row]) -> anyhow::Result<()> {
    use plotters::prelude::*;
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        // Bundled with egui; the plot needs no system fonts.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
    let (w, h) = (900u32, 600u32);
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    let floor = 1e-9;
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        let draw = || -> Result<(), Box<dyn std::error::Error + '_>> {
            root.fill(&WHITE)?;
            let (t0, t1) = rows.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
                (a.min(r.median_ms), b.max(r.median_ms))
            });
            let e1 = rows.iter().map(|r| r.error()).fold(floor, f64::max);
            let mut chart = ChartBuilder::on(&root)
                .caption(format!("{name}: error against time"), ("sans-serif", 24))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    (t0 * 0.8..t1 * 1.25).log_scale(),
                    (floor * 0.5..e1 * 2.0).log_scale(),
                )?;
            chart
                .configure_mesh()
                .x_desc("median frame time, ms")
                .y_desc("depth p99 + mask fraction (0 plotted at 1e-9)")
                .y_label_formatter(&|y| format!("{y:.0e}"))
                .x_labels(6)
                .x_label_formatter(&|x| {
                    if *x >= 10.0 {
                        format!("{x:.0}")
                    } else {
                        format!("{x:.1}")
                    }
                })
                .label_style(("sans-serif", 14))
                .draw()?;
            let mut methods: Vec<String> = rows.iter().map(|r| r.config.method()).collect();
            methods.dedup();
            methods.sort();
            methods.dedup();
            for (k, method) in methods.iter().enumerate() {
                let color = Palette99::pick(k).to_rgba();
                let mut points: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| &r.config.method() == method)
                    .map(|r| (r.median_ms, r.error().max(floor)))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart
                    .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))?
                    .label(method.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
            }
            let front: Vec<(f64, f64)> = pareto(rows)
                .into_iter()
                .map(|i| (rows[i].median_ms, rows[i].error().max(floor)))
                .collect();
            chart
                .draw_series(LineSeries::new(front.clone(), BLACK.stroke_width(1)))?
                .label("Pareto front")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
            chart.draw_series(
                front
                    .iter()
                    .map(|&p| Circle::new(p, 8, BLACK.stroke_width(2))),
            )?;
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| anyhow::anyhow!("plot {}: {e}", path.display()))?;
    }
    let mut frame = Frame::new(w, h, [255, 255, 255, 255]);
    for (px, rgb) in frame.rgba.chunks_mut(4).zip(buffer.chunks(3)) {
        px[..3].copy_from_slice(rgb);
    }
    frame.write_png(path)?;
    Ok(())
}

//! surfcast side by side with surf and POV-Ray on the same machine, in one run: each gallery
//! scene (or those named) rendered by all three with the same camera, clip sphere and size;
//! prints each renderer's time, the ratios and the hit-mask agreement (IoU).
//!
//! ```sh
//! apt-get install surf-alggeo povray        # the peers (surf-alggeo-nox runs headless)
//! cargo build --release -p surfcast-cli
//! cargo run --release -p surfcast-benches --example compare_peers -- [--size 512] [--rounds 5] [--gpu] [NAME ...]
//! ```
//!
//! Times, all wall clock on this machine. surfcast *cold* is the whole `surfcast render`
//! process with the default backend (`auto`: the GPU on hardware, else the CPU fast path), as
//! a new user runs it; surf is the whole `surf-alggeo-nox -q` process (one core: surf has no
//! threads). The two run alternately (surfcast, surf, surfcast, surf, …), 5 each
//! (`--rounds`), and each figure is the median. surfcast *warm* is the median of as many
//! frames in this process, on the backend `auto` chose, after one warm-up frame: one frame a
//! round, right after that round's surf process, so that the warm frames and surf see the
//! same load of a shared host (timed in one burst before the processes, a run's warm frames
//! saw one moment's load: on a shared 2-core host the Barth sextic's warm median went from
//! 8.8 to 11.7 ms between runs a minute apart while surf's stayed at 63–65 ms). On the CPU
//! it is given for the f32 and the f64 search too (`--cpu-precision`; the default picks per
//! view), each a frame a round in the same way.
//! POV-Ray is its own "Trace Time" (both cores) and its whole process, median of 3. The
//! ratios are surf's time over surfcast's; the ratios of the minima follow in parentheses.
//! A shared host's noise only ever adds time, so the minima say what the work takes when
//! nothing else runs, and the medians what a user sees. The peers' scene files come from
//! `surfcast_core::peers` (see its docs for the mapping); the POV-Ray surface is flat white
//! on black and surf's background is black, so their masks are "not black".
//!
//! `--gpu` adds the GPU kernels on whatever adapter there is, a software one (lavapipe)
//! included, which `auto` passes over: the whole `surfcast render --backend gpu` process, in
//! the same alternation (surfcast, surf, surfcast --backend gpu, …), and its warm frame
//! (`RendererOptions::default()`, with its automatic f64 fallback, as the CLI runs it).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context as _, bail};
use surfcast_core::packet::{self, FastOptions, Precision};
use surfcast_core::{Frame, FrameBuffers, Scene, gallery, peers};
use surfcast_gpu::{AutoBackend, Renderer, RendererOptions};

/// The median and the minimum of some times.
#[derive(Clone, Copy)]
struct Times {
    median: f64,
    min: f64,
}

fn times(mut v: Vec<f64>) -> Times {
    v.sort_by(f64::total_cmp);
    Times {
        median: v[v.len() / 2],
        min: v[0],
    }
}

fn median(v: Vec<f64>) -> f64 {
    times(v).median
}

/// Wall time of `cmd` in ms and its output; an error if it fails.
fn timed(cmd: &mut Command) -> anyhow::Result<(f64, std::process::Output)> {
    let t = Instant::now();
    let out = cmd.output().with_context(|| format!("running {cmd:?}"))?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    if !out.status.success() {
        bail!(
            "{cmd:?} failed: {}",
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        );
    }
    Ok((ms, out))
}

fn installed(program: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {program} >/dev/null"))
        .status()
        .is_ok_and(|s| s.success())
}

/// The not-black pixels of a binary PPM (P6, 8 bits).
fn ppm_mask(path: &Path) -> anyhow::Result<Vec<bool>> {
    let data = std::fs::read(path)?;
    let mut fields = Vec::new();
    let mut i = 0;
    while fields.len() < 4 {
        while data[i].is_ascii_whitespace() {
            i += 1;
        }
        let start = i;
        while !data[i].is_ascii_whitespace() {
            i += 1;
        }
        fields.push(String::from_utf8_lossy(&data[start..i]).into_owned());
    }
    if fields[0] != "P6" || fields[3] != "255" {
        bail!("{}: not an 8-bit P6 PPM", path.display());
    }
    let pixels = &data[i + 1..];
    Ok(pixels.chunks(3).map(|p| p != [0, 0, 0]).collect())
}

fn png_mask(path: &Path) -> anyhow::Result<Vec<bool>> {
    let image = image::open(path)?.to_rgb8();
    Ok(image.pixels().map(|p| p.0 != [0, 0, 0]).collect())
}

fn iou(a: &[bool], b: &[bool]) -> f64 {
    let both = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let either = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    if either == 0 {
        1.0
    } else {
        both as f64 / either as f64
    }
}

/// "Trace Time: ... (1.234 seconds)" from POV-Ray's statistics, in ms.
fn povray_trace_ms(text: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.contains("Trace Time"))?;
    let inside = line.split('(').nth(1)?.split_whitespace().next()?;
    Some(inside.parse::<f64>().ok()? * 1e3)
}

struct Row {
    name: String,
    degree: u32,
    /// Warm frame ms: the default, and on the CPU the f32 and f64 searches.
    warm: Times,
    warm_f32_f64: Option<(f64, f64)>,
    cold: Times,
    /// surf's process and the IoU of the masks.
    surf: Option<(Times, f64)>,
    povray: Option<(f64, f64, f64)>,
    /// With `--gpu`: the `--backend gpu` process and warm frame, ms.
    gpu: Option<(f64, f64)>,
}

/// Warm frames of one renderer in this process, timed one at a time (one a round of the
/// alternation with the processes), after a warm-up frame.
struct Warm<'a> {
    render: Box<dyn Fn() -> anyhow::Result<Frame> + 'a>,
    ms: Vec<f64>,
}

impl<'a> Warm<'a> {
    /// The renderer and its warm-up frame.
    fn new(render: impl Fn() -> anyhow::Result<Frame> + 'a) -> anyhow::Result<(Warm<'a>, Frame)> {
        let first = render()?;
        let warm = Warm {
            render: Box::new(render),
            ms: Vec::new(),
        };
        Ok((warm, first))
    }

    fn frame(&mut self) -> anyhow::Result<()> {
        let t = Instant::now();
        (self.render)()?;
        self.ms.push(t.elapsed().as_secs_f64() * 1e3);
        Ok(())
    }

    fn times(self) -> Times {
        times(self.ms)
    }
}

fn main() -> anyhow::Result<()> {
    let mut size = 512u32;
    let mut rounds = 5usize;
    let mut names: Vec<String> = Vec::new();
    let mut with_gpu = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--gpu" {
            with_gpu = true;
        } else if a == "--size" {
            size = args.next().context("--size N")?.parse()?;
        } else if a == "--rounds" {
            rounds = args.next().context("--rounds N")?.parse()?;
            if rounds == 0 {
                bail!("--rounds must be at least 1");
            }
        } else if !a.starts_with('-') {
            names.push(a);
        }
    }
    if names.is_empty() {
        names = gallery::names().map(str::to_string).collect();
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let surfcast = root.join("target/release/surfcast");
    if !surfcast.exists() {
        bail!("build the CLI first: cargo build --release -p surfcast-cli");
    }
    let dir = root.join("target/compare-peers");
    std::fs::create_dir_all(&dir)?;
    let has_surf = installed("surf-alggeo-nox");
    let has_povray = installed("povray");
    if !has_surf || !has_povray {
        eprintln!(
            "missing peers (apt-get install surf-alggeo povray): surf {has_surf}, povray {has_povray}"
        );
    }
    let gpu = match surfcast_gpu::auto_backend() {
        AutoBackend::Gpu(context) => {
            println!(
                "surfcast on gpu: {}; {size}x{size}; surf 1 core, POV-Ray both cores",
                context.adapter_description()
            );
            Some(Renderer::new(&context, RendererOptions::default())?)
        }
        AutoBackend::Cpu { reason } => {
            println!(
                "surfcast on cpu ({} cores; {reason}); {size}x{size}; surf 1 core, POV-Ray both cores",
                std::thread::available_parallelism().map_or(1, |n| n.get())
            );
            None
        }
    };
    let forced_gpu = if with_gpu {
        let context = surfcast_gpu::Context::new().context("--gpu: no adapter")?;
        println!("--gpu: kernels on {}", context.adapter_description());
        Some(Renderer::new(&context, RendererOptions::default())?)
    } else {
        None
    };
    for name in &names {
        let scene: Scene = gallery::scene(name)?.with_size(size, size)?;
        // The buffers `surfcast render` fills when it writes only a PNG.
        let with = |precision| FastOptions {
            precision,
            level: None,
            buffers: FrameBuffers::IMAGE,
        };
        let cpu = |precision| {
            let options = with(precision);
            let scene = &scene;
            move || Ok(packet::render_fast_with(scene, &options)?.frame)
        };
        // The peers' masks are compared with the warm-up frame's.
        let (mut warm, frame) = match &gpu {
            Some(renderer) => Warm::new(|| Ok(renderer.render(&scene)?))?,
            None => Warm::new(cpu(Precision::Auto))?,
        };
        let mut warm_f32_f64 = match &gpu {
            Some(_) => None,
            None => Some((
                Warm::new(cpu(Precision::F32))?.0,
                Warm::new(cpu(Precision::F64))?.0,
            )),
        };
        let mut gpu_warm = match &forced_gpu {
            Some(renderer) => Some(Warm::new(|| Ok(renderer.render(&scene)?))?.0),
            None => None,
        };
        let ours: Vec<bool> = frame.flags.iter().map(|f| f.hit()).collect();
        if std::env::var_os("SURFCAST_PEERS_DEBUG").is_some() {
            let reference = surfcast_core::render_cpu(&scene)?;
            let theirs: Vec<bool> = reference.flags.iter().map(|f| f.hit()).collect();
            let differ = ours.iter().zip(&theirs).filter(|(a, b)| a != b).count();
            eprintln!("{name}: {differ} pixels differ from the f64 reference's mask");
        }
        let png = dir.join(format!("{name}.surfcast.png"));
        let ppm = dir.join(format!("{name}.surf.ppm"));
        let pic = dir.join(format!("{name}.pic"));
        if has_surf {
            std::fs::write(
                &pic,
                peers::surf_script(&scene, &ppm.display().to_string())?,
            )?;
        }
        // Alternating: surfcast, surf, [surfcast --backend gpu,] surfcast, surf, ...
        let (mut cold, mut surf_ms, mut gpu_cold) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds {
            let mut cmd = Command::new(&surfcast);
            cmd.args(["render", "--gallery", name, "--size"])
                .arg(format!("{size}x{size}"))
                .arg("-o")
                .arg(&png);
            cold.push(timed(&mut cmd)?.0);
            if has_surf {
                surf_ms.push(timed(Command::new("surf-alggeo-nox").arg("-q").arg(&pic))?.0);
            }
            if forced_gpu.is_some() {
                let mut cmd = Command::new(&surfcast);
                cmd.args(["render", "--backend", "gpu", "--gallery", name, "--size"])
                    .arg(format!("{size}x{size}"))
                    .arg("-o")
                    .arg(dir.join(format!("{name}.surfcast-gpu.png")));
                gpu_cold.push(timed(&mut cmd)?.0);
            }
            warm.frame()?;
            if let Some((f32_search, f64_search)) = &mut warm_f32_f64 {
                f32_search.frame()?;
                f64_search.frame()?;
            }
            if let Some(gpu_warm) = &mut gpu_warm {
                gpu_warm.frame()?;
            }
        }
        let surf = if has_surf {
            Some((times(surf_ms), iou(&ours, &ppm_mask(&ppm)?)))
        } else {
            None
        };
        let povray = if has_povray {
            let pov = dir.join(format!("{name}.pov"));
            let out = dir.join(format!("{name}.povray.png"));
            std::fs::write(&pov, peers::povray_scene(&scene)?)?;
            let mut wall = Vec::new();
            let mut trace = Vec::new();
            for _ in 0..3 {
                let mut cmd = Command::new("povray");
                cmd.arg(format!("+I{}", pov.display()))
                    .arg(format!("+O{}", out.display()))
                    .arg(format!("+W{size}"))
                    .arg(format!("+H{size}"))
                    .args(["-D", "+FN", "-P"]);
                let (ms, output) = timed(&mut cmd)?;
                wall.push(ms);
                let text = String::from_utf8_lossy(&output.stderr).into_owned()
                    + &String::from_utf8_lossy(&output.stdout);
                trace.push(povray_trace_ms(&text).context("POV-Ray printed no Trace Time")?);
            }
            Some((median(trace), median(wall), iou(&ours, &png_mask(&out)?)))
        } else {
            None
        };
        let row = Row {
            name: name.clone(),
            degree: scene.degree(),
            warm: warm.times(),
            warm_f32_f64: warm_f32_f64.map(|(a, b)| (a.times().median, b.times().median)),
            cold: times(cold),
            surf,
            povray,
            gpu: gpu_warm.map(|warm| (median(gpu_cold), warm.times().median)),
        };
        print_row(&row);
    }
    Ok(())
}

fn print_row(r: &Row) {
    let surf = r.surf.map_or("   (no surf)".to_string(), |(ms, iou)| {
        format!(
            "surf {:7.1} ms  cold ×{:5.2} (min ×{:5.2})  warm ×{:5.2} (min ×{:5.2})  IoU {iou:.4}",
            ms.median,
            ms.median / r.cold.median,
            ms.min / r.cold.min,
            ms.median / r.warm.median,
            ms.min / r.warm.min
        )
    });
    let povray = r
        .povray
        .map_or("(no POV-Ray)".to_string(), |(trace, wall, iou)| {
            format!(
                "POV-Ray trace {trace:8.1} ms (process {wall:7.1})  ×{:6.1}  IoU {iou:.4}",
                trace / r.warm.median
            )
        });
    let split = r.warm_f32_f64.map_or(String::new(), |(a, b)| {
        format!(" (f32 {a:6.1}, f64 {b:6.1})")
    });
    let gpu = r.gpu.map_or(String::new(), |(cold, warm)| {
        let ratio = |ms: f64| {
            r.surf.map_or(String::new(), |(surf, _)| {
                format!(" ×{:5.2}", surf.median / ms)
            })
        };
        format!(
            "  |  gpu cold {cold:7.1} ms{}  warm {warm:7.1} ms{}",
            ratio(cold),
            ratio(warm)
        )
    });
    println!(
        "{:18} d{:<2}  surfcast cold {:7.1} ms  warm {:7.1} ms{split}  |  {surf}  |  {povray}{gpu}",
        r.name, r.degree, r.cold.median, r.warm.median
    );
}

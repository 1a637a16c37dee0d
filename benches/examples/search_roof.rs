//! The CPU fast path's packet search against the core's f32 FMA roof, per gallery surface:
//! each scene rendered at 512² on one thread (`FrameBuffers::IMAGE`, as `surfcast render`
//! does), the frame whose search stage was fastest of 7 kept.
//!
//! ```sh
//! cargo run --release -p surfcast-benches --example search_roof -- [--size 512] [--mhz MHZ] [NAME ...]
//! ```
//!
//! *Operations*: the lane-steps the search executed ([`PacketCounts::search_lane_steps`]:
//! per packet, its loop's iterations times its lanes, lanes already done included, since they
//! execute too) times [`search::ops_per_lane_step`], which counts every compare, select and
//! mask operation of a step as 1 and an FMA as 2. *Live*: the share of those lane-steps whose
//! lane was still searching (the rest is divergence within packets). The search time is the
//! frame's `roots` stage: its share of the fused part's wall time on one thread, which also
//! holds a share of the untimed bookkeeping, so the rate is if anything understated. *Roof*:
//! two vector FMA pipes (AVX2 and NEON: 8 f32 lanes, 2 flops each, so 32 flops a cycle;
//! AVX-512: 64; f64 half of those) at the clock `/proc/cpuinfo` reports (or `--mhz`).
//!
//! [`PacketCounts::search_lane_steps`]: surfcast_core::packet::PacketCounts::search_lane_steps
//! [`search::ops_per_lane_step`]: surfcast_core::packet::search::ops_per_lane_step

use anyhow::{Context as _, bail};
use surfcast_core::packet::{self, FastOptions, FastPath, SimdLevel, search};
use surfcast_core::{FrameBuffers, gallery};

/// Flops a cycle of a core with two vector FMA pipes at `level`, for the search's float type.
fn roof_flops_per_cycle(level: SimdLevel, f64_search: bool) -> f64 {
    let f32_lanes = match level {
        SimdLevel::Avx512 => 16.0,
        SimdLevel::Avx2 | SimdLevel::Neon => 8.0,
        // SSE2: 4 f32 lanes, and no FMA (a multiply and an add a cycle each).
        SimdLevel::Scalar => 2.0,
    };
    let lanes = if f64_search {
        f32_lanes / 2.0
    } else {
        f32_lanes
    };
    2.0 * lanes * 2.0
}

/// The clock in MHz that `/proc/cpuinfo` gives for the first core.
fn cpuinfo_mhz() -> anyhow::Result<f64> {
    let info = std::fs::read_to_string("/proc/cpuinfo").context("reading /proc/cpuinfo")?;
    let line = info
        .lines()
        .find(|l| l.starts_with("cpu MHz"))
        .context("no `cpu MHz` in /proc/cpuinfo: give --mhz")?;
    let value = line.split(':').nth(1).unwrap_or_default().trim();
    value
        .parse()
        .with_context(|| format!("`{line}` in /proc/cpuinfo"))
}

fn main() -> anyhow::Result<()> {
    let mut size = 512u32;
    let mut mhz = None;
    let mut names = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--size" => size = args.next().context("--size N")?.parse()?,
            "--mhz" => mhz = Some(args.next().context("--mhz MHZ")?.parse::<f64>()?),
            flag if flag.starts_with("--") => bail!("unknown flag {flag}"),
            name => names.push(name.to_string()),
        }
    }
    if names.is_empty() {
        names = gallery::names().map(str::to_string).collect();
    }
    let mhz = match mhz {
        Some(mhz) => mhz,
        None => cpuinfo_mhz()?,
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let options = FastOptions::default().with_buffers(FrameBuffers::IMAGE);
    println!("{size}x{size}, one thread, {mhz:.0} MHz");
    println!(
        "| surface | d | search | search ms | lane-steps | live | ops a lane-step | Gop/s | % of roof |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for name in &names {
        let scene = gallery::scene(name)?.with_size(size, size)?;
        let mut best: Option<(f64, packet::FastFrame)> = None;
        for _ in 0..7 {
            let fast = pool.install(|| packet::render_fast_with(&scene, &options))?;
            let roots = fast
                .frame
                .timings
                .iter()
                .find(|t| t.stage == "roots")
                .map(|t| t.seconds)
                .context("a frame without a roots stage")?;
            if best.as_ref().is_none_or(|(b, _)| roots < *b) {
                best = Some((roots, fast));
            }
        }
        let (seconds, fast) = best.context("no frame")?;
        let FastPath::Packet { f64_search, level } = fast.path else {
            println!(
                "| {name} | {} | reference | – | – | – | – | – | – |",
                scene.degree()
            );
            continue;
        };
        let n = scene.degree() as usize + 1;
        let c = fast.counts;
        let per_step = search::ops_per_lane_step(n);
        let gops = (c.search_lane_steps * per_step) as f64 / seconds / 1e9;
        let roof = roof_flops_per_cycle(level, f64_search) * mhz / 1e3;
        println!(
            "| {name} | {} | {} {level:?} | {:.2} | {:.3e} | {:.0}% | {per_step} | {gops:.1} | {:.1}% |",
            scene.degree(),
            if f64_search { "f64" } else { "f32" },
            seconds * 1e3,
            c.search_lane_steps as f64,
            100.0 * c.live_share(),
            100.0 * gops / roof,
        );
    }
    Ok(())
}

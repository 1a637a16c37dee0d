//! The fast CPU renderer: the stages fused per image row, each ray's search run in packets
//! of rays with their coefficients in SIMD registers.
//!
//! Per frame: the view frustum form G (f64, as everywhere) and the table of B_i(u_p), stored
//! with the column index fastest. Then, per band of `BAND` (8) image rows (rayon over
//! bands), and per row of the band:
//! 1. coefficients: R_ik = Σ_j B_j(v) g_ijk once for the row, then
//!    c_k(p) = Σ_i B_i(u_p) R_ik, (d + 1)² vector multiply-adds per pixel (f64) on values
//!    that stay in the L1 cache;
//! 2. clip interval [w0, w1] per pixel; a ray whose coefficients on [0, 1] share one sign
//!    misses (convex hull), for one pass over d + 1 values; so does one whose coefficients
//!    restricted to [w0, w1] (de Casteljau, f64) share one sign; the rest are normalised to
//!    max |c_k| = 1 and queued;
//! 3. search: the queue in packets of L rays ([`search::search_packet`], exact Bézier
//!    subdivision with the restart on the remainder), in f32 unless f64 is asked for;
//! 4. polish: a piece the f32 search passed over without proving it empty is proved empty
//!    in f64 ([`LaneResult::doubt`](search::LaneResult::doubt)); each hit is refined in f64
//!    on the f64 coefficients by safeguarded Newton within a bracket around the packet's
//!    estimate, which must show a sign change of the f64 polynomial (`polish.rs`, in lanes);
//!    a ray without one, or one the packet search was unsure of or whose doubt f64 could
//!    not lift, is searched again in f64 packets and then by the f64 reference finder
//!    ([`crate::roots::smallest_root`]);
//! 5. shade: the reference's [`render::shade_hit`] (∇f, two-sided Blinn-Phong), a lane of hits
//!    at a time (`gradient.rs`, `shading.rs`), the same bits.
//!
//! No per-pixel buffer outlives its row. The roots agree with the f64 reference renderer's
//! to its tolerance (both converge to the smallest zero where the ray polynomial changes
//! sign); iteration counts are the packet search's (subdivisions) plus the polish's steps.
//!
//! Scenes this path does not cover — shadows, transparency, singular points (effects inside
//! the ray loop), sign marching, degree above [`MAX_PACKET_DEGREE`] — are rendered by the f64
//! reference renderer ([`render::render_cpu`]); [`FastFrame::path`] says which ran.

/// `dispatch(level, kernel)` with `$N` a const of the value `n` (2..=17, the packet
/// kernels' N = d + 1), so that `$kernel` can name `Kernel::<$N>`: one match arm per degree.
macro_rules! dispatch_by_degree {
    ($level:expr, $n:expr, $N:ident => $kernel:expr) => {
        dispatch_by_degree!(@arms $level, $n, $N, $kernel; 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17)
    };
    (@arms $level:expr, $n:expr, $N:ident, $kernel:expr; $($k:literal)*) => {
        match $n {
            $($k => {
                const $N: usize = $k;
                $crate::packet::lanes::dispatch($level, $kernel)
            })*
            _ => unreachable!("degree checked by not_covered"),
        }
    };
}

mod gradient;
pub mod lanes;
mod polish;
pub mod search;
mod shading;

use std::ops::Range;
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

pub use lanes::SimdLevel;
use lanes::{LaneKernel, Real, dispatch};
use polish::polish_rays;
use search::{LaneResult, LaneStatus, search_packet};

use crate::bernstein;
use crate::camera::{Frustum, ViewError};
use crate::frame::{Frame, FrameBuffers, IterationStats, PixelFlags, StageTiming};
use crate::render::{self, ShadedHit};
use crate::roots::{self, RootFinder, RootScratch};
use crate::scene::Scene;
use crate::shade::Material;
use crate::shade::{self, ResolvedLight};
use crate::vff::FrustumForm;

/// The highest degree with a specialised packet kernel; above it the reference renders.
pub const MAX_PACKET_DEGREE: usize = 16;

/// The float type of the packet search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// The search the path takes by default: f32. Its rounding guards (an emptiness decision
    /// must clear the rounding bound, else the lane is unsure or its piece is proved empty
    /// in f64) make it as exact as the f64 search, and it measured faster on every gallery
    /// surface, the Barth decic and the Sarti dodecic included (48 against 56 ms and 53
    /// against 64 ms a 512² frame), where `accuracy::f32_risk`, which models the GPU's f32
    /// coefficient passes, used to send the frame to f64 packets; that estimate (1–3 ms a
    /// frame) is no longer run here. (Before the go-right guard, f32 everywhere broke the
    /// hard case of two spheres 1e-4 apart: depth error 0.65 of the range.)
    #[default]
    Auto,
    F32,
    F64,
}

/// Options of [`render_fast_with`].
#[derive(Clone, Copy, Debug, Default)]
pub struct FastOptions {
    pub precision: Precision,
    /// The instruction set; `None` for the best the CPU has.
    pub level: Option<SimdLevel>,
    /// The optional per-pixel buffers to fill, beside those the scene's passes read
    /// ([`FrameBuffers::needed_by`]); the reference renderer, where it runs, fills all.
    pub buffers: FrameBuffers,
}

impl FastOptions {
    /// These options with `buffers` to fill.
    pub fn with_buffers(self, buffers: FrameBuffers) -> FastOptions {
        FastOptions { buffers, ..self }
    }
}

/// What [`render_fast_with`] ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FastPath {
    /// The packet path, with the search's float type and instruction set.
    Packet { f64_search: bool, level: SimdLevel },
    /// The f64 reference renderer, for a scene the packet path does not cover.
    Reference(&'static str),
}

/// Counts of the packet path's frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PacketCounts {
    /// Rays with a clip interval.
    pub searched: u64,
    /// Of those, rays that needed the packet search (the rest missed by one sign test).
    pub queued: u64,
    /// Rays the packet search was unsure of, searched again in f64.
    pub unsure: u64,
    /// Rays whose f32 search passed over a piece it could not prove empty, and whose
    /// piece f64 then proved empty (those it could not are counted in `unsure`).
    pub doubts_proved: u64,
    /// Hits whose f64 bracket showed no sign change, searched again in f64.
    pub polish_failed: u64,
    /// Of the rays searched again, those the f64 reference finder settled (the rest: f64
    /// packets).
    pub reference: u64,
    /// Lane-steps the first packet search executed: per packet, its loop's iterations (one
    /// more than the most subdivisions of its lanes) times its lanes, the lanes already done
    /// or idle included, since they execute too. Times [`search::ops_per_lane_step`], the
    /// operations it ran.
    pub search_lane_steps: u64,
    /// Of those, the steps of lanes still searching (each lane's subdivisions plus one): the
    /// rest is divergence within packets.
    pub search_live_lane_steps: u64,
}

impl PacketCounts {
    /// The share of the search's lane-steps on lanes still searching (0 with no steps).
    pub fn live_share(&self) -> f64 {
        self.search_live_lane_steps as f64 / self.search_lane_steps.max(1) as f64
    }

    fn merge(&mut self, o: &PacketCounts) {
        self.searched += o.searched;
        self.queued += o.queued;
        self.unsure += o.unsure;
        self.doubts_proved += o.doubts_proved;
        self.polish_failed += o.polish_failed;
        self.reference += o.reference;
        self.search_lane_steps += o.search_lane_steps;
        self.search_live_lane_steps += o.search_live_lane_steps;
    }
}

/// A frame and how the fast renderer made it.
#[derive(Debug)]
pub struct FastFrame {
    pub frame: Frame,
    pub path: FastPath,
    pub counts: PacketCounts,
}

impl FastPath {
    /// "cpu (f32 packets avx512, f64 polish)" or "cpu (f64 reference: shadows)".
    pub fn describe(&self) -> String {
        match self {
            FastPath::Packet { f64_search, level } => {
                let t = if *f64_search { "f64" } else { "f32" };
                format!("cpu ({t} packets {}, f64 polish)", level.name())
            }
            FastPath::Reference(why) => format!("cpu (f64 reference: {why})"),
        }
    }
}

/// Why the packet path does not cover `scene`, if it does not.
pub fn not_covered(scene: &Scene) -> Option<&'static str> {
    if scene.degree() as usize > MAX_PACKET_DEGREE {
        Some("degree above 16")
    } else if scene.degree() < 1 {
        Some("a constant")
    } else if scene.render.finder == RootFinder::SignMarching {
        Some("sign marching")
    } else if scene.lights.iter().any(|l| l.shadows) {
        Some("shadows")
    } else if scene.effects.transparency {
        Some("transparency")
    } else if scene.effects.singularities {
        Some("singular points")
    } else {
        None
    }
}

/// What [`render_fast_with`] runs for `scene` with `options`, without rendering it.
pub fn path_for(scene: &Scene, options: &FastOptions) -> FastPath {
    match not_covered(scene) {
        Some(why) => FastPath::Reference(why),
        None => FastPath::Packet {
            f64_search: options.precision == Precision::F64,
            level: options.level.unwrap_or_else(SimdLevel::detected),
        },
    }
}

/// Renders `scene` on the fast path with the default options.
pub fn render_fast(scene: &Scene) -> Result<Frame, ViewError> {
    render_fast_with(scene, &FastOptions::default()).map(|f| f.frame)
}

/// Renders `scene` on the fast path (or the reference, where the path does not cover it).
pub fn render_fast_with(scene: &Scene, options: &FastOptions) -> Result<FastFrame, ViewError> {
    let (f64_search, level) = match path_for(scene, options) {
        FastPath::Packet { f64_search, level } => (f64_search, level),
        path @ FastPath::Reference(_) => {
            return Ok(FastFrame {
                frame: render::render_cpu(scene)?,
                path,
                counts: PacketCounts::default(),
            });
        }
    };
    let frustum = scene.frustum()?;
    let t0 = Instant::now();
    let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
    let mut timings = vec![StageTiming {
        stage: "frustum_form",
        seconds: t0.elapsed().as_secs_f64(),
    }];
    let buffers = options.buffers.needed_by(scene);
    let (mut frame, counts) = render_rows(scene, &frustum, &form, f64_search, level, buffers);
    timings.append(&mut frame.timings);
    frame.timings = timings;
    render::finish_frame(scene, &frustum, &mut frame);
    Ok(FastFrame {
        frame,
        path: FastPath::Packet { f64_search, level },
        counts,
    })
}

/// Per-row outputs, written straight into the frame's rows.
struct RowOut<'a> {
    rgba: &'a mut [u8],
    depth: &'a mut [f32],
    normal: &'a mut [[f32; 3]],
    iterations: &'a mut [u32],
    flags: &'a mut [PixelFlags],
}

/// Per-thread scratch: the row's coefficients and its queue.
#[derive(Default)]
struct RowScratch {
    /// The row's coefficients: c_k of pixel p at k·S + p, S the [`row_stride`].
    coeffs: Vec<f64>,
    /// Each pixel's clip interval, (NaN, NaN) for none.
    intervals: Vec<(f64, f64)>,
    /// Queued rays: pixel, interval, normalised coefficients on it (a [`Queue`] of the
    /// [`row_stride`]).
    pixels: Vec<(u32, f64, f64)>,
    queue: Vec<f64>,
    tolerance: Vec<f64>,
    results: Vec<LaneResult>,
    /// Per queued ray: the root in w, iterations, converged.
    hits: Vec<(Option<f64>, u32, bool)>,
    /// First split points of the queued rays.
    seed: Vec<f64>,
    /// Pieces of queued rays to prove empty in f64 (queue index, interval in s), and whether
    /// they were.
    doubtful: Vec<(usize, f64, f64)>,
    proved: Vec<bool>,
    /// Hits to polish (queue index, packet answer, tolerance in s) and their answers.
    to_polish: Vec<(usize, LaneResult, f64)>,
    polished: Vec<Option<(f64, u32)>>,
    /// Rays to search again (indices into the queue), and their f64 queue (a [`Queue`] of
    /// the [`row_stride`]).
    retry: Vec<usize>,
    retry_queue: Vec<f64>,
    retry_tolerance: Vec<f64>,
    /// The last row this thread rendered, and its roots per column (NaN for none).
    last_row: Option<usize>,
    roots_above: Vec<f64>,
    /// The roots of the row before that, where the band holds it (NaN for none).
    roots_two_above: Vec<f64>,
    roots: RootScratch,
    /// The row's hits in the order of the queue: column, w, point, ∇f there, and shaded.
    hit_columns: Vec<u32>,
    hit_w: Vec<f64>,
    hit_points: Vec<[f64; 3]>,
    gradients: Vec<[f64; 3]>,
    shaded: Vec<ShadedHit>,
}

impl RowScratch {
    /// Polishes `to_polish` in f64 lanes: each root, in w, and the polish's steps go to the
    /// ray's entry of `hits`; a ray whose bracket shows no sign change is appended to `retry`.
    /// Returns how many were.
    fn polish_hits(&mut self, level: SimdLevel, n: usize, stride: usize) -> u64 {
        self.polished.clear();
        self.polished.resize(self.to_polish.len(), None);
        let queue = Queue {
            coeffs: &self.queue,
            stride,
        };
        polish_rays(level, n, queue, &self.to_polish, &mut self.polished);
        let mut failed = 0;
        for (&(i, _, _), &p) in self.to_polish.iter().zip(&self.polished) {
            match p {
                Some((s, steps)) => {
                    let (_, w0, w1) = self.pixels[i];
                    let hit = &mut self.hits[i];
                    hit.0 = Some(w0 + s * (w1 - w0));
                    hit.1 += steps;
                }
                None => {
                    self.retry.push(i);
                    failed += 1;
                }
            }
        }
        failed
    }
}

/// Seconds spent per fused stage, summed over the rows (thread time).
#[derive(Clone, Copy, Default)]
struct StageClock {
    coefficients: f64,
    search: f64,
    polish: f64,
    shade: f64,
}

impl StageClock {
    fn merge(&mut self, o: &StageClock) {
        self.coefficients += o.coefficients;
        self.search += o.search;
        self.polish += o.polish;
        self.shade += o.shade;
    }
}

/// Rows per band, the unit rayon hands a thread: seeds come from the roots of the rows above
/// within a band only (so that a frame does not depend on the threads), and a band's rows
/// share its thread's scratch.
const BAND: usize = 8;

/// The distance in f64s between successive rows of a frame's per-pixel arrays (the B_i(u)
/// table and a row's coefficients): the width rounded up to whole 64-byte cache lines, and
/// to an odd number of them. The coefficient kernel reads n rows of the table and writes n
/// rows, all at the same pixel, and the queue reads n rows; at a width of 512 the rows were
/// 4 KiB apart, so that all of them fell in one set of the L1 data cache (64 sets of 64-byte
/// lines), more of them than it has ways. Rows an odd number of lines apart fall in 64
/// different sets in turn.
fn row_stride(width: usize) -> usize {
    let lines = width.div_ceil(8);
    8 * (lines | 1)
}

fn render_rows(
    scene: &Scene,
    frustum: &Frustum,
    form: &FrustumForm,
    f64_search: bool,
    level: SimdLevel,
    buffers: FrameBuffers,
) -> (Frame, PacketCounts) {
    let width = frustum.width as usize;
    let n = form.degree() + 1;
    // Each row writes its own background and (where it is filled) depth (`render_row`).
    let mut frame = Frame::unfilled_with(frustum.width, frustum.height, buffers);
    let lights: Vec<ResolvedLight> = scene.lights.iter().map(|l| l.resolve(frustum)).collect();
    let bases = [&scene.front, &scene.back].map(|m: &Material| shade::srgb_to_linear(m.color));

    let wall = Instant::now();
    // The columns each row's rays can meet the clip region in: no other pixel is worked on.
    let row_columns: Vec<Range<usize>> = (0..frustum.height)
        .map(|r| {
            frustum
                .row_columns(r)
                .map_or(0..0, |c| c.start as usize..c.end as usize)
        })
        .collect();
    let basis = column_basis(frustum, n, union(&row_columns));
    let columns_seconds = wall.elapsed().as_secs_f64();

    // A buffer left out is empty, and so is each of its rows.
    let mut depth_rows = frame.depth.chunks_mut(width);
    let mut normal_rows = frame.normal.chunks_mut(width);
    let mut iteration_rows = frame.iterations.chunks_mut(width);
    let rows: Vec<RowOut> = frame
        .rgba
        .chunks_mut(4 * width)
        .zip(frame.flags.chunks_mut(width))
        .map(|(rgba, flags)| RowOut {
            rgba,
            depth: depth_rows.next().unwrap_or_default(),
            normal: normal_rows.next().unwrap_or_default(),
            iterations: iteration_rows.next().unwrap_or_default(),
            flags,
        })
        .collect();
    let fused = Instant::now();
    // One scratch per worker thread for the whole frame. rayon splits the bands into many
    // more jobs than threads (about 18 a frame at 512² on 2 threads), and a scratch per job
    // (`map_init`) allocated, zeroed and grew its buffers that often. A band that finds its
    // thread's scratch taken (a nested parallel call could run a second band on a thread
    // while it holds one) takes a fresh one: seeds never cross bands, so which scratch a
    // band gets does not change the frame.
    let scratches: Vec<Mutex<RowScratch>> = (0..rayon::current_num_threads())
        .map(|_| Mutex::default())
        .collect();
    let (stats, counts, clock) = rows
        .into_par_iter()
        .chunks(BAND)
        .enumerate()
        .map(|(b, outs)| {
            let thread = rayon::current_thread_index().unwrap_or(0) % scratches.len();
            let mut pooled = scratches[thread].try_lock().ok();
            let mut fresh = None;
            let scratch: &mut RowScratch = match pooled.as_deref_mut() {
                Some(scratch) => scratch,
                None => fresh.insert(RowScratch::default()),
            };
            let r0 = b * BAND;
            let mut total = (
                IterationStats::default(),
                PacketCounts::default(),
                StageClock::default(),
            );
            for (i, out) in outs.into_iter().enumerate() {
                let (s, c, k) = render_row(
                    scene,
                    frustum,
                    form,
                    &basis,
                    &lights,
                    &bases,
                    n,
                    r0 + i,
                    row_columns[r0 + i].clone(),
                    i,
                    f64_search,
                    level,
                    scratch,
                    out,
                );
                total.0.merge(&s);
                total.1.merge(&c);
                total.2.merge(&k);
            }
            total
        })
        .reduce(
            || {
                (
                    IterationStats::default(),
                    PacketCounts::default(),
                    StageClock::default(),
                )
            },
            |(mut s, mut c, mut k), (s2, c2, k2)| {
                s.merge(&s2);
                c.merge(&c2);
                k.merge(&k2);
                (s, c, k)
            },
        );
    let fused_seconds = fused.elapsed().as_secs_f64();
    frame.stats = stats;
    // The fused stages overlap on every thread: each gets its share of the wall time in
    // proportion to the thread time it took.
    let total = (clock.coefficients + clock.search + clock.polish + clock.shade).max(1e-12);
    let share = |x: f64| fused_seconds * x / total;
    frame.timings = vec![
        StageTiming {
            stage: "ray_coefficients",
            seconds: columns_seconds + share(clock.coefficients),
        },
        StageTiming {
            stage: "roots",
            seconds: share(clock.search),
        },
        StageTiming {
            stage: "polish",
            seconds: share(clock.polish),
        },
        StageTiming {
            stage: "shade",
            seconds: share(clock.shade),
        },
    ];
    (frame, counts)
}

/// The smallest range holding every non-empty one of `ranges` (empty if none is).
fn union(ranges: &[Range<usize>]) -> Range<usize> {
    ranges
        .iter()
        .filter(|c| !c.is_empty())
        .cloned()
        .reduce(|a, b| a.start.min(b.start)..a.end.max(b.end))
        .unwrap_or(0..0)
}

/// B_i(u_p) for the pixels `span` of every row (zero elsewhere), at i S + p (S the
/// [`row_stride`]): each row's coefficients are sums over i of these ([`RowCoefficients`]).
fn column_basis(frustum: &Frustum, n: usize, span: Range<usize>) -> Vec<f64> {
    let stride = row_stride(frustum.width as usize);
    let mut basis = vec![0.0; n * stride];
    let mut b = [0.0; MAX_PACKET_DEGREE + 1];
    for p in span {
        bernstein::basis_into(frustum.u_of_column(p as u32), &mut b[..n]);
        for i in 0..n {
            basis[i * stride + p] = b[i];
        }
    }
    basis
}

#[allow(clippy::too_many_arguments)]
fn render_row(
    scene: &Scene,
    frustum: &Frustum,
    form: &FrustumForm,
    basis: &[f64],
    lights: &[ResolvedLight],
    bases: &[[f64; 3]; 2],
    n: usize,
    r: usize,
    columns: Range<usize>,
    row_in_band: usize,
    f64_search: bool,
    level: SimdLevel,
    scratch: &mut RowScratch,
    out: RowOut,
) -> (IterationStats, PacketCounts, StageClock) {
    let width = frustum.width as usize;
    let mut stats = IterationStats::default();
    let mut counts = PacketCounts::default();
    let mut clock = StageClock::default();
    let row = r as u32;
    let background = scene.background_rgba8(row);
    // Exact chunks: a copy of a known 4 bytes is one store, where `chunks_mut` made each a
    // memcpy call (1.4% of a Barth sextic frame).
    for px in out.rgba.chunks_exact_mut(4) {
        px.copy_from_slice(&background);
    }
    out.depth.fill(f32::INFINITY);
    let v = frustum.v_of_row(row);

    // 1. The row's coefficients.
    let t = Instant::now();
    let stride = row_stride(width);
    scratch.coeffs.resize(n * stride, 0.0);
    row_coefficients_at(
        level,
        n,
        RowCoefficients {
            form: form.coefficients(),
            basis,
            stride,
            v,
            span: columns.clone(),
            out: &mut scratch.coeffs,
        },
    );
    // 2. Clip; a ray whose coefficients on [0, 1] share one sign misses; the others are
    // restricted to their clip interval in packets, and those still of one sign miss too;
    // the rest are queued.
    clip_row(level, frustum, v, columns, &mut scratch.intervals);
    scratch.pixels.clear();
    scratch.queue.resize(n * stride, 0.0);
    scratch.tolerance.clear();
    let (searched, misses) = queue_row(
        level,
        n,
        QueueRow {
            coeffs: &scratch.coeffs,
            stride,
            intervals: &scratch.intervals,
            pixels: &mut scratch.pixels,
            queue: &mut scratch.queue,
            scene_tolerance: scene.render.tolerance,
            search_tolerance: &mut scratch.tolerance,
        },
    );
    counts.searched += searched;
    for _ in 0..misses {
        stats.add(0, false, true);
    }
    counts.queued += scratch.pixels.len() as u64;
    clock.coefficients += t.elapsed().as_secs_f64();

    // 3. Packet search.
    let t = Instant::now();
    scratch.results.clear();
    // Seeds: from the roots of the same column in the rows above (`predicted_root`), where
    // this thread rendered them. Only within a band, so that the frame does not depend on
    // which thread took which band.
    let above = row_in_band > 0 && scratch.last_row.is_some_and(|last| last + 1 == r);
    let two_above = above && row_in_band > 1;
    scratch.seed.clear();
    for &(p, w0, w1) in &scratch.pixels {
        let w = if above {
            let a = scratch.roots_above[p as usize];
            let b = if two_above {
                scratch.roots_two_above[p as usize]
            } else {
                f64::NAN
            };
            let predicted = predicted_root(a, b);
            if predicted > w0 && predicted < w1 {
                predicted
            } else {
                a
            }
        } else {
            f64::NAN
        };
        scratch.seed.push((w - w0) / (w1 - w0));
    }
    let queue = Queue {
        coeffs: &scratch.queue,
        stride,
    };
    let (steps, live_steps) = search_queue(
        level,
        n,
        f64_search,
        queue,
        &scratch.tolerance,
        &scratch.seed,
        scene.render.max_iterations,
        &mut scratch.results,
    );
    counts.search_lane_steps += steps;
    counts.search_live_lane_steps += live_steps;
    clock.search += t.elapsed().as_secs_f64();

    // 4. Polish; the rays the f32 packets were unsure of, or whose bracket showed no sign
    // change, are searched again in f64 packets, and what those cannot settle by the
    // reference finder.
    let t = Instant::now();
    scratch.hits.clear();
    scratch.retry.clear();
    scratch.to_polish.clear();
    scratch.doubtful.clear();
    scratch.hits.extend(
        scratch
            .results
            .iter()
            .map(|res| (None, res.iterations, true)),
    );
    for (i, &(_, w0, w1)) in scratch.pixels.iter().enumerate() {
        let res = scratch.results[i];
        let doubtful = !res.doubt.is_nan();
        match res.status {
            LaneStatus::Miss | LaneStatus::Hit if doubtful => {
                scratch.doubtful.push((i, res.doubt, doubt_span_end(&res)));
            }
            LaneStatus::Miss => {}
            LaneStatus::Hit => scratch
                .to_polish
                .push((i, res, scene.render.tolerance / (w1 - w0))),
            LaneStatus::Unsure | LaneStatus::Idle => {
                counts.unsure += 1;
                scratch.retry.push(i);
            }
        }
    }
    // A lane that passed over pieces it could not prove empty in f32 keeps its answer where
    // f64 proves their span empty; else its ray is searched again in f64 from where the
    // doubt began.
    scratch.proved.clear();
    scratch.proved.resize(scratch.doubtful.len(), false);
    prove_empty(
        level,
        n,
        Queue {
            coeffs: &scratch.queue,
            stride,
        },
        &scratch.doubtful,
        &mut scratch.proved,
    );
    for (&(i, _, _), &proved) in scratch.doubtful.iter().zip(&scratch.proved) {
        let res = scratch.results[i];
        if !proved {
            counts.unsure += 1;
            scratch.retry.push(i);
        } else {
            counts.doubts_proved += 1;
            if res.status == LaneStatus::Hit {
                let (_, w0, w1) = scratch.pixels[i];
                scratch
                    .to_polish
                    .push((i, res, scene.render.tolerance / (w1 - w0)));
            }
        }
    }
    counts.polish_failed += scratch.polish_hits(level, n, stride);
    if !f64_search && !scratch.retry.is_empty() {
        scratch.retry_queue.resize(n * stride, 0.0);
        scratch.retry_tolerance.clear();
        let queue = Queue {
            coeffs: &scratch.queue,
            stride,
        };
        for (j, &i) in scratch.retry.iter().enumerate() {
            for k in 0..n {
                scratch.retry_queue[k * stride + j] = queue.at(i, k);
            }
            // The same tolerance in f64 as in f32 (`search_tolerance`).
            scratch.retry_tolerance.push(scratch.tolerance[i]);
        }
        // The f64 search makes its first split where the f32 lane's last piece began: left
        // of it the f32 search found nothing, and any split point keeps a search exact.
        scratch.seed.clear();
        scratch.seed.extend(
            scratch
                .retry
                .iter()
                .map(|&i| scratch.results[i].proved_empty_below()),
        );
        scratch.results.clear();
        search_queue(
            level,
            n,
            true,
            Queue {
                coeffs: &scratch.retry_queue,
                stride,
            },
            &scratch.retry_tolerance,
            &scratch.seed,
            scene.render.max_iterations,
            &mut scratch.results,
        );
        let mut still = Vec::new();
        scratch.to_polish.clear();
        for (&i, res) in scratch.retry.iter().zip(&scratch.results) {
            let (_, w0, w1) = scratch.pixels[i];
            scratch.hits[i].1 += res.iterations;
            match res.status {
                LaneStatus::Miss => scratch.hits[i].0 = None,
                LaneStatus::Hit => {
                    scratch
                        .to_polish
                        .push((i, *res, scene.render.tolerance / (w1 - w0)))
                }
                LaneStatus::Unsure | LaneStatus::Idle => still.push(i),
            }
        }
        scratch.retry = still;
        scratch.polish_hits(level, n, stride);
    }
    let queue = Queue {
        coeffs: &scratch.queue,
        stride,
    };
    for &i in &scratch.retry {
        // The reference's search, as `render_cpu` runs it on this ray.
        let (_, w0, w1) = scratch.pixels[i];
        let mut c = [0.0; MAX_PACKET_DEGREE + 1];
        for (k, ck) in c[..n].iter_mut().enumerate() {
            *ck = queue.at(i, k);
        }
        let r = roots::smallest_root(&c[..n], w0, w1, &scene.render, &mut scratch.roots);
        counts.reference += 1;
        let hit = &mut scratch.hits[i];
        *hit = (r.root, hit.1 + r.iterations, r.converged);
    }
    clock.polish += t.elapsed().as_secs_f64();

    std::mem::swap(&mut scratch.roots_above, &mut scratch.roots_two_above);
    scratch.roots_above.clear();
    scratch.roots_above.resize(width, f64::NAN);
    for (&(p, _, _), &(w, _, _)) in scratch.pixels.iter().zip(&scratch.hits) {
        scratch.roots_above[p as usize] = w.unwrap_or(f64::NAN);
    }
    scratch.last_row = Some(r);

    // 5. Shade: ∇f at the row's hits and their colours, a lane of hits at a time.
    let t = Instant::now();
    scratch.hit_points.clear();
    scratch.hit_columns.clear();
    scratch.hit_w.clear();
    for (&(p, _, _), &(w, _, _)) in scratch.pixels.iter().zip(&scratch.hits) {
        if let Some(w) = w {
            let point = frustum.map(frustum.u_of_column(p), v, w);
            scratch.hit_points.push(point.to_array());
            scratch.hit_columns.push(p);
            scratch.hit_w.push(w);
        }
    }
    scratch.gradients.clear();
    scratch.gradients.resize(scratch.hit_points.len(), [0.0; 3]);
    gradient::gradients_at(
        level,
        gradient::Gradients {
            f: &scene.polynomial,
            points: &scratch.hit_points,
            out: &mut scratch.gradients,
        },
    );
    scratch.shaded.clear();
    scratch.shaded.resize(scratch.hit_points.len(), NO_HIT);
    dispatch(
        level,
        shading::ShadeHits {
            frustum,
            lights,
            materials: [(&scene.front, bases[0]), (&scene.back, bases[1])],
            v,
            columns: &scratch.hit_columns,
            w: &scratch.hit_w,
            points: &scratch.hit_points,
            gradients: &scratch.gradients,
            out: &mut scratch.shaded,
        },
    );
    let mut next_hit = 0;
    let with_depth = !out.depth.is_empty();
    let (with_normals, with_iterations) = (!out.normal.is_empty(), !out.iterations.is_empty());
    for (&(p, _, _), &(w, iterations, converged)) in scratch.pixels.iter().zip(&scratch.hits) {
        let p = p as usize;
        stats.add(iterations, w.is_some(), converged);
        if with_iterations {
            out.iterations[p] = iterations;
        }
        if w.is_some() {
            let hit = scratch.shaded[next_hit];
            next_hit += 1;
            if with_depth {
                out.depth[p] = hit.depth as f32;
            }
            if with_normals {
                out.normal[p] = hit.normal.to_array().map(|x| x as f32);
            }
            out.flags[p].0 |= PixelFlags::HIT | if hit.back { PixelFlags::BACK } else { 0 };
            out.rgba[4 * p..4 * p + 4].copy_from_slice(&hit.rgba);
        }
    }
    clock.shade += t.elapsed().as_secs_f64();
    (stats, counts, clock)
}

/// The first split point of a ray whose column's roots in the two rows above were `a` (the
/// row above) and `b` (NaN where there is none: then so is the prediction): where the line
/// through them meets this row, moved a quarter of their difference deeper (to larger w, away
/// from the camera, whichever way the line runs). Any split point keeps the search
/// exact, so this only has to be a good guess. At 512² against `a` alone, the lane-steps of
/// the packet search were 1.7–11% fewer over the gallery (Barth sextic −4.3%, Sarti dodecic
/// −3.3%, torus −11.0%) with every image the same to the byte; the line itself saved less
/// (−3.0%, −1.6%, −9.3%), and a quarter back towards the camera less still (−1.3%, +0.4%,
/// −6.9%). The quarter is measured, not derived.
fn predicted_root(a: f64, b: f64) -> f64 {
    const DEEPER: f64 = 0.25;
    2.0 * a - b + DEEPER * (a - b).abs()
}

/// A placeholder for [`RowScratch::shaded`] entries before the shading writes them.
const NO_HIT: ShadedHit = ShadedHit {
    depth: f64::INFINITY,
    normal: crate::vec3::Vec3::ZERO,
    back: false,
    rgba: [0; 4],
};

/// [`render::shade_hit`] with the materials' linear colours given (`bases`: front, back) and
/// the 8-bit sRGB codes by table ([`shade::linear_to_srgb8`]): the same arithmetic, so the same
/// bytes, without a power function per channel.
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
fn shade_hit(
    scene: &Scene,
    frustum: &Frustum,
    lights: &[ResolvedLight],
    bases: &[[f64; 3]; 2],
    u: f64,
    v: f64,
    w: f64,
    point: crate::vec3::Vec3,
    grad: [f64; 3],
) -> ShadedHit {
    let (point, normal, back, to_eye) =
        crate::hit::hit_geometry_from_gradient(frustum, u, v, point, grad);
    let (material, base) = if back {
        (&scene.back, bases[1])
    } else {
        (&scene.front, bases[0])
    };
    let linear = shade::blinn_phong_on(material, base, lights, point, normal, to_eye, 0);
    ShadedHit {
        depth: frustum.depth(w),
        normal,
        back,
        rgba: shade::linear_to_srgb8(linear),
    }
}

/// Every pixel's clip interval [w0, w1] of row v, (NaN, NaN) where the ray misses the clip
/// region: [`Frustum::clip_interval`] for each pixel of `columns` (the row's
/// [`Frustum::row_columns`]: outside them every ray misses), in lanes for the clip sphere
/// (the same operations in the same order, none fused, so the same bits), one pixel at a
/// time for the other shapes.
fn clip_row(
    level: SimdLevel,
    frustum: &Frustum,
    v: f64,
    columns: Range<usize>,
    out: &mut Vec<(f64, f64)>,
) {
    out.clear();
    out.resize(frustum.width as usize, (f64::NAN, f64::NAN));
    let first = columns.start;
    let out = &mut out[columns];
    if frustum.shape == crate::camera::ClipShape::Sphere {
        dispatch(
            level,
            ClipSphereRow {
                frustum,
                v,
                first,
                out,
            },
        );
        return;
    }
    for (p, interval) in (first..).zip(out) {
        *interval = frustum
            .clip_interval(frustum.u_of_column(p as u32), v)
            .unwrap_or((f64::NAN, f64::NAN));
    }
}

struct ClipSphereRow<'a> {
    frustum: &'a Frustum,
    v: f64,
    /// The column of `out[0]`.
    first: usize,
    out: &'a mut [(f64, f64)],
}

impl LaneKernel for ClipSphereRow<'_> {
    type Output = ();
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        clip_sphere_lanes::<L64>(self);
    }
}

#[inline(always)]
fn clip_sphere_lanes<const L: usize>(k: ClipSphereRow<'_>) {
    let f = k.frustum;
    let width = k.out.len();
    let columns = f64::from(f.width - 1);
    let s2 = (2.0 * k.v - 1.0) * f.ty;
    let oc = f.eye - f.clip.center;
    let c = oc.dot(oc) - f.clip.radius * f.clip.radius;
    let span = f.z_far - f.z_near;
    let mut p0 = 0;
    while p0 < width {
        let count = L.min(width - p0);
        let mut w0 = [f64::NAN; L];
        let mut w1 = [f64::NAN; L];
        for l in 0..L {
            let u = (k.first + p0 + l) as f64 / columns;
            let s1 = (2.0 * u - 1.0) * f.tx;
            // D(u, v) = fwd + right s1 + up s2, as `Frustum::direction` adds it.
            let dx = f.fwd.x + f.right.x * s1 + f.up.x * s2;
            let dy = f.fwd.y + f.right.y * s1 + f.up.y * s2;
            let dz = f.fwd.z + f.right.z * s1 + f.up.z * s2;
            let a = dx * dx + dy * dy + dz * dz;
            let half_b = dx * oc.x + dy * oc.y + dz * oc.z;
            // `sphere_span` then `w_interval`, the same operations without a branch (so that
            // the lanes are vector code): (-sq) / a is -(sq / a) to the bit, so its two cases
            // choose their operands before one division each.
            let disc = half_b * half_b - a * c;
            let crosses = (disc > 0.0 || disc.is_nan()) && a != 0.0;
            let sq = disc.sqrt();
            let q = -(half_b + half_b.signum() * sq);
            let touching = q == 0.0;
            let z0 = if touching { -sq } else { q } / a;
            let z1 = if touching { sq } else { c } / if touching { a } else { q };
            let (near, far) = (z0.min(z1), z0.max(z1));
            let a0 = ((near - f.z_near) / span).max(0.0);
            let a1 = ((far - f.z_near) / span).min(1.0);
            let inside = crosses && a0 < a1;
            w0[l] = if inside { a0 } else { f64::NAN };
            w1[l] = if inside { a1 } else { f64::NAN };
        }
        for l in 0..count {
            k.out[p0 + l] = (w0[l], w1[l]);
        }
        p0 += count;
    }
}

/// The packet search's tolerance in s for a ray of span `span` in w: the scene's, but no
/// finer than 1e-4, in f32 and in f64 alike; the f64 polish then goes to the scene's. The
/// polish's bracket is at least 64 ε32 wide on either side of the search's answer whatever
/// the search's own precision (`polish::bracket`), and Newton's steps in f64 close in on a
/// simple zero faster than subdivisions do. Against floors of 1e-5 (f32) and 1e-12 (f64), at
/// 512² with every image the same bytes: f64-search frames −12% (Barth sextic) and −14%
/// (Sarti dodecic); f32 frames −1% to −3%, the Barth decic −5% to −7% (rays left to the
/// reference finder 393 → 3: the f64 retry's deep subdivisions were what left them unsure).
/// At 1e-3 the Sarti dodecic's polish brackets failed 370 times rather than 14, and its
/// frames took longer than at 1e-5.
fn search_tolerance(tolerance: f64, span: f64) -> f64 {
    (tolerance / span).max(1e-4)
}

/// c_k(p) of one row, v, for the pixels `span`: Σ_i B_i(u_p) R_ik at k S + p of `out` (S the
/// [`row_stride`]; the other pixels keep what they held), with R_ik = Σ_j B_j(v) g_ijk the
/// frustum form `form` (g_ijk at (i n + j) n + k) contracted over j once for the row, and
/// B_i(u_p) from `basis` (at i S + p, [`column_basis`]). The sums run from zero in index
/// order, fused where the level has FMA. Contracting j first, per row, is the same n² products
/// per pixel as contracting i first per column (`ray::column_coefficients` and
/// `ray::pixel_coefficients`, the reference's order), but its pixels read n rows of B_i(u)
/// that stay in the L1 cache, where the n² rows of H_p\[j\]\[k\] of a column pass (700 KB for
/// the Sarti dodecic at 512 wide) came from further out on every band of rows.
struct RowCoefficients<'a> {
    form: &'a [f64],
    basis: &'a [f64],
    stride: usize,
    v: f64,
    span: Range<usize>,
    out: &'a mut [f64],
}

/// [`RowCoefficients`] for N = n coefficients, so that a block's N sums stay in registers.
struct RowCoefficientsOf<'a, const N: usize>(RowCoefficients<'a>);

impl<const N: usize> LaneKernel for RowCoefficientsOf<'_, N> {
    type Output = ();
    // At 512 bits the Barth decic's stage (N = 11) took 12% less than at 256 (Zen 5, whole
    // blocks read by vector loads, [`load_block`]), the Barth sextic's and Chmutov octic's 3%
    // and 11% less; the Sarti dodecic's (N = 13, in two passes: see [`row_coefficients`])
    // half as long.
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        row_coefficients::<N, L64, FMA>(self.0);
    }
}

fn row_coefficients_at(level: SimdLevel, n: usize, k: RowCoefficients<'_>) {
    dispatch_by_degree!(level, n, N => RowCoefficientsOf::<N>(k))
}

#[inline(always)]
fn row_coefficients<const N: usize, const L: usize, const FMA: bool>(mut k: RowCoefficients<'_>) {
    let mut bv = [0.0; N];
    bernstein::basis_into(k.v, &mut bv);
    // R_ik, k inner: each sum over j is a run of vector FMAs along k.
    let mut r = [[0.0f64; N]; N];
    for (i, ri) in r.iter_mut().enumerate() {
        for (j, &b) in bv.iter().enumerate() {
            let g = &k.form[(i * N + j) * N..(i * N + j + 1) * N];
            for (r, &g) in ri.iter_mut().zip(g) {
                *r = f64::fma::<FMA>(b, g, *r);
            }
        }
    }
    // Above N = 11 half the coefficients a pass: with all N at 512 bits LLVM no longer
    // unrolled a block's N² FMAs and kept its sums in stack memory (the Sarti dodecic's
    // stage took ten times as long).
    if N > 11 {
        coefficient_pass::<N, L, FMA>(&mut k, &r, 0, N / 2);
        coefficient_pass::<N, L, FMA>(&mut k, &r, N / 2, N);
    } else {
        coefficient_pass::<N, L, FMA>(&mut k, &r, 0, N);
    }
}

/// The coefficients `first..end` of [`row_coefficients`] for every pixel of the span, from
/// the row's R_ik (`r`).
#[inline(always)]
fn coefficient_pass<const N: usize, const L: usize, const FMA: bool>(
    k: &mut RowCoefficients<'_>,
    r: &[[f64; N]; N],
    first: usize,
    end: usize,
) {
    let stride = k.stride;
    let mut p = k.span.start;
    while p < k.span.end {
        // A short last block computes on zeros past the span's end and stores only its
        // pixels.
        let len = L.min(k.span.end - p);
        let mut acc = [[0.0f64; L]; N];
        for (i, ri) in r.iter().enumerate() {
            let bu = load_block::<L>(&k.basis[i * stride + p..], len);
            for c in first..end {
                for l in 0..L {
                    acc[c][l] = f64::fma::<FMA>(bu[l], ri[c], acc[c][l]);
                }
            }
        }
        for c in first..end {
            store_block(&acc[c], &mut k.out[c * stride + p..], len);
        }
        p += len;
    }
}

/// The first `len` ≤ L values of `src` as a block of L lanes, zero past `len`. A whole
/// block is a fixed-size copy, a vector load. A short one is read lane by lane: written as a
/// copy of `len` values, it let LLVM merge both cases into one memcpy call of `len` values,
/// whole blocks too, and a call in the coefficient kernel's loop kept its sums in stack memory
/// (without the call the Barth sextic's row coefficients took 41% less, Zen 5).
#[inline(always)]
fn load_block<const L: usize>(src: &[f64], len: usize) -> [f64; L] {
    if len == L {
        *<&[f64; L]>::try_from(&src[..L]).unwrap_or_else(|_| unreachable!("a block of {L}"))
    } else {
        std::array::from_fn(|l| if l < len { src[l] } else { 0.0 })
    }
}

/// The first `len` ≤ L lanes of `block` to the start of `dst`, as [`load_block`] reads them.
#[inline(always)]
fn store_block<const L: usize>(block: &[f64; L], dst: &mut [f64], len: usize) {
    if len == L {
        let whole: &mut [f64; L] = (&mut dst[..L])
            .try_into()
            .unwrap_or_else(|_| unreachable!("a block of {L}"));
        *whole = *block;
    } else {
        dst[..len].copy_from_slice(&block[..len]);
    }
}

/// Clips, culls and queues one row, L pixels at a time in f64 lanes, straight from the
/// row's coefficients (c_k(p) at k·S + p, S the [`row_stride`], so a lane block is one
/// vector load per k). A pixel outside the clip region is skipped; one whose coefficients on [0, 1] share one sign
/// misses (convex hull); the others are restricted to their clip interval [w0, w1] as
/// [`bernstein::restrict_in_place`] does (two de Casteljau subdivisions, the second's
/// parameter a ratio of at least 1/2 in the denominator), and miss if those share one sign;
/// the rest are normalised to max |c_k| = 1 and appended to `pixels` and `queue`, with their
/// [`search_tolerance`] (of `scene_tolerance`) in
/// `search_tolerance`, or NaN where the coefficients are all zero or not finite (for the
/// reference to settle). Returns how many pixels were in the clip region, and how many of
/// them missed.
struct QueueRow<'a> {
    /// c_k(p) at k·`stride` + p.
    coeffs: &'a [f64],
    stride: usize,
    intervals: &'a [(f64, f64)],
    pixels: &'a mut Vec<(u32, f64, f64)>,
    /// A [`Queue`] of `stride`, N rows long; ray i is `pixels[i]`.
    queue: &'a mut [f64],
    scene_tolerance: f64,
    search_tolerance: &'a mut Vec<f64>,
}

struct QueueRowOf<'a, const N: usize>(QueueRow<'a>);

impl<const N: usize> LaneKernel for QueueRowOf<'_, N> {
    type Output = (u64, u64);
    // Not `WIDE`: at AVX-512's 8 f64 lanes the Barth sextic's coefficient stage took 15%
    // longer (4.52 against 3.93 ms, Zen 5), the Sarti dodecic's the same.
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) -> (u64, u64) {
        queue_lanes::<N, L64, FMA>(self.0)
    }
}

#[inline(always)]
fn queue_lanes<const N: usize, const L: usize, const FMA: bool>(q: QueueRow<'_>) -> (u64, u64) {
    let width = q.intervals.len();
    let (mut searched, mut misses) = (0u64, 0u64);
    let wide = lanes::wide::<f64, L>();
    for p0 in (0..width).step_by(L) {
        let count = L.min(width - p0);
        let mut inside = [false; L];
        for l in 0..count {
            inside[l] = !q.intervals[p0 + l].0.is_nan();
        }
        if !inside.iter().any(|&x| x) {
            continue;
        }
        let mut c = [[0.0f64; L]; N];
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = load_block::<L>(&q.coeffs[k * q.stride + p0..], count);
        }
        // One sign on [0, 1], the first coefficient not zero: a miss before restriction.
        // (Lane-inner masks, as in the search: a lane-outer loop of short-circuit tests was
        // scalar code with branches.)
        let signed_on_01 = search::one_signed::<f64, N, L>(&c);
        let mut candidate = [false; L];
        for l in 0..L {
            let signed = signed_on_01[l] != 0;
            candidate[l] = inside[l] && !signed;
            searched += u64::from(inside[l]);
            misses += u64::from(inside[l] && signed);
        }
        if !candidate.iter().any(|&x| x) {
            continue;
        }
        // Lanes that are not candidates restrict to [0, 1], harmlessly.
        let mut first = [1.0f64; L];
        let mut second = [0.0f64; L];
        let mut left_first = [true; L];
        for l in 0..count {
            if candidate[l] {
                let (a, b) = q.intervals[p0 + l];
                (first[l], second[l], left_first[l]) = restriction(a, b);
            }
        }
        let (c, scale) = restricted::<N, L, FMA>(wide, c, &first, &second, &left_first);
        let signed = search::one_signed::<f64, N, L>(&c);
        for l in 0..count {
            if !candidate[l] {
                continue;
            }
            if signed[l] != 0 {
                misses += 1;
                continue;
            }
            let usable = scale[l].is_finite() && scale[l] > 0.0;
            let inv = if usable { 1.0 / scale[l] } else { 1.0 };
            let (a, b) = q.intervals[p0 + l];
            let ray = q.pixels.len();
            q.pixels.push(((p0 + l) as u32, a, b));
            for (k, ck) in c.iter().enumerate() {
                q.queue[k * q.stride + ray] = ck[l] * inv;
            }
            q.search_tolerance.push(if usable {
                search_tolerance(q.scene_tolerance, b - a)
            } else {
                f64::NAN
            });
        }
    }
    (searched, misses)
}

fn queue_row(level: SimdLevel, n: usize, q: QueueRow<'_>) -> (u64, u64) {
    dispatch_by_degree!(level, n, N => QueueRowOf::<N>(q))
}

/// Each lane's coefficients restricted by two de Casteljau subdivisions (`first`, then
/// `second`, taking the left then right halves where `left_first`, else right then left),
/// and the largest |c_k| of each; on `wide`'s registers where it is given.
#[inline(always)]
fn restricted<const N: usize, const L: usize, const FMA: bool>(
    wide: Option<lanes::Wide>,
    mut c: [[f64; L]; N],
    first: &[f64; L],
    second: &[f64; L],
    left_first: &[bool; L],
) -> ([[f64; L]; N], [f64; L]) {
    let left_first = left_first.map(lanes::mask::<f64>);
    let (l1, mut r1) = search::subdivide::<f64, N, L, FMA>(wide, c, first);
    lanes::blend_rows(wide, &left_first, &l1, &mut r1);
    let (mut l2, r2) = search::subdivide::<f64, N, L, FMA>(wide, r1, second);
    lanes::blend_rows(wide, &left_first, &r2, &mut l2);
    c = l2;
    // The largest |c_k| by compares: `f64::max`'s care for a NaN operand (it takes the
    // number) cost more than the subdivisions' subtractions, and a NaN |c_k| is passed over
    // here as `max` passes it over.
    let mut scale = [0.0f64; L];
    for k in 0..N {
        for l in 0..L {
            let a = c[k][l].abs();
            scale[l] = if a > scale[l] { a } else { scale[l] };
        }
    }
    (c, scale)
}

/// The two subdivision parameters that restrict [0, 1] to [a, b] (see
/// [`bernstein::restrict_in_place`]): the side cut first is the one that leaves the second
/// parameter's denominator at least 1/2.
#[inline(always)]
fn restriction(a: f64, b: f64) -> (f64, f64, bool) {
    let left_first = b >= 1.0 - a;
    if left_first {
        (b, a / b, true)
    } else {
        (a, (b - a) / (1.0 - a), false)
    }
}

/// Where the span f64 must prove empty for a lane with a doubt ends: for a hit, where the
/// polish's bracket starts (a margin of f32 rounding left of the estimate: f64 may well place
/// the zero a hair left of the f32 one, and proving a span up to the estimate failed on 7k of
/// the Barth sextic's rays), else the end of the ray. Ending it where the last doubtful piece
/// ended instead left two Barth decic pixels at 512² with a zero 1.5–1.7% deeper than the
/// reference's (`a_doubt_reaches_the_bracket_of_the_answer`).
fn doubt_span_end(res: &LaneResult) -> f64 {
    match res.status {
        LaneStatus::Hit => polish::bracket(res).0,
        _ => 1.0,
    }
}

/// Proves pieces of queued rays empty in f64: for each (ray, a, b), whether the ray's
/// polynomial restricted to [a, b] (widened by a few ulps) has coefficients of one sign by
/// more than the two triangles' rounding bound (2 · 2N ε on coefficients of magnitude ≤ 1):
/// then it has no zero there (convex hull). An empty interval (b ≤ a) is trivially empty.
struct ProveEmpty<'a, const N: usize> {
    queue: Queue<'a>,
    pieces: &'a [(usize, f64, f64)],
    out: &'a mut [bool],
}

impl<const N: usize> LaneKernel for ProveEmpty<'_, N> {
    type Output = ();
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) {
        prove_empty_lanes::<N, L64, FMA>(self);
    }
}

#[inline(always)]
fn prove_empty_lanes<const N: usize, const L: usize, const FMA: bool>(k: ProveEmpty<'_, N>) {
    let bound = (4 * N) as f64 * f64::EPSILON;
    let widen = 8.0 * f64::EPSILON;
    let wide = lanes::wide::<f64, L>();
    for (pieces, out) in k.pieces.chunks(L).zip(k.out.chunks_mut(L)) {
        // Spare lanes load the first piece's ray, stay trivial and are not written out.
        let c = k.queue.lanes::<N, L>(&std::array::from_fn(|l| {
            pieces.get(l).map_or(pieces[0].0, |p| p.0)
        }));
        let mut first = [0.5; L];
        let mut second = [0.5; L];
        let mut left_first = [true; L];
        let mut trivial = [true; L];
        for (l, &(_, a, b)) in pieces.iter().enumerate() {
            let (a, b) = ((a - widen).max(0.0), (b + widen).min(1.0));
            trivial[l] = b <= a || b.is_nan() || a.is_nan();
            if !trivial[l] {
                (first[l], second[l], left_first[l]) = restriction(a, b);
            }
        }
        let (c, _) = restricted::<N, L, FMA>(wide, c, &first, &second, &left_first);
        let mut above = [true; L];
        let mut below = [true; L];
        for row in &c {
            for l in 0..L {
                above[l] &= row[l] > bound;
                below[l] &= row[l] < -bound;
            }
        }
        for l in 0..pieces.len() {
            out[l] = trivial[l] || above[l] || below[l];
        }
    }
}

fn prove_empty(
    level: SimdLevel,
    n: usize,
    queue: Queue<'_>,
    pieces: &[(usize, f64, f64)],
    out: &mut [bool],
) {
    dispatch_by_degree!(level, n, N => ProveEmpty::<N> { queue, pieces, out })
}

/// The packet search over a queue of rays of N coefficients.
struct SearchQueue<'a, const N: usize> {
    f64_search: bool,
    queue: Queue<'a>,
    tolerance: &'a [f64],
    /// First split point per ray (NaN for none).
    seed: &'a [f64],
    max_iterations: u32,
    /// Each ray's answer is appended, in the queue's order.
    out: &'a mut Vec<LaneResult>,
}

impl<const N: usize> LaneKernel for SearchQueue<'_, N> {
    type Output = (u64, u64);
    const WIDE: bool = true;
    #[inline(always)]
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) -> (u64, u64) {
        if self.f64_search {
            run_queue::<f64, N, L64, FMA>(self)
        } else {
            run_queue::<f32, N, L32, FMA>(self)
        }
    }
}

/// Searches the queue packet by packet; returns the lane-steps executed and those of live
/// lanes ([`PacketCounts::search_lane_steps`]).
#[inline(always)]
fn run_queue<T: Real, const N: usize, const L: usize, const FMA: bool>(
    q: SearchQueue<'_, N>,
) -> (u64, u64) {
    let rays = q.tolerance.len();
    let (mut steps, mut live_steps) = (0u64, 0u64);
    let mut start = 0;
    while start < rays {
        let count = L.min(rays - start);
        let mut c = [[T::ZERO; L]; N];
        let mut live = [false; L];
        let mut tol = [T::ONE; L];
        let mut seed = [T::from_f64(f64::NAN); L];
        for (k, ck) in c.iter_mut().enumerate() {
            let row = load_block::<L>(&q.queue.coeffs[k * q.queue.stride + start..], count);
            for l in 0..L {
                ck[l] = T::from_f64(row[l]);
            }
        }
        for l in 0..count {
            let ray = start + l;
            // A ray with a NaN tolerance is one the reference must settle.
            live[l] = !q.tolerance[ray].is_nan();
            tol[l] = T::from_f64(q.tolerance[ray]);
            seed[l] = T::from_f64(q.seed[ray]);
        }
        let mut out = [LaneResult::default(); L];
        search_packet::<T, N, L, FMA>(
            &c,
            live,
            tol,
            seed,
            q.max_iterations,
            !q.f64_search,
            &mut out,
        );
        q.out.extend_from_slice(&out[..count]);
        let live_lanes = out[..count].iter().zip(&live).filter(|&(_, &live)| live);
        let (most, total) = live_lanes.fold((0u64, 0u64), |(most, total), (r, _)| {
            let lane = u64::from(r.iterations) + 1;
            (most.max(lane), total + lane)
        });
        steps += most * L as u64;
        live_steps += total;
        start += count;
    }
    (steps, live_steps)
}

/// Runs the packet search over `queue` (rays of n coefficients each) at `level`, appending
/// each ray's answer to `out`.
#[allow(clippy::too_many_arguments)]
fn search_queue(
    level: SimdLevel,
    n: usize,
    f64_search: bool,
    queue: Queue<'_>,
    tolerance: &[f64],
    seed: &[f64],
    max_iterations: u32,
    out: &mut Vec<LaneResult>,
) -> (u64, u64) {
    dispatch_by_degree!(level, n, N => SearchQueue::<N> {
        f64_search,
        queue,
        tolerance,
        seed,
        max_iterations,
        out,
    })
}

/// Runs the packet search alone on rays given as coefficient vectors on [0, 1] (each of
/// `n` coefficients, normalised or not), for tests and benchmarks; returns each lane's
/// answer.
pub fn search_rays(
    level: SimdLevel,
    n: usize,
    f64_search: bool,
    rays: &[f64],
    tolerance: f64,
    max_iterations: u32,
) -> Vec<LaneResult> {
    assert!((2..=MAX_PACKET_DEGREE + 1).contains(&n) && rays.len().is_multiple_of(n));
    let count = rays.len() / n;
    let mut normalised = Vec::with_capacity(rays.len());
    for c in rays.chunks(n) {
        let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let inv = if scale > 0.0 { 1.0 / scale } else { 1.0 };
        normalised.extend(c.iter().map(|x| x * inv));
    }
    let coeffs = rays_inner(&normalised, n);
    let tol = vec![tolerance; count];
    let mut out = Vec::with_capacity(count);
    let seed = vec![f64::NAN; count];
    search_queue(
        level,
        n,
        f64_search,
        Queue {
            coeffs: &coeffs,
            stride: count,
        },
        &tol,
        &seed,
        max_iterations,
        &mut out,
    );
    out
}

/// Queued rays' coefficients with the rays inner: coefficient k of ray i at
/// k · `stride` + i, so that row k of a packet of consecutive rays is one contiguous load
/// (with each ray's coefficients together, loading a packet was a transposition, and
/// queueing a ray a copy of its N coefficients one by one).
#[derive(Clone, Copy)]
struct Queue<'a> {
    coeffs: &'a [f64],
    stride: usize,
}

impl Queue<'_> {
    /// Coefficient k of ray `ray`.
    #[inline(always)]
    fn at(&self, ray: usize, k: usize) -> f64 {
        self.coeffs[k * self.stride + ray]
    }

    /// The coefficients of L rays with the lanes inner: where they are consecutive (most
    /// lane blocks of a row's hits), one contiguous load per coefficient, else one load per
    /// lane and coefficient.
    #[inline(always)]
    fn lanes<const N: usize, const L: usize>(&self, rays: &[usize; L]) -> [[f64; L]; N] {
        let first = rays[0];
        if (0..L).all(|l| rays[l] == first + l) {
            return std::array::from_fn(|k| {
                load_block::<L>(&self.coeffs[k * self.stride + first..], L)
            });
        }
        std::array::from_fn(|k| std::array::from_fn(|l| self.at(rays[l], k)))
    }
}

/// `rays` (n coefficients each, one ray after another) in a [`Queue`]'s order, its stride the
/// number of rays.
fn rays_inner(rays: &[f64], n: usize) -> Vec<f64> {
    let count = rays.len() / n;
    let mut out = vec![0.0; rays.len()];
    for (i, c) in rays.chunks(n).enumerate() {
        for (k, &ck) in c.iter().enumerate() {
            out[k * count + i] = ck;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::polish::polish_at;
    use super::*;
    use crate::gallery;

    fn small(name: &str, size: u32) -> Scene {
        let mut d = gallery::description(name).expect("gallery");
        d.image.width = Some(size);
        d.image.height = Some(size);
        Scene::new(d, name).expect("valid")
    }

    /// `path_for` says what `render_fast_with` runs, without rendering.
    #[test]
    fn the_path_is_known_before_the_frame() {
        let plain = small("barth_sextic", 16);
        let mut shadowed = plain.clone();
        shadowed.lights[0].shadows = true;
        for scene in [&plain, &shadowed] {
            for precision in [Precision::Auto, Precision::F32, Precision::F64] {
                let options = FastOptions {
                    precision,
                    level: None,
                    ..FastOptions::default()
                };
                let ran = render_fast_with(scene, &options).expect("frame").path;
                assert_eq!(path_for(scene, &options), ran, "{precision:?}");
            }
        }
        assert!(matches!(
            path_for(&shadowed, &FastOptions::default()),
            FastPath::Reference("shadows")
        ));
    }

    /// Forced f32 and f64 packets, every instruction set, on the hard case of two clustered
    /// shells: the reference's mask and depth exactly (to storage).
    #[test]
    fn forced_precisions_find_the_first_of_two_clustered_shells() {
        // Spheres of radius 1 and 1 + δ: f dips below zero between them by about δ², which
        // f32 rounding flipped, and f32 packets returned the far side's root. Going right
        // past a left half is an emptiness decision, guarded like the others.
        for delta in [1e-2f64, 1e-3, 1e-4] {
            let r2 = (1.0 + delta) * (1.0 + delta);
            let mut d = crate::scene::SceneDescription::from_toml(
                &format!(
                    "[surface]\nequation = \"(x^2+y^2+z^2-1)*(x^2+y^2+z^2-{r2})\"\n\
                     [camera]\neye = [0, 0, 3]\n[clip]\nradius = 1.2\n"
                ),
                "shells",
            )
            .expect("scene");
            d.image.width = Some(48);
            d.image.height = Some(48);
            let scene = Scene::new(d, "shells").expect("scene");
            let reference = render::render_cpu(&scene).expect("reference");
            let fr = scene.frustum().expect("view");
            for level in SimdLevel::available() {
                for precision in [Precision::F32, Precision::F64] {
                    let options = FastOptions {
                        precision,
                        level: Some(level),
                        ..FastOptions::default()
                    };
                    let fast = render_fast_with(&scene, &options).expect("fast");
                    let e = crate::accuracy::compare(&fast.frame, &reference, &fr);
                    assert!(
                        e.mask_percent == 0.0 && e.depth_max <= 1e-6,
                        "δ {delta:e} {level:?} {precision:?}: {e:?} {:?}",
                        fast.counts
                    );
                }
            }
        }
    }

    /// Every gallery scene, every precision and instruction set: the same hit mask as the
    /// f64 reference renderer but for grazing pixels (≤ 0.5%, the hard-case catalogue's CPU
    /// bound), and the same depth to 1e-6 of the depth range on pixels both hit (the
    /// reference's tolerance 1e-9 in w plus f32 storage, 6e-8, with margin).
    /// f64 proves a piece empty only where it is: a ray with zeros at 0.3 and 0.3001 (a dip
    /// f32 cannot see) has its pieces left of 0.3 proved empty, and none that holds a zero.
    #[test]
    fn proofs_of_emptiness_refuse_pieces_with_a_zero() {
        // (s - 0.3)(s - 0.3001)(s + 1) in power form, to Bernstein, normalised.
        let power = {
            let (a, b) = (0.3, 0.3001);
            let quad = [a * b, -(a + b), 1.0];
            [quad[0], quad[0] + quad[1], quad[1] + quad[2], quad[2]]
        };
        let c = bernstein::from_power(&power);
        let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let c: Vec<f64> = c.iter().map(|x| x / scale).collect();
        let pieces = [
            (0, 0.0, 0.29),
            (0, 0.2999, 0.29999),
            (0, 0.31, 1.0),
            (0, 0.29, 0.30005),
            (0, 0.30005, 0.31),
            (0, 0.0, 1.0),
            (0, 0.5, 0.5),
        ];
        for level in SimdLevel::available() {
            let mut proved = [false; 7];
            let queue = Queue {
                coeffs: &c,
                stride: 1,
            };
            prove_empty(level, 4, queue, &pieces, &mut proved);
            assert_eq!(
                proved,
                [true, true, true, false, false, false, true],
                "{level:?}"
            );
        }
    }

    /// A frame does not depend on how rayon spreads its bands over threads: one thread and
    /// three give the same depth and iteration count at every pixel (the first split point
    /// comes from the row above only within a band, and a thread's scratch, which one thread
    /// carries through every band, holds nothing a band reads before writing it).
    #[test]
    fn frames_do_not_depend_on_the_threads() {
        let scene = small("barth_sextic", 96);
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| render_fast(&scene).expect("fast"))
        };
        let (one, three) = (on(1), on(3));
        let differs = (0..one.depth.len()).find(|&i| {
            one.depth[i].to_bits() != three.depth[i].to_bits()
                || one.iterations[i] != three.iterations[i]
                || one.rgba[4 * i..4 * i + 4] != three.rgba[4 * i..4 * i + 4]
        });
        assert_eq!(differs, None, "first pixel that differs");
    }

    /// A frame without the optional buffers is the full frame without them: the same image,
    /// flags and statistics, the depth, normals and iterations empty, and the depth alone the
    /// same bits; and a scene whose passes read a buffer gets it however it was asked for (fog
    /// reads depths, antialiasing depths and normals, the view modes what they show).
    #[test]
    fn buffers_left_out_change_nothing_else() {
        let with = |scene: &Scene, buffers| {
            render_fast_with(
                scene,
                &FastOptions {
                    buffers,
                    ..FastOptions::default()
                },
            )
            .expect("fast")
            .frame
        };
        let scene = small("barth_sextic", 96);
        let (all, image) = (
            with(&scene, FrameBuffers::ALL),
            with(&scene, FrameBuffers::IMAGE),
        );
        assert!(image.depth.is_empty() && image.normal.is_empty() && image.iterations.is_empty());
        assert_eq!(all.depth.len(), all.pixel_count());
        assert_eq!(all.normal.len(), all.pixel_count());
        assert_eq!(all.iterations.len(), all.pixel_count());
        assert!(all.iterations.iter().any(|&i| i > 0));
        assert_eq!(image.rgba, all.rgba);
        assert_eq!(image.flags, all.flags);
        assert_eq!(image.stats, all.stats);
        // Each buffer alone is the same as with all of them.
        let depth = with(
            &scene,
            FrameBuffers {
                depth: true,
                ..FrameBuffers::IMAGE
            },
        );
        let bits = |f: &Frame| f.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
        assert!(all.depth.iter().any(|d| d.is_finite()));
        assert_eq!(bits(&depth), bits(&all));
        assert!(depth.normal.is_empty() && depth.iterations.is_empty());
        let mut normals = scene.clone();
        normals.view_mode = crate::frame::ViewMode::Normals;
        let mut iterations = scene.clone();
        iterations.view_mode = crate::frame::ViewMode::Iterations;
        let mut depths = scene.clone();
        depths.view_mode = crate::frame::ViewMode::Depth;
        let mut antialiased = scene.clone();
        antialiased.effects.antialias = true;
        let mut fogged = scene.clone();
        fogged.effects.fog = true;
        fogged.effects.fog_density = 0.7;
        for (what, scene, depth, normal, iteration) in [
            ("normals view", &normals, false, true, false),
            ("iterations view", &iterations, false, false, true),
            ("depth view", &depths, true, false, false),
            ("antialiasing", &antialiased, true, true, false),
            ("fog", &fogged, true, false, false),
        ] {
            let f = with(scene, FrameBuffers::IMAGE);
            assert_eq!(!f.depth.is_empty(), depth, "{what}");
            assert_eq!(!f.normal.is_empty(), normal, "{what}");
            assert_eq!(!f.iterations.is_empty(), iteration, "{what}");
            let all = with(scene, FrameBuffers::ALL);
            assert_eq!(f.rgba, all.rgba, "{what}");
            assert_ne!(f.rgba, image.rgba, "{what} changes the picture");
        }
    }

    /// The seed from two rows is their line's point on this row a quarter of their difference
    /// deeper, whichever way the line runs, and is NaN without the second row, so that the
    /// row above's root alone seeds the ray then.
    #[test]
    fn predicted_roots_continue_the_rows_above() {
        assert!((predicted_root(0.5, 0.4) - 0.625).abs() < 1e-15);
        assert!((predicted_root(0.4, 0.5) - 0.325).abs() < 1e-15);
        assert!(predicted_root(0.5, f64::NAN).is_nan());
    }

    /// The search's step counts: each packet's loop runs one step more than the most
    /// subdivisions of its live lanes, for all of its lanes; the live lanes' steps are their
    /// subdivisions plus one each. Rays of cubic control polygons with their zero at various
    /// places, one of one sign (a miss at the first step) and one the reference must settle
    /// (not live), over more than two packets.
    #[test]
    fn search_steps_are_counted_per_packet() {
        struct F32Lanes;
        impl LaneKernel for F32Lanes {
            type Output = usize;
            // The search's lane counts.
            const WIDE: bool = true;
            fn run<const L32: usize, const L64: usize, const FMA: bool>(self) -> usize {
                L32
            }
        }
        let n = 7;
        let rays = 2 * 16 + 3;
        let mut queue = Vec::new();
        for r in 0..rays {
            let z = if r == 5 {
                1.5
            } else {
                0.013 + 0.029 * r as f64
            };
            let c: Vec<f64> = (0..n)
                .map(|k| (k as f64 / (n - 1) as f64 - z).powi(3) - 0.01)
                .collect();
            let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            queue.extend(c.iter().map(|x| x / scale));
        }
        let mut tolerance = vec![1e-5; rays];
        tolerance[3] = f64::NAN;
        let seed = vec![f64::NAN; rays];
        for level in SimdLevel::available() {
            let mut out = Vec::new();
            let coeffs = rays_inner(&queue, n);
            let queue = Queue {
                coeffs: &coeffs,
                stride: rays,
            };
            let (steps, live) =
                search_queue(level, n, false, queue, &tolerance, &seed, 200, &mut out);
            let lanes = dispatch(level, F32Lanes);
            let (mut want_steps, mut want_live) = (0, 0);
            for (packet, tolerance) in out.chunks(lanes).zip(tolerance.chunks(lanes)) {
                let lane_steps = packet
                    .iter()
                    .zip(tolerance)
                    .filter(|(_, t)| !t.is_nan())
                    .map(|(r, _)| u64::from(r.iterations) + 1);
                want_steps += lane_steps.clone().max().unwrap_or(0) * lanes as u64;
                want_live += lane_steps.sum::<u64>();
            }
            assert_eq!((steps, live), (want_steps, want_live), "{level:?}");
            assert!(live < steps && steps % lanes as u64 == 0, "{level:?}");
            assert_eq!(out[5].status, LaneStatus::Miss, "{level:?}");
            assert_eq!(out[5].iterations, 0, "{level:?}");
            assert!(out.iter().any(|r| r.iterations > 2), "{level:?}");
        }
        assert_eq!(search::ops_per_lane_step(7), 432);
        assert_eq!(search::ops_per_lane_step(13), 807);
    }

    /// The f32 search's doubts are exercised on the gallery, and lifted in f64 for most
    /// rays: the Barth sextic at 128² passes over doubtful pieces on many rays and searches
    /// few again (the frames themselves are checked against the reference below).
    #[test]
    fn doubts_are_proved_in_f64() {
        let scene = small("barth_sextic", 128);
        let fast = render_fast_with(
            &scene,
            &FastOptions {
                precision: Precision::F32,
                level: None,
                ..FastOptions::default()
            },
        )
        .expect("fast");
        let c = fast.counts;
        println!("{c:?}");
        assert!(c.doubts_proved > c.queued / 20, "{c:?}");
        assert!(c.unsure < c.doubts_proved / 10, "{c:?}");
    }

    /// A Barth decic ray at 512² whose seed (the root of the ray above) fell 4e-7 short of its
    /// first zero: the f32 search passed over a doubtful empty piece ending at the seed, and
    /// the next piece began at a coefficient whose sign rounding had flipped, so the zero was
    /// invisible to the rest of the search, which took the next one, 0.026 further. The doubt
    /// then ended at the seed, f64 proved that span empty, and the frame took the far zero
    /// (depth 7.2745 against the reference's 7.1681). Settled as a frame settles it
    /// (`packet_root`), the ray now gets its first zero at every level.
    #[test]
    fn a_doubt_reaches_the_bracket_of_the_answer() {
        let c = [
            0.15210439853741634,
            -0.0830306698608588,
            -0.04895370690039159,
            0.19517285974148216,
            -0.12472118409739628,
            -0.23997869122648263,
            0.7225976730597297,
            -1.0,
            0.8400395700050088,
            -0.3597483693592391,
            0.19340095768971047,
        ];
        let seed = 0.45939371881518676;
        let first = search_rays(SimdLevel::Scalar, c.len(), true, &c, 1e-12, 200)[0];
        assert_eq!(first.status, LaneStatus::Hit, "{first:?}");
        assert!((first.x - 0.459394).abs() < 1e-6, "{first:?}");
        for level in SimdLevel::available() {
            let x = packet_root(level, false, &c, 1e-9, seed);
            assert!(
                x.is_some_and(|x| (x - first.x).abs() < 1e-4),
                "{level:?}: {x:?}, first zero {}",
                first.x
            );
        }
    }

    #[test]
    fn packet_frames_match_the_reference() {
        for name in gallery::names() {
            let scene = small(name, 48);
            let reference = render::render_cpu(&scene).expect("reference");
            let fr = scene.frustum().expect("view");
            for level in SimdLevel::available() {
                for precision in [Precision::F32, Precision::F64] {
                    let fast = render_fast_with(
                        &scene,
                        &FastOptions {
                            precision,
                            level: Some(level),
                            ..FastOptions::default()
                        },
                    )
                    .expect("fast");
                    let e = crate::accuracy::compare(&fast.frame, &reference, &fr);
                    println!(
                        "{name} {level:?} {precision:?}: mask {:.3}% depth max {:.2e} {:?}",
                        e.mask_percent, e.depth_max, fast.counts
                    );
                    assert!(
                        e.mask_percent <= 0.5,
                        "{name} {level:?} {precision:?}: {e:?}"
                    );
                    assert!(e.depth_p99 <= 1e-6, "{name} {level:?} {precision:?}: {e:?}");
                    // Shading is the reference's arithmetic at a root within the tolerance:
                    // a byte may round the other way, by one level, nowhere more.
                    let worst = fast
                        .frame
                        .rgba
                        .iter()
                        .zip(&reference.rgba)
                        .enumerate()
                        .filter(|(i, _)| {
                            fast.frame.flags[i / 4].hit() && reference.flags[i / 4].hit()
                        })
                        .map(|(_, (a, b))| a.abs_diff(*b))
                        .max()
                        .unwrap_or(0);
                    assert!(
                        worst <= 1,
                        "{name} {level:?} {precision:?}: colours differ by {worst}"
                    );
                    // Normals: 1 − n·n_ref, worst over the pixels both hit.
                    let normal_error = (0..fast.frame.flags.len())
                        .filter(|&i| fast.frame.flags[i].hit() && reference.flags[i].hit())
                        .map(|i| {
                            let (a, b) = (fast.frame.normal[i], reference.normal[i]);
                            1.0 - f64::from(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
                        })
                        .fold(0.0f64, f64::max);
                    // Both normals are stored in f32 and the roots agree to the tolerance:
                    // 1 − n·n_ref of a few ε32 at most.
                    assert!(
                        normal_error <= 1e-5,
                        "{name} {level:?} {precision:?}: normals {normal_error:e}"
                    );
                    let background_differs = (0..fast.frame.flags.len())
                        .filter(|&i| !fast.frame.flags[i].hit() && !reference.flags[i].hit())
                        .any(|i| {
                            fast.frame.rgba[4 * i..4 * i + 4] != reference.rgba[4 * i..4 * i + 4]
                        });
                    assert!(!background_differs, "{name}: background");
                }
            }
        }
    }

    /// Every pixel of every gallery surface at 512², as `surfcast render` draws it (the best
    /// level, `Precision::Auto`): the same pixels hit as in the reference, and the depth
    /// within 1e-5 of the reference's, relative (f32 storage of roots that agree to the
    /// tolerance gives about 1e-7; before the doubt reached the answer's bracket, two Barth
    /// decic pixels were 1.5e-2 off).
    #[test]
    fn gallery_frames_match_the_reference_on_every_pixel() {
        for name in gallery::names() {
            let scene = gallery::scene(name)
                .and_then(|s| s.with_size(512, 512))
                .expect("scene");
            let reference = render::render_cpu(&scene).expect("reference");
            let fast = render_fast(&scene).expect("fast");
            assert_eq!(fast.depth.len(), reference.depth.len(), "{name}");
            for (i, (&a, &b)) in fast.depth.iter().zip(&reference.depth).enumerate() {
                let (row, column) = (i / 512, i % 512);
                assert_eq!(
                    a.is_finite(),
                    b.is_finite(),
                    "{name} ({row}, {column}): {a} against {b}"
                );
                if b.is_finite() {
                    assert!(
                        (a - b).abs() <= 1e-5 * b.abs(),
                        "{name} ({row}, {column}): {a} against {b}"
                    );
                }
            }
        }
    }

    /// A row's coefficients are c_k = Σ_ij g_ijk B_i(u) B_j(v) (`ray::ray_coefficients_direct`)
    /// on the pixels of its span, at every level, to within the rounding of the two: every
    /// term is a product of nonnegative B's with g, so each is within γ_m Σ_ij B_i B_j |g_ijk|
    /// of the exact sum, m = 2n + 1 for the row's two nested sums of n (fused or not) and
    /// m = n² + 2 for the direct one; twice their sum is the bound. The pixels outside the
    /// span keep what they held.
    #[test]
    fn row_coefficients_are_the_direct_sums() {
        for name in ["barth_sextic", "sarti_dodecic", "torus"] {
            let scene = small(name, 37);
            let frustum = scene.frustum().expect("view");
            let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
            let (width, n) = (frustum.width as usize, form.degree() + 1);
            let stride = row_stride(width);
            let g = form.coefficients();
            let basis = column_basis(&frustum, n, 0..width);
            let m = (n * n + 2 * n + 3) as f64;
            for level in SimdLevel::available() {
                for (r, span) in [(0, 0..width), (17, 5..29), (36, 3..4)] {
                    let v = frustum.v_of_row(r);
                    let mut out = vec![7.0; n * stride];
                    let row = RowCoefficients {
                        form: g,
                        basis: &basis,
                        stride,
                        v,
                        span: span.clone(),
                        out: &mut out,
                    };
                    row_coefficients_at(level, n, row);
                    let bv = bernstein::basis(n - 1, v);
                    for p in 0..width {
                        let u = frustum.u_of_column(p as u32);
                        let direct = crate::ray::ray_coefficients_direct(&form, u, v);
                        let bu = bernstein::basis(n - 1, u);
                        for (k, &want) in direct.iter().enumerate() {
                            let got = out[k * stride + p];
                            if !span.contains(&p) {
                                assert_eq!(got, 7.0, "{name} {level:?} ({p}, {r}) k {k}");
                                continue;
                            }
                            let size: f64 = (0..n * n)
                                .map(|ij| bu[ij / n] * bv[ij % n] * g[ij * n + k].abs())
                                .sum();
                            let bound = 2.0 * m * f64::EPSILON * size;
                            assert!(
                                (got - want).abs() <= bound,
                                "{name} {level:?} ({p}, {r}) k {k}: {got} against {want}, bound {bound:e}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The lanes' clip intervals are the scalar ones, bit for bit, at every level.
    #[test]
    fn clip_rows_equal_clip_interval() {
        let names = crate::gallery::names().chain(["dingdong_unclipped"]);
        for name in names {
            let scene = small(name, 37);
            let fr = scene.frustum().expect("view");
            for level in SimdLevel::available() {
                let mut row = Vec::new();
                for r in 0..fr.height {
                    let v = fr.v_of_row(r);
                    // Over the whole row, and over the row's columns as the frame clips it
                    // (outside them every ray must miss).
                    let columns = fr
                        .row_columns(r)
                        .map_or(0..0, |c| c.start as usize..c.end as usize);
                    for span in [0..fr.width as usize, columns] {
                        clip_row(level, &fr, v, span.clone(), &mut row);
                        for p in 0..fr.width {
                            let expected = fr.clip_interval(fr.u_of_column(p), v);
                            let got = row[p as usize];
                            let got = (!got.0.is_nan()).then_some(got);
                            assert_eq!(got, expected, "{name} {level:?} ({p}, {r}) of {span:?}");
                        }
                    }
                }
            }
        }
    }

    /// How far f64 rounding of the coefficients alone can move the zero z: 1e3 ε Σ|c_k| /
    /// |p'(z)| (the first-order perturbation bound, with room for the finders' own rounding).
    fn conditioning(c: &[f64], z: f64) -> f64 {
        let slope = bernstein::eval(&bernstein::derivative(c), z).abs();
        1e3 * f64::EPSILON * c.iter().map(|x| x.abs()).sum::<f64>() / slope
    }

    /// The packet search as a frame runs it on one ray: the packet's answer, polished, or the
    /// f64 reference where the packet is unsure or its bracket shows no sign change.
    fn packet_root(
        level: SimdLevel,
        f64_search: bool,
        c: &[f64],
        tolerance: f64,
        seed: f64,
    ) -> Option<f64> {
        let n = c.len();
        let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let c: Vec<f64> = c.iter().map(|x| x / scale).collect();
        let tol32 = search_tolerance(tolerance, 1.0);
        let mut out = Vec::new();
        let queue = Queue {
            coeffs: &c,
            stride: 1,
        };
        search_queue(
            level,
            n,
            f64_search,
            queue,
            &[tol32],
            &[seed],
            200,
            &mut out,
        );
        let res = out[0];
        let settings = crate::RootSettings {
            tolerance,
            ..Default::default()
        };
        let reference =
            || roots::smallest_root(&c, 0.0, 1.0, &settings, &mut RootScratch::default()).root;
        // A doubtful piece as the frame settles it: proved empty in f64, or the reference.
        if !res.doubt.is_nan() && matches!(res.status, LaneStatus::Miss | LaneStatus::Hit) {
            let mut proved = [false];
            prove_empty(
                level,
                n,
                queue,
                &[(0, res.doubt, doubt_span_end(&res))],
                &mut proved,
            );
            if !proved[0] {
                return reference();
            }
        }
        match res.status {
            LaneStatus::Miss => None,
            LaneStatus::Hit => {
                polish_at(level, &c, res, tolerance).map_or_else(reference, |(x, _)| Some(x))
            }
            _ => reference(),
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(120))]

        /// Planted zeros and complex pairs, degrees 1 to 12: at every instruction set, in f32
        /// and f64, the smallest zero in [0, 1] is found to 1e-9 (or none where there is none),
        /// as the f64 finders find it, with and without a first split point (a neighbour's root).
        #[test]
        fn packets_find_the_smallest_planted_zero(
            roots in proptest::collection::vec(-0.5f64..1.5, 1..7),
            pairs in proptest::collection::vec((0.0f64..1.0, 1e-3f64..0.3), 0..3),
            seed in 0.0f64..1.0,
        ) {
            let mut sorted = roots.clone();
            sorted.sort_by(f64::total_cmp);
            proptest::prop_assume!(sorted.windows(2).all(|w| w[1] - w[0] > 1e-3));
            proptest::prop_assume!(roots.iter().all(|r| r.abs() > 1e-3 && (r - 1.0).abs() > 1e-3));
            let z = roots.iter().copied().filter(|r| (0.0..=1.0).contains(r)).fold(f64::INFINITY, f64::min);
            let c = crate::roots::tests::planted(&roots, &pairs, 1.0);
            for level in SimdLevel::available() {
                for (f64_search, seed) in [(false, f64::NAN), (true, f64::NAN), (false, seed), (true, seed)] {
                    let x = packet_root(level, f64_search, &c, 1e-10, seed);
                    if z.is_finite() {
                        let x = x.unwrap_or(f64::NAN);
                        let bound = 1e-9 + conditioning(&c, z);
                        proptest::prop_assert!((x - z).abs() < bound, "{level:?} f64 {f64_search}: {x} vs {z} (bound {bound:e})");
                    } else {
                        proptest::prop_assert!(x.is_none(), "{level:?} f64 {f64_search}: {x:?} without a zero");
                    }
                }
            }
        }
    }

    /// At AVX-512 the search's triangle and row selects run on 512-bit vectors
    /// (`lanes::Wide`): the same bits as the lane loops, for both float types, a small and
    /// the largest packet degree. (On a CPU without AVX-512 there is nothing to compare.)
    #[test]
    fn wide_triangles_and_blends_are_the_lane_loops() {
        fn check<T: lanes::Real, const N: usize, const L: usize>() {
            let Some(simd) = lanes::wide::<T, L>() else {
                eprintln!("no 512-bit level here: nothing to compare");
                return;
            };
            let mut x = 0.3f64;
            let mut next = || {
                x = (x * 3.7 + 0.11).fract();
                x
            };
            let mut b = [[T::ZERO; L]; N];
            let mut other = [[T::ZERO; L]; N];
            let mut t = [T::ZERO; L];
            let mut mask = [T::Mask::default(); L];
            for l in 0..L {
                for k in 0..N {
                    b[k][l] = T::from_f64(2.0 * next() - 1.0);
                    other[k][l] = T::from_f64(2.0 * next() - 1.0);
                }
                t[l] = T::from_f64(next());
                mask[l] = lanes::mask::<T>(next() < 0.5);
            }
            let bits = |rows: &[[T; L]; N]| -> Vec<u64> {
                rows.iter()
                    .flatten()
                    .map(|v| v.to_f64().to_bits())
                    .collect()
            };
            let (left, right) = search::subdivide::<T, N, L, true>(None, b, &t);
            let (wide_left, wide_right) = search::subdivide::<T, N, L, true>(Some(simd), b, &t);
            assert_eq!(bits(&left), bits(&wide_left), "N = {N}, L = {L}");
            assert_eq!(bits(&right), bits(&wide_right), "N = {N}, L = {L}");
            let (mut blended, mut wide_blended) = (b, b);
            lanes::blend_rows(None, &mask, &other, &mut blended);
            lanes::blend_rows(Some(simd), &mask, &other, &mut wide_blended);
            assert_eq!(bits(&blended), bits(&wide_blended), "N = {N}, L = {L}");
            assert_ne!(bits(&blended), bits(&b), "the masks pick some of `other`");
        }
        check::<f32, 7, 16>();
        check::<f32, 17, 16>();
        check::<f64, 7, 8>();
        check::<f64, 17, 8>();
    }
}

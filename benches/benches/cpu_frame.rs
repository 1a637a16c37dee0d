//! The CPU fast path (`surfcast_core::packet`): whole frames against the f64 reference
//! renderer, the packet search alone at every instruction set this CPU has (f32 and f64),
//! and the PNG encoder's settings.
//!
//! `cargo bench -p surfcast-benches --bench cpu_frame` (criterion; pass options after `--`).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use surfcast_core::output::{PNG_ENCODING, PngEncoding};
use surfcast_core::packet::{self, FastOptions, Precision, SimdLevel};
use surfcast_core::roots::{RootScratch, smallest_root};
use surfcast_core::{FrustumForm, RootFinder, RootSettings, Scene, gallery, ray, render_cpu};

const SIZE: u32 = 512;

fn scene(name: &str, size: u32) -> Scene {
    gallery::scene(name)
        .expect("gallery")
        .with_size(size, size)
        .expect("size")
}

/// Whole frames at 512x512 (what `surfcast render` does between parsing and writing).
fn frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("cpu_frame_512");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    for name in ["barth_sextic", "sarti_dodecic"] {
        let s = scene(name, SIZE);
        for (label, precision) in [("f32", Precision::F32), ("f64", Precision::F64)] {
            let options = FastOptions {
                precision,
                level: None,
                ..FastOptions::default()
            };
            group.bench_function(BenchmarkId::new(format!("packet_{label}"), name), |b| {
                b.iter(|| packet::render_fast_with(black_box(&s), &options).expect("frame"))
            });
        }
        group.bench_function(BenchmarkId::new("reference", name), |b| {
            b.iter(|| render_cpu(black_box(&s)).expect("frame"))
        });
    }
    group.finish();
}

/// The rays of a view that need a search (their clip-restricted coefficients change sign),
/// as the packet path queues them: each of d + 1 coefficients, on [0, 1].
fn queued_rays(name: &str, size: u32) -> (usize, Vec<f64>) {
    let s = scene(name, size);
    let fr = s.frustum().expect("view");
    let g = FrustumForm::by_interpolation(&s.polynomial, &fr);
    let n = g.degree() + 1;
    let mut out = Vec::new();
    for r in 0..size {
        for p in 0..size {
            let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
            if let Some((w0, w1)) = fr.clip_interval(u, v) {
                let mut c = ray::ray_coefficients_direct(&g, u, v);
                ray::restrict_to_clip(&mut c, w0, w1);
                if !(c.iter().all(|&x| x > 0.0) || c.iter().all(|&x| x < 0.0)) {
                    out.extend(c);
                }
            }
        }
    }
    (n, out)
}

/// The root search alone on one thread: the packet search at each instruction set and
/// float type, against the reference's scalar f64 Bézier subdivision and knot insertion on
/// the same rays (tolerance 1e-5 in s for the packets, as the fast path runs them before
/// the f64 polish; the scalar finders at the same tolerance).
fn search(c: &mut Criterion) {
    let mut group = c.benchmark_group("packet_search_256");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    for name in ["barth_sextic", "sarti_dodecic"] {
        let (n, rays) = queued_rays(name, 256);
        let probe = packet::search_rays(SimdLevel::Scalar, n, false, &rays, 1e-5, 200);
        let total: u32 = probe.iter().map(|r| r.iterations).sum();
        let packet_max: u32 = probe
            .chunks(8)
            .map(|p| p.iter().map(|r| r.iterations).max().unwrap_or(0))
            .sum();
        eprintln!(
            "{name}: {} queued rays at 256x256; f32 subdivisions per ray {:.2}, per packet of 8 (max of its lanes) {:.2}",
            rays.len() / n,
            f64::from(total) / probe.len() as f64,
            f64::from(packet_max) / probe.chunks(8).len() as f64
        );
        for level in SimdLevel::available() {
            for (label, f64_search) in [("f32", false), ("f64", true)] {
                group.bench_function(
                    BenchmarkId::new(format!("{}_{label}", level.name()), name),
                    |b| {
                        b.iter(|| {
                            packet::search_rays(level, n, f64_search, black_box(&rays), 1e-5, 200)
                        })
                    },
                );
            }
        }
        for finder in [RootFinder::BezierSubdivision, RootFinder::KnotInsertion] {
            let settings = RootSettings {
                finder,
                tolerance: 1e-5,
                ..RootSettings::default()
            };
            group.bench_function(
                BenchmarkId::new(format!("scalar_f64_{}", finder.name()), name),
                |b| {
                    let mut scratch = RootScratch::default();
                    b.iter(|| {
                        rays.chunks(n)
                            .filter(|c| {
                                smallest_root(c, 0.0, 1.0, &settings, &mut scratch)
                                    .root
                                    .is_some()
                            })
                            .count()
                    })
                },
            );
        }
    }
    group.finish();
}

/// PNG encoding of a 512x512 Barth sextic frame with the writers' encoding and at each of
/// the png crate's presets; the sizes are printed once.
fn png_write(c: &mut Criterion) {
    let frame = packet::render_fast(&scene("barth_sextic", SIZE)).expect("frame");
    let mut group = c.benchmark_group("png_write_512");
    let preset = PngEncoding::Preset;
    for (label, compression) in [
        ("writers", PNG_ENCODING),
        ("no_compression", preset(png::Compression::NoCompression)),
        ("fastest", preset(png::Compression::Fastest)),
        ("fast", preset(png::Compression::Fast)),
        ("balanced", preset(png::Compression::Balanced)),
        ("high", preset(png::Compression::High)),
    ] {
        let mut bytes = Vec::new();
        frame
            .encode_png(&mut bytes, &[], compression)
            .expect("encodes");
        eprintln!("png {label}: {} bytes", bytes.len());
        group.bench_function(label, |b| {
            b.iter(|| {
                let mut out = Vec::with_capacity(1 << 20);
                frame
                    .encode_png(&mut out, &[], compression)
                    .expect("encodes");
                out
            })
        });
    }
    group.finish();
}

criterion_group!(benches, frames, search, png_write);
criterion_main!(benches);

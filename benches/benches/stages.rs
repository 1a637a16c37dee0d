//! What each stage of the CPU reference pipeline costs, and what accuracy costs in time.
//!
//! `cargo bench -p surfcast-benches` (criterion; pass options after `--`).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use surfcast_core::roots::{RootScratch, smallest_root};
use surfcast_core::{FrustumForm, RootFinder, RootSettings, gallery, ray, render_cpu};

const SCENES: [&str; 5] = [
    "torus",
    "cayley_cubic",
    "barth_sextic",
    "chmutov_octic",
    "sarti_dodecic",
];

fn frustum_form(c: &mut Criterion) {
    let mut group = c.benchmark_group("frustum_form");
    for name in SCENES {
        let scene = gallery::scene(name).expect("gallery");
        let frustum = scene.frustum().expect("valid view");
        group.bench_function(BenchmarkId::new("interpolation", name), |b| {
            b.iter(|| FrustumForm::by_interpolation(black_box(&scene.polynomial), &frustum))
        });
    }
    group.finish();
}

/// Ray polynomials of a 64x64 view: the inputs of the root-finder benchmarks.
fn ray_polynomials(name: &str) -> Vec<(Vec<f64>, f64, f64)> {
    let mut d = gallery::description(name).expect("gallery");
    d.image.width = Some(64);
    d.image.height = Some(64);
    let scene = surfcast_core::Scene::new(d, name).expect("valid");
    let fr = scene.frustum().expect("valid view");
    let g = FrustumForm::by_interpolation(&scene.polynomial, &fr);
    let mut out = Vec::new();
    for r in 0..64 {
        for p in 0..64 {
            let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
            if let Some((w0, w1)) = fr.clip_interval(u, v) {
                let mut c = ray::ray_coefficients_direct(&g, u, v);
                ray::restrict_to_clip(&mut c, w0, w1);
                out.push((c, w0, w1));
            }
        }
    }
    out
}

fn roots_by_tolerance(c: &mut Criterion) {
    let mut group = c.benchmark_group("roots_64x64");
    for name in ["torus", "barth_sextic", "sarti_dodecic"] {
        let rays = ray_polynomials(name);
        for finder in RootFinder::ALL {
            for tolerance in [1e-3, 1e-6, 1e-9, 1e-12] {
                let settings = RootSettings {
                    finder,
                    tolerance,
                    max_iterations: 500,
                    ..Default::default()
                };
                let id = BenchmarkId::new(
                    format!("{name}/{}", finder.name()),
                    format!("{tolerance:e}"),
                );
                group.bench_function(id, |b| {
                    let mut scratch = RootScratch::default();
                    b.iter(|| {
                        rays.iter()
                            .filter_map(|(c, w0, w1)| {
                                smallest_root(c, *w0, *w1, &settings, &mut scratch).root
                            })
                            .count()
                    })
                });
            }
        }
    }
    group.finish();
}

fn render_128(c: &mut Criterion) {
    let mut group = c.benchmark_group("render_cpu_128x128");
    for name in SCENES {
        let mut d = gallery::description(name).expect("gallery");
        d.image.width = Some(128);
        d.image.height = Some(128);
        let scene = surfcast_core::Scene::new(d, name).expect("valid");
        group.bench_function(name, |b| {
            b.iter(|| render_cpu(black_box(&scene)).expect("render"))
        });
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = frustum_form, roots_by_tolerance, render_128
}
criterion_main!(benches);

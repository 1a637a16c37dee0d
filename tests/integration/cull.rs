//! Empty-space skipping: the tile w-ranges hold every hit of the CPU reference, the GPU pass
//! matches its CPU twin, and culling never changes a hit of the GPU frame.

use surfcast_core::cull::{self, TILE};
use surfcast_core::vff::FrustumForm;
use surfcast_core::{Scene, gallery, render_cpu};
use surfcast_gpu::{Renderer, RendererOptions, testing};

fn sized(name: &str, width: u32, height: u32) -> Scene {
    gallery::scene(name)
        .and_then(|s| s.with_size(width, height))
        .expect("gallery")
}

/// Every hit of the f64 CPU renderer lies in its tile's w-range (the bound is exact
/// arithmetic on the form, evaluated in f64: no margin), and culled tiles hold no hit.
#[test]
fn tile_ranges_hold_every_hit_of_the_cpu_reference() {
    let mut culled_somewhere = 0;
    for name in gallery::names() {
        let scene = sized(name, 96, 72);
        let frustum = scene.frustum().expect("view");
        let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
        let ranges = cull::tile_ranges(&form, &frustum, 0.0);
        let frame = render_cpu(&scene).expect("cpu");
        let across = frustum.width.div_ceil(TILE);
        let span = frustum.z_far - frustum.z_near;
        for row in 0..frustum.height {
            for col in 0..frustum.width {
                let i = (row * frustum.width + col) as usize;
                if !frame.flags[i].hit() {
                    continue;
                }
                let tile = ((row / TILE) * across + col / TILE) as usize;
                let w = (f64::from(frame.depth[i]) - frustum.z_near) / span;
                let range = ranges[tile].unwrap_or_else(|| {
                    panic!("{name}: pixel ({col}, {row}) hits in a culled tile")
                });
                // The depth is stored in f32: w to a few 1e-7.
                assert!(
                    w >= range[0] - 1e-6 && w <= range[1] + 1e-6,
                    "{name}: pixel ({col}, {row}) hits at w = {w}, outside {range:?}"
                );
            }
        }
        culled_somewhere += ranges.iter().filter(|r| r.is_none()).count();
    }
    assert!(culled_somewhere > 0, "the gallery has empty tiles");
}

/// The GPU pass (f32) against its f64 twin, both with the rounding margin: the culled tiles
/// agree but for tiles whose bound lies within f32 rounding of zero (at most 1%), and the
/// w-ranges agree to 1e-4 (f32 restriction and crossing arithmetic on values of size
/// max |g_ijk|, over slopes that can be small near the ends of a range).
#[test]
fn tile_bounds_match_the_cpu_twin() {
    let Some(ctx) = testing::context_or_skip("tile_bounds_match_the_cpu_twin") else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders");
    for name in ["torus", "barth_sextic", "kummer_quartic", "chmutov_octic"] {
        let scene = sized(name, 128, 96);
        let frustum = scene.frustum().expect("view");
        let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
        let margin = cull::rounding_margin(form.degree()) * form.max_abs();
        let cpu = cull::tile_ranges(&form, &frustum, margin);
        let gpu = renderer
            .tile_bounds(&scene, &frustum, &form, margin as f32)
            .expect("gpu");
        assert_eq!(cpu.len(), gpu.len());
        let mut disagree = 0;
        let mut worst: f64 = 0.0;
        for (c, g) in cpu.iter().zip(&gpu) {
            let g_range = (g[0] <= g[1]).then_some(*g);
            match (c, g_range) {
                (Some(c), Some(g)) => {
                    worst = worst
                        .max((c[0] - f64::from(g[0])).abs())
                        .max((c[1] - f64::from(g[1])).abs());
                }
                (None, None) => {}
                _ => disagree += 1,
            }
        }
        let culled = cpu.iter().filter(|r| r.is_none()).count();
        assert!(
            disagree * 100 <= cpu.len(),
            "{name}: {disagree} of {} tiles disagree",
            cpu.len()
        );
        assert!(worst < 1e-4, "{name}: w-ranges differ by {worst}");
        eprintln!("{name}: {culled} of {} tiles culled", cpu.len());
    }
}

/// Culling never changes a hit, or anything else: on every gallery scene and the effect
/// examples (singular points, shadows, transparency, box and no clipping among them), the
/// culled and unculled GPU frames are the same bytes (image, depth, normals, flags). The
/// tiles it skips are exactly tiles whose rays the unculled frame finds no root on: the
/// margin covers the f32 rounding and the singular pass's threshold.
#[test]
fn culling_never_changes_a_hit() {
    let Some(ctx) = testing::context_or_skip("culling_never_changes_a_hit") else {
        return;
    };
    let culled = Renderer::new(
        &ctx,
        RendererOptions {
            cull: true,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders");
    let plain = Renderer::new(
        &ctx,
        RendererOptions {
            cull: false,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders");
    let mut skipped = 0;
    for name in gallery::names().chain(gallery::effect_names()) {
        let scene = sized(name, 64, 48);
        let a = culled.render(&scene).expect("culled");
        let b = plain.render(&scene).expect("plain");
        assert!(a.timings.iter().any(|t| t.stage == "tile_bounds"), "{name}");
        assert!(
            !b.timings.iter().any(|t| t.stage == "tile_bounds"),
            "{name}"
        );
        assert!(a.rgba == b.rgba, "{name}: image");
        assert!(a.depth == b.depth, "{name}: depth");
        assert!(a.normal == b.normal, "{name}: normals");
        assert!(a.flags == b.flags, "{name}: flags");
        assert!(a.stats.rays_searched <= b.stats.rays_searched, "{name}");
        skipped += b.stats.rays_searched - a.stats.rays_searched;
    }
    assert!(skipped > 0, "some searched rays were skipped");
}

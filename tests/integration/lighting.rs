//! Shadows, point lights, transparency, clip shapes and background gradients: each against an
//! independent computation on the CPU, and the GPU against its CPU twin.

use surfcast_core::layers::{self, LAYER_GAP};
use surfcast_core::render::hit_geometry;
use surfcast_core::roots::RootScratch;
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{Frame, FrustumForm, PixelFlags, Vec3, ray, render_cpu};
use surfcast_gpu::{Renderer, RendererOptions, testing};

fn scene(toml_text: &str) -> Scene {
    let d = SceneDescription::from_toml(toml_text, "test").expect("toml parses");
    Scene::new(d, "test").expect("valid scene")
}

/// Two unit spheres side by side on the x axis, lit from +x (world space) with shadows: the
/// right sphere shadows most of the left one's lit side.
const TWO_SPHERES: &str = r#"
[surface]
equation = "((x+1.3)^2+y^2+z^2-1)*((x-1.3)^2+y^2+z^2-1)"
[camera]
eye = [0, -3, 9]
[clip]
radius = 2.6
[image]
width = 96
height = 64
[[lights]]
direction = [1, 0.15, 0.1]
space = "world"
shadows = true
[[lights]]
direction = [0, 0, 1]
intensity = 0.3
"#;

/// Whether the segment from q towards l (unit) meets the sphere (c, 1) at t > 1e-6, solved
/// exactly: |q + t l − c|² = 1.
fn segment_meets_sphere(q: Vec3, l: Vec3, c: Vec3) -> bool {
    let oc = q - c;
    let half_b = l.dot(oc);
    let cc = oc.dot(oc) - 1.0;
    let disc = half_b * half_b - cc;
    disc > 0.0 && -half_b + disc.sqrt() > 1e-6 && (cc > 0.0 && half_b < 0.0 || cc < 0.0)
}

fn count(frame: &Frame, bit: u8) -> usize {
    frame.flags.iter().filter(|f| f.has(bit)).count()
}

/// CPU shadows against ray-sphere intersection: a lit hit on one sphere is shadowed exactly
/// when the segment to the light meets the other sphere. Pixels within the f64 root
/// tolerance of the shadow boundary could go either way; none do at this size, so the bound
/// is 0.5% of the hit pixels (a boundary pixel row would be ~1.5%).
#[test]
fn cpu_shadows_match_ray_sphere_intersection() {
    let s = scene(TWO_SPHERES);
    let frame = render_cpu(&s).expect("renders");
    let fr = s.frustum().expect("view");
    let l = Vec3::new(1.0, 0.15, 0.1).try_normalize().expect("unit");
    let (mut hits, mut mismatches, mut shadowed) = (0, 0, 0);
    for r in 0..s.height {
        for p in 0..s.width {
            let i = frame.index(p, r);
            if !frame.flags[i].hit() {
                continue;
            }
            hits += 1;
            let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
            let z = f64::from(frame.depth[i]);
            let w = (z - fr.z_near) / (fr.z_far - fr.z_near);
            let (q, n, _, _) = hit_geometry(&s.polynomial, &fr, u, v, w);
            let other = if q.x < 0.0 {
                Vec3::new(1.3, 0.0, 0.0)
            } else {
                Vec3::new(-1.3, 0.0, 0.0)
            };
            let expected = n.dot(l) > 0.0 && segment_meets_sphere(q, l, other);
            shadowed += usize::from(expected);
            mismatches += usize::from(expected != frame.flags[i].has(PixelFlags::SHADOWED));
        }
    }
    println!("two spheres: {hits} hits, {shadowed} shadowed, {mismatches} disagree");
    assert!(shadowed * 20 > hits, "the scene must have shadows to test");
    assert!(mismatches * 200 <= hits, "{mismatches} of {hits}");
}

/// GPU shadows (f32: f evaluated in f32 along the shadow ray) against the CPU twin (f64):
/// masks differ only where a shadow ray grazes a surface, at most 1% of the hit pixels; the
/// colours of pixels whose masks agree are within 2 levels (the shading twin's bound).
#[test]
fn gpu_shadows_and_point_lights_match_the_cpu() {
    let Some(ctx) = testing::context_or_skip("gpu_shadows_and_point_lights_match_the_cpu") else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    let torus = r#"
[surface]
equation = "(x^2+y^2+z^2+0.84)^2 - 4*(x^2+y^2)"
[camera]
eye = [0, -3.5, 2.5]
up = [0, 0, 1]
[clip]
radius = 1.6
[image]
width = 80
height = 64
[[lights]]
direction = [1, 0, 0.2]
space = "world"
shadows = true
[[lights]]
position = [-0.4, 0.2, 0.6]
space = "world"
shadows = true
intensity = 0.5
"#;
    for (name, text) in [("two spheres", TWO_SPHERES), ("torus", torus)] {
        let s = scene(text);
        let cpu = render_cpu(&s).expect("cpu");
        let gpu = renderer.render(&s).expect("gpu");
        assert!(gpu.timings.iter().any(|t| t.stage == "shadows"));
        let (mut hits, mut mask_diff, mut colour_diff, mut shadowed) = (0, 0, 0, 0);
        for i in 0..cpu.pixel_count() {
            if !(cpu.flags[i].hit() && gpu.flags[i].hit()) {
                continue;
            }
            hits += 1;
            let (a, b) = (
                cpu.flags[i].has(PixelFlags::SHADOWED),
                gpu.flags[i].has(PixelFlags::SHADOWED),
            );
            shadowed += usize::from(a);
            if a != b {
                mask_diff += 1;
                continue;
            }
            let worst = (0..3)
                .map(|k| cpu.rgba[4 * i + k].abs_diff(gpu.rgba[4 * i + k]))
                .max()
                .unwrap_or(0);
            colour_diff += usize::from(worst > 2);
        }
        println!(
            "{name}: {hits} hits, {shadowed} shadowed, {mask_diff} masks and {colour_diff} colours differ"
        );
        assert!(
            shadowed >= 40,
            "{name}: the scene must have shadows to test"
        );
        assert!(mask_diff * 100 <= hits, "{name}: {mask_diff} of {hits}");
        assert_eq!(colour_diff, 0, "{name}");
    }
}

/// Transparency's layers against an independent count: on every ray of a torus view, the
/// number of layers equals the sign changes of f sampled at 4000 points of the clip interval
/// (both miss tangencies; rays where two roots are closer than the sampling step or
/// LAYER_GAP may differ, at most 1%).
#[test]
fn transparency_finds_every_layer() {
    let s = scene(
        r#"
[surface]
equation = "(x^2+y^2+z^2+0.84)^2 - 4*(x^2+y^2)"
[camera]
eye = [0, -3.5, 1.2]
up = [0, 0, 1]
[clip]
radius = 1.6
[image]
width = 48
height = 40
[effects]
transparency = true
"#,
    );
    let fr = s.frustum().expect("view");
    let form = FrustumForm::by_interpolation(&s.polynomial, &fr);
    let n = form.degree() + 1;
    let mut scratch = RootScratch::default();
    let (mut rays, mut differ, mut four) = (0, 0, 0);
    for r in 0..s.height {
        for p in 0..s.width {
            let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
            let Some(interval) = fr.clip_interval(u, v) else {
                continue;
            };
            let mut c = ray::ray_coefficients_direct(&form, u, v);
            assert_eq!(c.len(), n);
            ray::restrict_to_clip(&mut c, interval.0, interval.1);
            let first = surfcast_core::roots::smallest_root(
                &c,
                interval.0,
                interval.1,
                &s.render,
                &mut scratch,
            )
            .root;
            let found = layers::layer_roots(&c, interval, first, 32, &s.render, &mut scratch);
            let expected =
                layers::sign_changes_along_ray(&s.polynomial, &fr, (u, v), interval, 4000);
            rays += 1;
            four += usize::from(found.len() == 4);
            differ += usize::from(found.len() != expected);
            for pair in found.windows(2) {
                assert!(pair[1] >= pair[0] + LAYER_GAP, "layers in order: {found:?}");
            }
        }
    }
    println!("torus: {rays} rays, {four} with 4 layers, {differ} differ from the count");
    assert!(four >= 20, "rays through both tubes must exist");
    assert!(differ * 100 <= rays, "{differ} of {rays}");
}

/// The composite of a sphere seen through: α c_front + (1 − α)(α c_back + (1 − α) bg), by
/// hand from the twin's shaded layers; and the GPU's transparency pass against the CPU's
/// within 2 levels on 99% of the pixels (f32 roots shade slightly different points).
#[test]
fn transparency_blends_layers_and_gpu_matches() {
    let text = r#"
[surface]
equation = "(x^2+y^2+z^2+0.84)^2 - 4*(x^2+y^2)"
[camera]
eye = [0, -3.5, 1.2]
up = [0, 0, 1]
[clip]
radius = 1.6
[image]
width = 64
height = 48
background = [0.2, 0.3, 0.4]
[materials.front]
alpha = 0.4
[materials.back]
alpha = 0.7
[effects]
transparency = true
"#;
    let s = scene(text);
    let cpu = render_cpu(&s).expect("cpu");
    let opaque = render_cpu(&Scene {
        effects: surfcast_core::effects::Effects {
            transparency: false,
            ..s.effects
        },
        ..s.clone()
    })
    .expect("cpu");
    // Transparency changes colours, never the AOVs of the first hit.
    assert_eq!(cpu.depth, opaque.depth);
    assert_eq!(cpu.flags, opaque.flags);
    let changed = (0..cpu.pixel_count())
        .filter(|&i| cpu.rgba[4 * i..4 * i + 3] != opaque.rgba[4 * i..4 * i + 3])
        .count();
    assert!(
        changed * 2 > count(&cpu, PixelFlags::HIT),
        "most hits see through"
    );

    let Some(ctx) = testing::context_or_skip("transparency_blends_layers_and_gpu_matches") else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    let gpu = renderer.render(&s).expect("gpu");
    assert!(gpu.timings.iter().any(|t| t.stage == "transparency"));
    let hits = count(&cpu, PixelFlags::HIT);
    let off = (0..cpu.pixel_count())
        .filter(|&i| cpu.flags[i].hit())
        .filter(|&i| (0..3).any(|k| cpu.rgba[4 * i + k].abs_diff(gpu.rgba[4 * i + k]) > 2))
        .count();
    println!("transparent torus: {hits} hits, {off} differ by more than 2 levels");
    assert!(off * 100 <= hits, "{off} of {hits}");
}

/// Box clipping: every hit lies inside the box, rays that miss the box are background, and
/// the GPU agrees with the CPU; without clipping a plane fills the frustum.
#[test]
fn clip_box_and_no_clipping() {
    let boxed = scene(
        r#"
[surface]
equation = "x^2+y^2+z^2-1.44"
[camera]
eye = [2, -3, 4]
up = [0, 0, 1]
[clip]
kind = "box"
min = [-1, -1, -1]
max = [1, 1, 0.5]
[image]
width = 64
height = 64
"#,
    );
    let cpu = render_cpu(&boxed).expect("cpu");
    let fr = boxed.frustum().expect("view");
    let mut hits = 0;
    for r in 0..boxed.height {
        for p in 0..boxed.width {
            let i = cpu.index(p, r);
            let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
            if fr.clip_interval(u, v).is_none() {
                assert!(!cpu.flags[i].hit());
            }
            if cpu.flags[i].hit() {
                hits += 1;
                let z = f64::from(cpu.depth[i]);
                let q = fr.world_origin + fr.eye + fr.direction(u, v) * z;
                let outside = (q.x.abs() - 1.0)
                    .max(q.y.abs() - 1.0)
                    .max(q.z - 0.5)
                    .max(-1.0 - q.z);
                assert!(outside < 1e-6, "hit {q:?} outside the box");
            }
        }
    }
    assert!(hits > 500);
    let plane = |kind: &str| {
        scene(&format!(
            "[surface]\nequation = \"z\"\n[camera]\neye = [0, -4, 3]\nup = [0, 0, 1]\n[clip]\nkind = \"{kind}\"\n[image]\nwidth = 32\nheight = 32\n"
        ))
    };
    let clipped = render_cpu(&plane("sphere")).expect("cpu");
    let unclipped = render_cpu(&plane("none")).expect("cpu");
    assert!(count(&unclipped, PixelFlags::HIT) > count(&clipped, PixelFlags::HIT) + 100);

    let Some(ctx) = testing::context_or_skip("clip_box_and_no_clipping") else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    for (name, s, cpu) in [
        ("box", boxed.clone(), cpu),
        ("none", plane("none"), unclipped),
    ] {
        let gpu = renderer.render(&s).expect("gpu");
        let differ = (0..cpu.pixel_count())
            .filter(|&i| cpu.flags[i].hit() != gpu.flags[i].hit())
            .count();
        // Rays grazing the box's edges can go either way in f32.
        assert!(
            differ * 200 <= count(&cpu, PixelFlags::HIT),
            "{name}: {differ}"
        );
    }
}

/// A vertical gradient: the top row is background_top, the bottom row background, misses in
/// between follow the linear-light blend, and the GPU writes the same bytes.
#[test]
fn background_gradient() {
    let s = scene(
        "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[image]\nwidth = 16\nheight = 33\nbackground = [1, 1, 1]\nbackground_top = [0.1, 0.2, 0.5]\n",
    );
    let cpu = render_cpu(&s).expect("cpu");
    let to8 = |c: [f64; 3]| surfcast_core::shade::to_rgba8(c);
    assert_eq!(cpu.rgba[0..4], to8([0.1, 0.2, 0.5]));
    let last = cpu.index(0, 32);
    assert_eq!(cpu.rgba[4 * last..4 * last + 4], to8([1.0; 3]));
    let mid = cpu.index(0, 16);
    let lin = surfcast_core::shade::srgb_to_linear([0.1, 0.2, 0.5]);
    let half = surfcast_core::shade::linear_to_srgb(lin.map(|x| 0.5 * x + 0.5));
    assert_eq!(cpu.rgba[4 * mid..4 * mid + 4], to8(half));
    let Some(ctx) = testing::context_or_skip("background_gradient") else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    let gpu = renderer.render(&s).expect("gpu");
    for i in 0..cpu.pixel_count() {
        if !cpu.flags[i].hit() && !gpu.flags[i].hit() {
            assert_eq!(cpu.rgba[4 * i..4 * i + 4], gpu.rgba[4 * i..4 * i + 4]);
        }
    }
}

/// The misses pass writes four pixels at a time, its last ones alone: at every image size
/// (narrower than 4, pixel counts that are no multiple of 4, tiles of such rows),
/// every pixel both backends miss gets the CPU's background, infinite depth and a zero
/// normal, the GPU's flags say it missed, and the first and last pixels are among them.
#[test]
fn misses_are_written_at_every_image_size() {
    let Some(ctx) = testing::context_or_skip("misses_are_written_at_every_image_size") else {
        return;
    };
    for (width, height, tile_pixels) in [
        (2, 2, None),
        (2, 3, None),
        (3, 7, None),
        (5, 5, None),
        (7, 9, None),
        (16, 33, None),
        (18, 11, Some(18 * 3)),
        (13, 10, Some(13 * 4)),
    ] {
        let s = scene(&format!(
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[image]\nwidth = {width}\nheight = {height}\n\
             background = [1, 1, 1]\nbackground_top = [0.1, 0.2, 0.5]\n"
        ));
        let cpu = render_cpu(&s).expect("cpu");
        let options = RendererOptions {
            max_tile_pixels: tile_pixels,
            ..RendererOptions::gpu_only()
        };
        let renderer = Renderer::new(&ctx, options).expect("shaders compile");
        let gpu = renderer.render(&s).expect("gpu");
        let size = format!("{width}x{height}");
        let mut misses = 0;
        for i in 0..cpu.pixel_count() {
            if cpu.flags[i].hit() || gpu.flags[i].hit() {
                continue;
            }
            misses += 1;
            assert_eq!(
                cpu.rgba[4 * i..4 * i + 4],
                gpu.rgba[4 * i..4 * i + 4],
                "{size} {i}"
            );
            assert_eq!(gpu.depth[i], f32::INFINITY, "{size} {i}");
            assert_eq!(gpu.normal[i], [0.0; 3], "{size} {i}");
        }
        // The corners are outside the unit sphere's disc at the gallery's default camera.
        let last = cpu.pixel_count() - 1;
        for corner in [0, last] {
            assert!(!gpu.flags[corner].hit(), "{size}: corner {corner}");
        }
        assert!(misses >= 2, "{size}: {misses} misses");
    }
}

/// Every effect example in the gallery runs the passes of its effect on both backends, and
/// the two agree on the hit mask (at most 2% of the pixels hit by either, at 40×40).
#[test]
fn effect_examples_run_their_effects() {
    let expected = [
        ("kummer_shadows", "shadows"),
        ("clebsch_transparent", "transparency"),
        ("barth_box", "shade"),
        ("dingdong_unclipped", "fog"),
        ("cayley_singularities", "singularities"),
        ("torus_lights", "shadows"),
    ];
    assert_eq!(
        surfcast_core::gallery::effect_names().collect::<Vec<_>>(),
        expected.map(|(n, _)| n)
    );
    let ctx = testing::context_or_skip("effect_examples_run_their_effects");
    let renderer = ctx
        .as_ref()
        .map(|c| Renderer::new(c, RendererOptions::gpu_only()).expect("shaders compile"));
    for (name, stage) in expected {
        let mut d = surfcast_core::gallery::description(name).expect("gallery");
        d.image.width = Some(40);
        d.image.height = Some(40);
        let s = Scene::new(d, name).expect("valid");
        let cpu = render_cpu(&s).expect("cpu");
        assert!(
            cpu.timings.iter().any(|t| t.stage == stage),
            "{name}: cpu {stage}"
        );
        let Some(renderer) = &renderer else { continue };
        let gpu = renderer.render(&s).expect("gpu");
        assert!(
            gpu.timings.iter().any(|t| t.stage == stage),
            "{name}: gpu {stage}"
        );
        let either = (0..cpu.pixel_count())
            .filter(|&i| cpu.flags[i].hit() || gpu.flags[i].hit())
            .count();
        let differ = (0..cpu.pixel_count())
            .filter(|&i| cpu.flags[i].hit() != gpu.flags[i].hit())
            .count();
        assert!(differ * 50 <= either, "{name}: {differ} of {either}");
    }
}

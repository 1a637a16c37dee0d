//! Reuse between frames: for each kind of change, exactly the passes from the first affected
//! one run, and the result equals a from-scratch render bit for bit.

use surfcast_core::Frame;
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_gpu::{FrameCache, Renderer, RendererOptions, testing};

const BASE: &str = r#"
[surface]
equation = "(x^2+y^2+z^2+0.84)^2 - 4*(x^2+y^2)"
[camera]
eye = [0, -3.5, 2.2]
up = [0, 0, 1]
[clip]
radius = 1.6
[image]
width = 48
height = 40
[[lights]]
direction = [1, 0, 0.3]
space = "world"
shadows = true
[[lights]]
direction = [-0.4, 0.6, 1]
intensity = 0.4
[effects]
transparency = true
singularities = true
fog = true
antialias = true
"#;

fn scene(edit: impl FnOnce(&mut SceneDescription)) -> Scene {
    let mut d = SceneDescription::from_toml(BASE, "base").expect("toml parses");
    edit(&mut d);
    Scene::new(d, "base").expect("valid scene")
}

/// The passes a frame ran, in order (timings without upload, readback and the form).
fn passes(frame: &Frame) -> Vec<&'static str> {
    frame
        .timings
        .iter()
        .map(|t| t.stage)
        .filter(|s| !matches!(*s, "upload" | "readback" | "frustum_form"))
        .collect()
}

/// Asserts that two frames are equal bit for bit, naming the first buffer that is not.
fn assert_identical(a: &Frame, b: &Frame, what: &str) {
    let differ = |x: usize| format!("{what}: {x} entries differ");
    let count = |n: usize, eq: &dyn Fn(usize) -> bool| (0..n).filter(|&i| !eq(i)).count();
    let n = a.pixel_count();
    let image = count(4 * n, &|i| a.rgba[i] == b.rgba[i]);
    assert!(image == 0, "image: {}", differ(image));
    let depth = count(n, &|i| a.depth[i].to_bits() == b.depth[i].to_bits());
    assert!(depth == 0, "depth: {}", differ(depth));
    let normals = count(n, &|i| {
        a.normal[i].map(f32::to_bits) == b.normal[i].map(f32::to_bits)
    });
    assert!(normals == 0, "normals: {}", differ(normals));
    let flags = count(n, &|i| a.flags[i] == b.flags[i]);
    assert!(flags == 0, "flags: {}", differ(flags));
    let iterations = count(n, &|i| a.iterations[i] == b.iterations[i]);
    assert!(iterations == 0, "iterations: {}", differ(iterations));
    assert_eq!(a.edge_pixels, b.edge_pixels, "{what}: edge pixels");
}

#[test]
fn changes_rerun_only_the_passes_after_them() {
    let Some(ctx) = testing::context_or_skip("changes_rerun_only_the_passes_after_them") else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    // The kernels' default search runs coefficients, clip and roots as one pass.
    assert!(renderer.options().fused_roots);
    // The fused pass runs over the rows' spans, the polish and the shading over the hit list.
    let mut geometry = vec!["column_coefficients", "coefficients_clip_roots", "hits"];
    if renderer.polishes() {
        geometry.push("polish");
    }
    let shading = ["shade", "transparency"];
    let effects = ["singularities", "fog", "edges", "antialias"];
    let all: Vec<&str> = geometry
        .iter()
        .copied()
        .chain(["shadows"])
        .chain(shading)
        .chain(effects)
        .collect();

    let mut cache = FrameCache::new();
    type Edit = Box<dyn Fn(&mut SceneDescription)>;
    let steps: Vec<(&str, Edit, Vec<&str>)> = vec![
        ("first frame", Box::new(|_| {}), all.clone()),
        ("nothing changed", Box::new(|_| {}), vec![]),
        (
            "front colour",
            Box::new(|d| d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2])),
            [&shading[..], &effects[..]].concat(),
        ),
        (
            "a light",
            Box::new(|d| {
                d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2]);
                d.lights[0].direction = Some([1.0, 0.3, 0.5]);
            }),
            [&["shadows"][..], &shading[..], &effects[..]].concat(),
        ),
        (
            "fog density",
            Box::new(|d| {
                d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2]);
                d.lights[0].direction = Some([1.0, 0.3, 0.5]);
                d.effects.fog_density = Some(0.3);
            }),
            vec!["fog", "edges", "antialias"],
        ),
        (
            "crease threshold",
            Box::new(|d| {
                d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2]);
                d.lights[0].direction = Some([1.0, 0.3, 0.5]);
                d.effects.fog_density = Some(0.3);
                d.effects.crease_cos = Some(0.8);
            }),
            vec!["edges", "antialias"],
        ),
        (
            "singular epsilon",
            Box::new(|d| {
                d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2]);
                d.lights[0].direction = Some([1.0, 0.3, 0.5]);
                d.effects.fog_density = Some(0.3);
                d.effects.crease_cos = Some(0.8);
                d.effects.singular_epsilon = Some(2.0);
            }),
            vec!["singularities", "fog", "edges", "antialias"],
        ),
        (
            "fog off",
            Box::new(|d| {
                d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2]);
                d.lights[0].direction = Some([1.0, 0.3, 0.5]);
                d.effects.crease_cos = Some(0.8);
                d.effects.singular_epsilon = Some(2.0);
                d.effects.fog = Some(false);
            }),
            vec!["edges", "antialias"],
        ),
        (
            "antialiasing off",
            Box::new(|d| {
                d.materials.front.get_or_insert_default().color = Some([0.9, 0.2, 0.2]);
                d.lights[0].direction = Some([1.0, 0.3, 0.5]);
                d.effects.singular_epsilon = Some(2.0);
                d.effects.fog = Some(false);
                d.effects.antialias = Some(false);
            }),
            vec![],
        ),
        // The fused pass stores the ray coefficients only for transparency and singular
        // points: without them it runs again (not the column pass before it), and so does
        // everything after it.
        (
            "transparency and singular points off",
            Box::new(|d| {
                d.effects.transparency = Some(false);
                d.effects.singularities = Some(false);
            }),
            [
                &geometry[1..],
                &["shadows", "shade", "fog", "edges", "antialias"],
            ]
            .concat(),
        ),
        (
            "transparency on again",
            Box::new(|d| d.effects.singularities = Some(false)),
            [
                &geometry[1..],
                &["shadows"],
                &shading[..],
                &["fog", "edges", "antialias"],
            ]
            .concat(),
        ),
        (
            "camera",
            Box::new(|d| d.camera.eye = Some([0.5, -3.0, 2.5])),
            all.clone(),
        ),
        (
            "equation",
            Box::new(|d| d.surface.equation = "(x^2+y^2+z^2+0.7)^2 - 4*(x^2+y^2)".into()),
            all.clone(),
        ),
    ];
    for (what, edit, expected) in steps {
        let s = scene(edit);
        let reused = renderer.render_reusing(&s, &mut cache).expect("renders");
        assert_eq!(passes(&reused), expected, "{what}: passes that ran");
        let fresh = renderer.render(&s).expect("renders");
        assert_identical(&reused, &fresh, what);
        let form = reused.timings.iter().any(|t| t.stage == "frustum_form");
        assert_eq!(
            form,
            expected.first() == Some(&"column_coefficients"),
            "{what}: form"
        );
    }
}

/// Frames of one size and degree share buffers (`Renderer` keeps the last frame's): a frame
/// drawn into buffers an earlier, different frame left (shadows, other lights, effects, a
/// different equation of the same degree and term count, another camera) equals the same
/// frame on a fresh renderer, bit for bit. Nothing of the earlier frame shows through.
#[test]
fn recycled_buffers_leave_nothing_of_the_earlier_frame() {
    let Some(ctx) = testing::context_or_skip("recycled_buffers_leave_nothing_of_the_earlier_frame")
    else {
        return;
    };
    let plain = scene(|d| {
        d.lights.truncate(1);
        d.lights[0].shadows = false;
        d.effects.transparency = Some(false);
        d.effects.singularities = Some(false);
        d.effects.fog = Some(false);
        d.effects.antialias = Some(false);
    });
    let other = scene(|d| {
        d.surface.equation = "(x^2+y^2+z^2+0.5)^2 - 3*(x^2+y^2)".into();
        d.camera.eye = Some([0.4, -3.2, 2.5]);
    });
    let fresh = |s: &Scene| {
        Renderer::new(&ctx, RendererOptions::gpu_only())
            .expect("shaders compile")
            .render(s)
            .expect("render")
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    for (before, after, what) in [
        (&other, &plain, "shadows and effects, then none"),
        (&plain, &other, "none, then shadows and effects"),
        (&other, &other, "the same frame twice"),
    ] {
        renderer.render(before).expect("render");
        let recycled = renderer.render(after).expect("render");
        assert!(recycled.stats.hits > 0, "{what}: nothing hit");
        assert_identical(&recycled, &fresh(after), what);
    }
}

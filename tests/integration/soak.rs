//! Soak: random valid scenes on the GPU — random dense polynomials of degree 1 to 12, random
//! cameras, sizes, finders and effects — with no error and no NaN or infinity where a value
//! must be finite, rendered twice. `SURFCAST_SOAK=N` runs N scenes instead of the CI's 300.
//!
//! Memory must stay flat: the first round builds every pipeline the scenes need (one per
//! kernel and degree), and the second round may add at most [`MAX_GROWTH_MIB`] of resident
//! memory (which covers lavapipe's "GPU" memory, host memory there) and no GPU allocation
//! (wgpu's allocator report, where the backend gives one). With the kernels' constants in
//! uniform buffers, lavapipe grew by about 100 MiB per round (it leaks a re-inlined copy
//! of each shader per dispatch; see `ConstantSpace`), which is what this bound catches.

use surfcast_core::poly::Polynomial;
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{RootFinder, Vec3};
use surfcast_gpu::{Renderer, RendererOptions, testing};

/// Resident-memory growth allowed over the second round: allocator noise, with a wide margin
/// (measured: 0.0 MiB over 120 scenes; the uniform-buffer leak gave about 100).
const MAX_GROWTH_MIB: f64 = 16.0;

/// A deterministic stream of uniforms in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Resident memory of this process in MiB (Linux `/proc/self/statm`; lavapipe's buffers and
/// pipelines are host memory, so this covers the GPU side too).
fn resident_mib() -> Option<f64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: f64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096.0 / (1024.0 * 1024.0))
}

fn random_scene(rng: &mut Lcg, index: u64) -> Option<Scene> {
    let degree = 1 + (rng.next() * 12.0) as u32;
    let f = Polynomial::random_dense(degree, 0x5eed ^ index.wrapping_mul(0x9e37_79b9));
    let mut d = SceneDescription::from_equation(&f.to_string());
    let (theta, phi) = (rng.next() * std::f64::consts::TAU, (rng.next() - 0.5) * 3.0);
    let r = 3.0 + 5.0 * rng.next();
    let eye = Vec3::new(theta.cos() * phi.cos(), phi.sin(), theta.sin() * phi.cos()) * r;
    d.camera.eye = Some(eye.to_array());
    d.camera.target = Some([rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5]);
    d.camera.fov_y_deg = Some(20.0 + 50.0 * rng.next());
    d.clip.radius = Some(0.5 + 1.5 * rng.next());
    d.image.width = Some(16 + (rng.next() * 32.0) as u32);
    d.image.height = Some(16 + (rng.next() * 32.0) as u32);
    d.render.root_finder = Some(RootFinder::ALL[(rng.next() * 4.0) as usize % 4]);
    d.effects.singularities = Some(rng.next() < 0.2);
    d.effects.antialias = Some(rng.next() < 0.2);
    d.effects.fog = Some(rng.next() < 0.2);
    d.effects.transparency = Some(rng.next() < 0.1);
    // A random camera can look away from the clip sphere or along `up`: not a valid scene,
    // and not what this test is about (the scene tests cover those errors).
    Scene::new(d, &format!("soak #{index}")).ok()
}

/// Renders `scenes`, asserting no error and finite values where they must be; the hit
/// pixels.
fn render_all(renderer: &Renderer, scenes: &[Scene]) -> usize {
    let mut hits = 0;
    for scene in scenes {
        let frame = renderer
            .render(scene)
            .unwrap_or_else(|e| panic!("{}: {e}\n{}", scene.origin, scene.description.to_toml()));
        for i in 0..frame.pixel_count() {
            let depth = frame.depth[i];
            assert!(!depth.is_nan(), "{}: pixel {i} depth NaN", scene.origin);
            if frame.flags[i].hit() {
                assert!(
                    depth.is_finite(),
                    "{}: pixel {i} hit at {depth}",
                    scene.origin
                );
                let n = frame.normal[i];
                assert!(
                    n.iter().all(|x| x.is_finite()),
                    "{}: pixel {i} normal {n:?}",
                    scene.origin
                );
                hits += 1;
            }
        }
    }
    hits
}

/// The scenes are rendered twice (the first round builds every pipeline they need, one per
/// kernel and degree); both rounds must succeed with the same hits.
#[test]
fn random_scenes_render_without_errors_or_non_finite_values() {
    let Some(ctx) = testing::context_or_skip("random_scenes_render_without_errors") else {
        return;
    };
    let count: u64 = std::env::var("SURFCAST_SOAK")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let renderer = Renderer::new(&ctx, RendererOptions::default()).expect("shaders");
    let mut rng = Lcg(7);
    let scenes: Vec<Scene> = (0..count)
        .filter_map(|i| random_scene(&mut rng, i))
        .collect();
    assert!(
        scenes.len() as u64 * 2 >= count,
        "only {} of {count} random scenes were valid",
        scenes.len()
    );
    let gpu_bytes = || {
        ctx.device
            .generate_allocator_report()
            .map(|r| r.total_allocated_bytes)
    };
    let before = resident_mib();
    let hits = render_all(&renderer, &scenes);
    let (first, first_gpu) = (resident_mib(), gpu_bytes());
    assert_eq!(
        render_all(&renderer, &scenes),
        hits,
        "the second round hits the same pixels"
    );
    let (second, second_gpu) = (resident_mib(), gpu_bytes());
    assert!(hits > 0, "no pixel hit in {} scenes", scenes.len());
    let mib = |m: Option<f64>| m.map_or("?".into(), |m| format!("{m:.1}"));
    let bytes = |b: Option<u64>| b.map_or("no report".into(), |b| format!("{b} bytes"));
    eprintln!(
        "soak: {} scenes twice, {hits} hit pixels per round; resident memory {} MiB before, {} \
         after the first round, {} after the second; GPU allocations {} and {}",
        scenes.len(),
        mib(before),
        mib(first),
        mib(second),
        bytes(first_gpu),
        bytes(second_gpu),
    );
    if let (Some(first), Some(second)) = (first, second) {
        assert!(
            second - first <= MAX_GROWTH_MIB,
            "resident memory grew by {:.1} MiB over the second round",
            second - first
        );
    }
    if let (Some(first), Some(second)) = (first_gpu, second_gpu) {
        assert!(
            second <= first,
            "GPU allocations grew from {first} to {second} bytes"
        );
    }
}

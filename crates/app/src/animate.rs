//! `surfcast animate`: a PNG sequence (and an animated PNG) of a scene whose parameters,
//! camera or lights change from frame to frame.
//!
//! Frame i of N has t = i / (N − 1) for parameter sweeps (both ends included) and turns by
//! i / N of the orbit angles (so a full turn loops without a repeated frame). On the GPU the
//! frames share one `FrameCache`: when only the lights move, each frame re-runs shading and
//! what follows, not the geometry (the summary counts the passes that ran).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use surfcast_core::output::ApngWriter;
use surfcast_core::output::StagedFile;
use surfcast_core::scene::SceneDescription;
use surfcast_core::shade::{Light, LightSpace};
use surfcast_core::{Frame, Scene, Vec3};

use crate::cli::{Backend, Overrides, ParamValue, load_scene_parts, renderer_for};
use crate::progress::Progress;

#[derive(Args, Debug)]
pub(crate) struct AnimateArgs {
    /// Scene file (TOML, SURFER .jsurf, or a PNG surfcast wrote). Optional with --gallery or
    /// --equation.
    scene: Option<PathBuf>,
    /// Animate a built-in scene (see `surfcast gallery`).
    #[arg(long, value_name = "NAME", conflicts_with = "scene")]
    gallery: Option<String>,
    /// Directory for frame_0000.png, frame_0001.png, … and animation.png (an animated PNG);
    /// created if missing.
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    output: PathBuf,
    /// Number of frames.
    #[arg(long, default_value_t = 24, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    frames: u32,
    /// Orbit the camera by DEGREES about the clip centre, around its up vector.
    #[arg(long, value_name = "DEGREES", allow_hyphen_values = true)]
    orbit: Option<f64>,
    /// Turn the lights by DEGREES about the view axis (only shading re-runs on the GPU).
    #[arg(long, value_name = "DEGREES", allow_hyphen_values = true)]
    light_orbit: Option<f64>,
    /// Frames per second of animation.png.
    #[arg(long, default_value_t = 24, value_parser = clap::value_parser!(u16).range(1..))]
    fps: u16,
    /// Write only the PNG sequence, no animation.png.
    #[arg(long)]
    no_apng: bool,
    /// Which renderer runs the frames (as `render --backend`; the GPU reuses unchanged
    /// passes between frames).
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    #[command(flatten)]
    overrides: Overrides,
}

/// Most bytes of frames animation.png may hold (uncompressed): frames are streamed into it,
/// so this bounds the file, not memory.
const MAX_APNG_BYTES: u64 = 1 << 30;

/// `v` turned by `angle` radians about the unit `axis` (Rodrigues).
fn rotate(v: Vec3, axis: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// Frame `i` of `n`: the base description with every animated setting at that frame.
fn frame_description(
    base: &Scene,
    args: &AnimateArgs,
    sweeps: &[(String, ParamValue)],
    i: u32,
    n: u32,
) -> SceneDescription {
    let mut d = base.description.clone();
    let t = if n > 1 {
        f64::from(i) / f64::from(n - 1)
    } else {
        0.0
    };
    for (name, value) in sweeps {
        d.surface.parameters.insert(name.clone(), value.at(t));
    }
    let turn = f64::from(i) / f64::from(n);
    let camera = &base.camera;
    if let Some(degrees) = args.orbit {
        let up = camera
            .up
            .try_normalize()
            .unwrap_or(Vec3::new(0.0, 1.0, 0.0));
        let centre = base.clip.center;
        let eye = centre + rotate(camera.eye - centre, up, (degrees * turn).to_radians());
        d.camera.eye = Some(eye.to_array());
        d.camera.target = Some(camera.target.to_array());
        d.camera.up = Some(camera.up.to_array());
        d.camera.fov_y_deg = Some(camera.fov_y_deg);
    }
    if let Some(degrees) = args.light_orbit {
        if d.lights.is_empty() {
            d.lights = Light::defaults();
        }
        let angle = (degrees * turn).to_radians();
        // Camera-space lights turn about the view axis (camera z); world-space ones about
        // the reverse view direction, the same turn as seen.
        let view_axis = (camera.eye - camera.target)
            .try_normalize()
            .unwrap_or(Vec3::new(0.0, 0.0, 1.0));
        for light in &mut d.lights {
            let axis = match light.space {
                LightSpace::Camera => Vec3::new(0.0, 0.0, 1.0),
                LightSpace::World => view_axis,
            };
            let turn = |v: [f64; 3]| rotate(Vec3::from_array(v), axis, angle).to_array();
            light.direction = light.direction.map(turn);
            light.position = light.position.map(turn);
        }
    }
    d
}

pub(crate) fn run(args: AnimateArgs, out: &mut impl Write) -> anyhow::Result<()> {
    if args.orbit.is_none()
        && args.light_orbit.is_none()
        && !args
            .overrides
            .params
            .iter()
            .any(|(_, v)| matches!(v, ParamValue::Sweep(..)))
    {
        bail!(
            "nothing to animate: give --param NAME=A..B, --orbit DEGREES or --light-orbit DEGREES"
        );
    }
    for (flag, v) in [("--orbit", args.orbit), ("--light-orbit", args.light_orbit)] {
        if v.is_some_and(|v| !v.is_finite()) {
            bail!("{flag}: expected a finite number of degrees");
        }
    }
    if args.output.exists() && !args.output.is_dir() {
        bail!("-o {}: not a directory", args.output.display());
    }
    let base = load_scene_parts(
        args.scene.as_deref(),
        args.gallery.as_deref(),
        &args.overrides,
    )?;
    let sweeps: Vec<(String, ParamValue)> = args.overrides.params.clone();
    let n = args.frames;
    let frame_bytes = u64::from(base.width) * u64::from(base.height) * 4;
    if !args.no_apng && frame_bytes * u64::from(n) > MAX_APNG_BYTES {
        bail!(
            "{n} frames of {}x{} are more than animation.png may hold ({} MiB); use --no-apng \
             or fewer or smaller frames",
            base.width,
            base.height,
            MAX_APNG_BYTES >> 20
        );
    }
    // Every frame's scene is checked before any is rendered.
    let scenes: Vec<Scene> = (0..n)
        .map(|i| {
            Scene::new(frame_description(&base, &args, &sweeps, i, n), &base.origin)
                .with_context(|| format!("frame {i}"))
        })
        .collect::<anyhow::Result<_>>()?;
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("cannot create {}", args.output.display()))?;
    refuse_to_overwrite_inputs(&args, n)?;
    let apng_path = args.output.join("animation.png");
    // Staged before any work, committed with the frames once all were written.
    let mut apng_staged = (!args.no_apng)
        .then(|| StagedFile::create(&apng_path))
        .transpose()?;

    // The frames go to PNGs only: the CPU path leaves out the depth, normals and iteration
    // counts.
    let renderer = renderer_for(
        args.backend,
        &surfcast_core::packet::FastOptions::default()
            .with_buffers(surfcast_core::FrameBuffers::IMAGE),
        surfcast_gpu::RendererOptions::default().cull,
    )?;
    if let (Backend::Auto, Some(why)) = (args.backend, renderer.chosen()) {
        log::info!("backend auto: {why}");
    }
    let mut cache = surfcast_gpu::FrameCache::new();
    let mut progress = Progress::new(u64::from(n), "frames");
    let mut apng_out = apng_staged.as_mut().map(StagedFile::writer).transpose()?;
    let mut apng = apng_out
        .as_mut()
        .map(|out| ApngWriter::new(out, &apng_path, base.width, base.height, n, args.fps))
        .transpose()?;
    let mut staged_frames = Vec::with_capacity(n as usize);
    let (mut seconds, mut passes) = (Vec::new(), 0usize);
    for (i, scene) in scenes.iter().enumerate() {
        let t = Instant::now();
        // On the GPU, frames share one cache: only the passes after a change re-run.
        let frame: Frame = match renderer.gpu() {
            Some(r) => r
                .render_reusing(scene, &mut cache)
                .with_context(|| format!("GPU render of frame {i}"))?,
            None => renderer.render(scene)?,
        };
        seconds.push(t.elapsed().as_secs_f64());
        let ran = frame.timings.len();
        passes += ran;
        let path = frame_path(&args.output, i);
        let mut staged = StagedFile::create(&path)?;
        frame.write_png_with_scene_to(&mut staged, &scene.description)?;
        staged_frames.push(staged);
        if let Some(apng) = &mut apng {
            apng.push(&frame.rgba)?;
        }
        progress.step(&format!(
            "{} ({:.0} ms, {ran} stages)",
            path.display(),
            seconds[i] * 1e3
        ));
    }
    progress.finish();
    apng.map(ApngWriter::finish).transpose()?;
    if let (Some(staged), Some(out)) = (&mut apng_staged, apng_out) {
        staged.finish(out)?;
    }
    // Every frame and the animation were written: only now do they replace what was there.
    surfcast_core::output::commit_all(staged_frames.into_iter().chain(apng_staged).collect())?;
    let mut sorted = seconds.clone();
    sorted.sort_by(f64::total_cmp);
    writeln!(
        out,
        "animated {} ({}x{}) on {}: {n} frames, median {:.1} ms per frame, {:.1} stages per \
         frame on average",
        base.origin,
        base.width,
        base.height,
        renderer.describe(),
        sorted[sorted.len() / 2] * 1e3,
        passes as f64 / f64::from(n),
    )?;
    writeln!(
        out,
        "  wrote {} … {}{}",
        frame_path(&args.output, 0).display(),
        frame_path(&args.output, n as usize - 1).display(),
        if args.no_apng {
            String::new()
        } else {
            format!(" and {} ({} fps)", apng_path.display(), args.fps)
        }
    )?;
    Ok(())
}

/// An input (the scene file, the equation file) that is one of the outputs in DIR would be
/// destroyed: refused before any work, as `render` refuses it.
fn refuse_to_overwrite_inputs(args: &AnimateArgs, n: u32) -> anyhow::Result<()> {
    let Ok(dir) = std::fs::canonicalize(&args.output) else {
        return Ok(());
    };
    let inputs = [args.scene.as_ref(), args.overrides.equation_file.as_ref()];
    for input in inputs.into_iter().flatten() {
        let Ok(resolved) = std::fs::canonicalize(input) else {
            continue;
        };
        let is_output = resolved.parent() == Some(dir.as_path())
            && (0..n as usize)
                .map(|i| frame_path(&dir, i))
                .chain((!args.no_apng).then(|| dir.join("animation.png")))
                .any(|p| p == resolved);
        if is_output {
            bail!(
                "{}: that input would be overwritten by this animation's output in -o {}; \
                 refusing",
                input.display(),
                args.output.display()
            );
        }
    }
    Ok(())
}

fn frame_path(dir: &Path, i: usize) -> PathBuf {
    dir.join(format!("frame_{i:04}.png"))
}

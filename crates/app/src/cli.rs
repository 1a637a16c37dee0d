//! Command-line interface: `surfcast render`, `surfcast view`, `surfcast gallery`,
//! `surfcast accuracy`.

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use surfcast_core::output::StagedFile;
use surfcast_core::scene::{SceneDescription, SceneOverrides, parse_triple};
use surfcast_core::{Scene, gallery};

/// How a run failed.
pub enum Failure {
    /// A command-line syntax error, already formatted as one line.
    Usage(String),
    Error(anyhow::Error),
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Error(e)
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "surfcast",
    version,
    about = "Ray cast real algebraic surfaces f(x, y, z) = 0"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Print only errors: no progress, no summary.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Log what surfcast does: -v info, -vv debug (RUST_LOG, if set, decides instead).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene to PNG (and optionally EXR with depth, normals, iterations and flags).
    Render(Box<RenderArgs>),
    /// List the built-in gallery scenes.
    Gallery,
    /// Open the viewer window on a scene (the same scene options as `render`).
    View(Box<RenderArgs>),
    /// Render a PNG sequence and an animated PNG: sweep parameters (--param a=0..1), orbit
    /// the camera (--orbit 360) or the lights (--light-orbit 360).
    Animate(Box<crate::animate::AnimateArgs>),
    /// Sweep the accuracy dials over scenes: time and error of every configuration against a
    /// high-accuracy reference (results.csv, report.md, plots, heatmaps).
    Accuracy(crate::accuracy::AccuracyArgs),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Backend {
    /// The GPU kernels on a hardware GPU; the CPU fast path where the only adapter is a
    /// software one (lavapipe, llvmpipe, SwiftShader), GL-only, or there is none.
    Auto,
    /// WGSL compute kernels through wgpu (f32, f64 polish); falls back to the CPU fast path
    /// without an adapter.
    Gpu,
    /// The CPU fast path: packets of rays in SIMD registers (f32 or f64 search, f64 polish).
    Cpu,
    /// The f64 reference renderer on the CPU, one ray at a time with the scene's finder.
    Reference,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum CpuPrecision {
    /// The default: f32 (as exact as f64 by its rounding guards, and faster).
    Auto,
    /// f32 packets of 8 rays (AVX2); rays they cannot settle are searched again in f64.
    F32,
    /// f64 packets of 4 rays.
    F64,
}

impl CpuPrecision {
    pub(crate) fn options(self) -> surfcast_core::packet::FastOptions {
        use surfcast_core::packet::Precision;
        surfcast_core::packet::FastOptions {
            precision: match self {
                CpuPrecision::Auto => Precision::Auto,
                CpuPrecision::F32 => Precision::F32,
                CpuPrecision::F64 => Precision::F64,
            },
            ..Default::default()
        }
    }
}

#[derive(Args, Debug)]
struct RenderArgs {
    /// Scene file: TOML, a SURFER .jsurf file, or a PNG surfcast wrote (it carries its
    /// scene). Optional with --gallery or --equation.
    scene: Option<PathBuf>,
    /// Render a built-in scene (see `surfcast gallery`).
    #[arg(long, value_name = "NAME", conflicts_with = "scene")]
    gallery: Option<String>,
    /// Output PNG (it carries the scene: `surfcast render OUT.png` renders it again).
    /// Without -o and --exr: NAME.png in the current directory, NAME the gallery entry's or
    /// the scene or equation file's name (else `surface`).
    #[arg(short = 'o', long = "output", value_name = "OUT.png")]
    output: Option<PathBuf>,
    /// Output EXR with channels Z, N.x, N.y, N.z, iterations, hit, back, singular, edge.
    #[arg(long, value_name = "OUT.exr")]
    exr: Option<PathBuf>,
    /// Which renderer runs the frame (`auto`: the GPU on hardware, else the CPU fast path;
    /// one output line says which and why).
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Float type of the CPU fast path's root search (`auto`: f32, whose rounding guards
    /// send what it cannot settle to f64; every hit is polished in f64).
    #[arg(long, value_enum, default_value = "auto")]
    cpu_precision: CpuPrecision,
    /// Print the passes the frame runs (what each reads and writes, and why) before rendering.
    #[arg(long)]
    explain: bool,
    /// Empty-space skipping on the GPU: skip screen tiles the frustum form shows no ray of
    /// can hit (the `tile_bounds` pass; off by default, as on lavapipe it costs about what it
    /// saves, see the README).
    #[arg(long)]
    cull: bool,
    #[command(flatten)]
    overrides: Overrides,
}

/// Scene fields that can be set from the command line (they replace the scene's values).
#[derive(Args, Debug, Default)]
#[command(
    after_help = "On/off flags such as --fog also take =true or =false, and --no-NAME turns \
                  one off (--no-fog)."
)]
pub(crate) struct Overrides {
    /// The surface's equation, e.g. "x^2+y^2+z^2-1" or "x^2 = y^2*z". With a scene file or
    /// --gallery it replaces the scene's equation; the scene's camera, clip and the rest stay.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "equation_file")]
    equation: Option<String>,
    /// Read the equation from a file.
    #[arg(long, value_name = "FILE")]
    pub(crate) equation_file: Option<PathBuf>,
    /// Set a parameter of the equation (repeatable); `animate` also takes NAME=A..B, a
    /// sweep from A in the first frame to B in the last.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    pub(crate) params: Vec<(String, ParamValue)>,
    /// Image size (for `view`: the window's size).
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// The scene's sections' keys, a flag each (`--eye`, `--clip-radius`, `--fog`, …).
    #[command(flatten)]
    scene: SceneOverrides,
    /// Colour of the side ∇f points to, sRGB in [0, 1].
    #[arg(long, value_name = "R,G,B", value_parser = parse_triple, help_heading = "Materials")]
    front_color: Option<[f64; 3]>,
    /// Colour of the other side, sRGB in [0, 1] (default: 0.36,0.56,0.86, a blue).
    #[arg(long, value_name = "R,G,B", value_parser = parse_triple, help_heading = "Materials")]
    back_color: Option<[f64; 3]>,
    /// Every light casts hard shadows; `--no-shadows` turns them all off.
    #[arg(
        long,
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "true",
        value_name = "BOOL",
        overrides_with = "shadows",
        help_heading = "Lights"
    )]
    shadows: Option<bool>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || "expected WIDTHxHEIGHT, e.g. 512x512".to_string();
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

/// A parameter's value on the command line: one number, or a sweep for `animate`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ParamValue {
    Fixed(f64),
    /// From the first value (first frame) to the second (last frame).
    Sweep(f64, f64),
}

impl ParamValue {
    /// The value at `t` in [0, 1] of the animation (a fixed value at every t).
    pub(crate) fn at(self, t: f64) -> f64 {
        match self {
            ParamValue::Fixed(v) => v,
            ParamValue::Sweep(a, b) => a + (b - a) * t,
        }
    }
}

fn parse_param(s: &str) -> Result<(String, ParamValue), String> {
    let bad = || "expected NAME=VALUE or NAME=A..B, e.g. a=0.5".to_string();
    let (name, value) = s.split_once('=').ok_or_else(bad)?;
    let name = name.trim();
    let valid_name = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    let number = |v: &str| -> Result<f64, String> {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(bad)
    };
    let value = match value.split_once("..") {
        Some((a, b)) => ParamValue::Sweep(number(a)?, number(b)?),
        None => ParamValue::Fixed(number(value)?),
    };
    if !valid_name {
        return Err(bad());
    }
    Ok((name.to_string(), value))
}

/// The scene's on/off keys are flags with an optional value (`--fog`, `--fog=false`), derived
/// from the scene's sections; clap has no `--no-` form, so `--no-NAME` becomes
/// `--NAME=false` here for every such flag of the command, up to a `--`.
fn negations_spelled_out(
    cli: &clap::Command,
    args: impl IntoIterator<Item = OsString>,
) -> Vec<OsString> {
    let toggles: std::collections::BTreeSet<String> = cli
        .get_subcommands()
        .flat_map(|sub| sub.get_arguments())
        .filter(|a| is_toggle(a))
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect();
    let mut after_separator = false;
    args.into_iter()
        .map(|arg| {
            after_separator |= arg == "--";
            let negated = arg
                .to_str()
                .and_then(|a| a.strip_prefix("--no-"))
                .filter(|name| !after_separator && toggles.contains(*name));
            match negated {
                Some(name) => format!("--{name}=false").into(),
                None => arg,
            }
        })
        .collect()
}

/// An on/off flag: its value is optional and is `true` or `false`.
fn is_toggle(arg: &clap::Arg) -> bool {
    let values: Vec<String> = arg
        .get_possible_values()
        .iter()
        .map(|v| v.get_name().to_string())
        .collect();
    arg.get_num_args()
        .is_some_and(|n| n.min_values() == 0 && n.max_values() == 1)
        && values == ["true", "false"]
}

/// Parses `args` and runs the command.
pub fn run(args: impl IntoIterator<Item = OsString>) -> Result<(), Failure> {
    use clap::{CommandFactory as _, FromArgMatches as _};
    // One command for the negations, the parse and the error's pointer to the help.
    let mut command = Cli::command();
    let args = negations_spelled_out(&command, args);
    let parsed = command
        .try_get_matches_from_mut(&args)
        .and_then(|matches| Cli::from_arg_matches(&matches));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                // Not print!, which panics when `surfcast --help | head` closes the pipe.
                return match e.print() {
                    Err(io) if io.kind() != std::io::ErrorKind::BrokenPipe => {
                        Err(Failure::Error(io.into()))
                    }
                    _ => Ok(()),
                };
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                eprint!("{e}");
                return Err(Failure::Usage(String::new()));
            }
            let rendered = e.render().to_string();
            let first = rendered.lines().next().unwrap_or("error: bad arguments");
            // Point at the help that lists the flag: the subcommand's, where there is one.
            let sub = args.iter().skip(1).find_map(|a| {
                let a = a.to_str()?;
                command.find_subcommand(a).map(|s| s.get_name().to_string())
            });
            let help = sub.map_or("surfcast --help".to_string(), |s| {
                format!("surfcast help {s}")
            });
            return Err(Failure::Usage(format!("surfcast: {first} (see {help})")));
        }
    };
    init_logging(cli.quiet, cli.verbose);
    crate::progress::set_quiet(cli.quiet);
    let mut out: Box<dyn Write> = if cli.quiet {
        Box::new(std::io::sink())
    } else {
        Box::new(std::io::stdout().lock())
    };
    let result = match cli.command {
        Command::Gallery => list_gallery(&mut out),
        Command::Render(args) => render(*args, &mut out),
        Command::Accuracy(args) => crate::accuracy::run(args, &mut out),
        Command::View(args) => view(*args),
        Command::Animate(args) => crate::animate::run(*args, &mut out),
    };
    match result {
        // `surfcast gallery | head -1`: a closed pipe ends the output, it is not a failure.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(())
        }
        other => other.map_err(Failure::Error),
    }
}

/// Logs to stderr through `log`: warnings by default, nothing but errors with `--quiet`,
/// info with `-v`, debug with `-vv`; a set RUST_LOG decides instead.
fn init_logging(quiet: bool, verbose: u8) {
    let level = match (quiet, verbose) {
        (true, _) => log::LevelFilter::Error,
        (false, 0) => log::LevelFilter::Warn,
        (false, 1) => log::LevelFilter::Info,
        (false, _) => log::LevelFilter::Debug,
    };
    let mut builder = env_logger::Builder::new();
    builder.filter_level(level).format_timestamp(None);
    // wgpu's backends log the adapters they fail to open (GL without a display, say) as
    // errors; surfcast reports what matters itself. Shown from -vv on.
    if verbose < 2 {
        builder.filter_module("wgpu_hal", log::LevelFilter::Off);
        builder.filter_module("wgpu_core", log::LevelFilter::Off);
    }
    if let Ok(spec) = std::env::var("RUST_LOG") {
        builder.parse_filters(&spec);
    }
    // A second initialisation (tests calling `run` twice) keeps the first logger.
    let _ = builder.try_init();
}

fn list_gallery(out: &mut impl Write) -> anyhow::Result<()> {
    let effects_start = gallery::names().count();
    for (i, name) in gallery::names().chain(gallery::effect_names()).enumerate() {
        if i == effects_start {
            writeln!(out, "\neffect examples:")?;
        }
        let scene = gallery::scene(name)?;
        let s = &scene.description.surface;
        writeln!(
            out,
            "{name:<20} degree {:>2}  {}: {}",
            scene.degree(),
            s.title.as_deref().unwrap_or(name),
            s.note.as_deref().unwrap_or("")
        )?;
    }
    Ok(())
}

fn check_extension(path: &Path, ext: &str, flag: &str) -> anyhow::Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case(ext));
    if !ok {
        bail!(
            "{flag} {}: the file name must end in .{ext}",
            path.display()
        );
    }
    Ok(())
}

/// The scene to render: from a file, the gallery or the equation alone, with overrides applied.
fn load_scene(args: &RenderArgs) -> anyhow::Result<Scene> {
    if let Some((name, _)) = args
        .overrides
        .params
        .iter()
        .find(|(_, v)| matches!(v, ParamValue::Sweep(..)))
    {
        bail!("--param {name}=A..B: a sweep needs `surfcast animate`");
    }
    load_scene_parts(
        args.scene.as_deref(),
        args.gallery.as_deref(),
        &args.overrides,
    )
}

/// The scene from a file, the gallery or the equation alone, with `o` applied (a swept
/// parameter at its first value).
pub(crate) fn load_scene_parts(
    scene: Option<&Path>,
    gallery_name: Option<&str>,
    o: &Overrides,
) -> anyhow::Result<Scene> {
    let equation = match (&o.equation, &o.equation_file) {
        (Some(e), _) => Some(e.clone()),
        (None, Some(path)) => Some(
            surfcast_core::scene::read_limited(
                path,
                surfcast_core::parse::MAX_EQUATION_BYTES as u64,
            )
            .with_context(|| format!("cannot read equation file {}", path.display()))?
            .trim()
            .to_string(),
        ),
        (None, None) => None,
    };
    let (mut d, origin) = match (scene, gallery_name) {
        (Some(path), _) => (
            SceneDescription::from_file(path)?,
            path.display().to_string(),
        ),
        (None, Some(name)) => (gallery::description(name)?, format!("gallery:{name}")),
        (None, None) => match &equation {
            // Errors name where the equation came from: its file, or the command line.
            Some(e) => (
                SceneDescription::from_equation(e),
                o.equation_file
                    .as_ref()
                    .filter(|_| o.equation.is_none())
                    .map_or("command line".to_string(), |p| p.display().to_string()),
            ),
            None => bail!("nothing to render: give a scene file, --gallery NAME or --equation"),
        },
    };
    // With a scene or gallery entry, the equation replaces the scene's (camera, clip and the
    // rest stay), and the label says so.
    let origin = match (&equation, scene.is_some() || gallery_name.is_some()) {
        (Some(_), true) => {
            let from = match &o.equation_file {
                Some(path) if o.equation.is_none() => path.display().to_string(),
                _ => "--equation".to_string(),
            };
            format!("{origin} with the equation of {from}")
        }
        _ => origin,
    };
    if let Some(e) = equation {
        d.surface.equation = e;
        d.surface.name = None;
        d.surface.title = None;
    }
    for (name, value) in &o.params {
        d.surface.parameters.insert(name.clone(), value.at(0.0));
    }
    if let Some((w, h)) = o.size {
        d.image.width = Some(w);
        d.image.height = Some(h);
    }
    o.scene.apply(&mut d)?;
    if let Some(on) = o.shadows {
        if d.lights.is_empty() {
            d.lights = surfcast_core::shade::Light::defaults();
        }
        for l in &mut d.lights {
            l.shadows = on;
        }
    }
    if let Some(c) = o.front_color {
        d.materials.front.get_or_insert_default().color = Some(c);
    }
    if let Some(c) = o.back_color {
        d.materials.back.get_or_insert_default().color = Some(c);
    }
    Ok(Scene::new(d, &origin)?)
}

fn view(args: RenderArgs) -> anyhow::Result<()> {
    if args.output.is_some() || args.exr.is_some() {
        bail!("view shows the scene in a window; export from the viewer or use `surfcast render`");
    }
    let cpu_frames = match args.backend {
        Backend::Auto => None,
        Backend::Gpu => Some(false),
        Backend::Cpu => Some(true),
        Backend::Reference => {
            bail!(
                "view draws with the GPU kernels or the CPU fast path: --backend auto, gpu or cpu"
            )
        }
    };
    surfcast_gpu::check_backend_env().map_err(anyhow::Error::msg)?;
    let nothing_given = args.scene.is_none()
        && args.gallery.is_none()
        && args.overrides.equation.is_none()
        && args.overrides.equation_file.is_none();
    // Without a scene, the last session's (autosaved on every change), else the Barth sextic.
    let (description, origin) =
        match surfcast_viewer::autosave_path().filter(|p| nothing_given && p.exists()) {
            Some(path) => match SceneDescription::from_file(&path) {
                Ok(d) => (d, path.display().to_string()),
                Err(_) => (
                    gallery::description("barth_sextic")?,
                    "gallery:barth_sextic".into(),
                ),
            },
            None if nothing_given => (
                gallery::description("barth_sextic")?,
                "gallery:barth_sextic".into(),
            ),
            None => {
                let scene = load_scene(&args)?;
                (scene.description.clone(), scene.origin.clone())
            }
        };
    let window = args.overrides.size.map(|(w, h)| [w as f32, h as f32]);
    surfcast_viewer::run_with_frames(description, &origin, window, cpu_frames)
        .map_err(|e| anyhow::anyhow!("viewer: {e}"))
}

/// An output that is one of the inputs (the scene file, the equation file) would destroy it:
/// refused before any work. Paths are compared after resolving links and `..`.
fn refuse_to_overwrite_inputs(args: &RenderArgs) -> anyhow::Result<()> {
    let inputs = canonical_inputs(args);
    for (flag, output) in [("-o", &args.output), ("--exr", &args.exr)] {
        let Some(output) = output else { continue };
        if let Ok(resolved) = std::fs::canonicalize(output)
            && inputs.contains(&resolved)
        {
            bail!(
                "{flag} {}: that is an input of this render; refusing to overwrite it",
                output.display()
            );
        }
    }
    Ok(())
}

/// The render's input files (scene, equation file), links and `..` resolved.
fn canonical_inputs(args: &RenderArgs) -> Vec<PathBuf> {
    [args.scene.as_ref(), args.overrides.equation_file.as_ref()]
        .into_iter()
        .flatten()
        .filter_map(|p| std::fs::canonicalize(p).ok())
        .collect()
}

/// Frames of at least this many pixels (2048 × 2048) show progress while they render.
const LARGE_RENDER_PIXELS: u64 = 1 << 22;

/// Where `render` writes without `-o` or `--exr`, as POV-Ray does: `NAME.png` in the current
/// directory, NAME the gallery entry's, the scene file's or the equation file's stem, else
/// `surface`; `NAME-render.png` where that would be the input itself (a PNG scene).
fn default_output(args: &RenderArgs) -> PathBuf {
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
    };
    let name = args
        .gallery
        .clone()
        .or_else(|| args.scene.as_deref().and_then(stem))
        .or_else(|| args.overrides.equation_file.as_deref().and_then(stem))
        .unwrap_or_else(|| "surface".into());
    let plain = PathBuf::from(format!("{name}.png"));
    let is_input = std::fs::canonicalize(&plain)
        .is_ok_and(|resolved| canonical_inputs(args).contains(&resolved));
    if is_input {
        PathBuf::from(format!("{name}-render.png"))
    } else {
        plain
    }
}

fn render(mut args: RenderArgs, out: &mut impl Write) -> anyhow::Result<()> {
    // Never work for nothing: without an output the picture goes to NAME.png, and the
    // summary says so.
    let defaulted = args.output.is_none() && args.exr.is_none();
    if defaulted {
        args.output = Some(default_output(&args));
    }
    if let Some(p) = &args.output {
        check_extension(p, "png", "-o")?;
    }
    if let Some(p) = &args.exr {
        check_extension(p, "exr", "--exr")?;
    }
    refuse_to_overwrite_inputs(&args)?;
    // Staged before any work: a missing or read-only directory fails at once, and the
    // outputs replace their targets together, only once all were written.
    let mut png = args.output.as_deref().map(StagedFile::create).transpose()?;
    let mut exr = args.exr.as_deref().map(StagedFile::create).transpose()?;
    let t_parse = Instant::now();
    let scene = load_scene(&args)?;
    let parse_ms = t_parse.elapsed().as_secs_f64() * 1e3;

    let t_render = Instant::now();
    // Large frames take seconds: a spinner on a terminal, a line otherwise.
    let spinner =
        (u64::from(scene.width) * u64::from(scene.height) >= LARGE_RENDER_PIXELS).then(|| {
            crate::progress::Progress::spinner(format!(
                "rendering {}x{} ({} on {:?})",
                scene.width, scene.height, scene.origin, args.backend
            ))
        });
    log::info!(
        "{}: degree {}, {} terms, {}x{}",
        scene.origin,
        scene.degree(),
        scene.polynomial.terms().len(),
        scene.width,
        scene.height
    );
    // Depth, normals and iteration counts go only to the EXR: without one the CPU path
    // leaves them out, where the scene's own passes do not read them (the GPU path fills
    // every buffer).
    let buffers = match args.exr {
        Some(_) => surfcast_core::FrameBuffers::ALL,
        None => surfcast_core::FrameBuffers::IMAGE,
    };
    let cpu = args.cpu_precision.options().with_buffers(buffers);
    let renderer = renderer_for(args.backend, &cpu, args.cull)?;
    // `auto` says what it chose; `gpu` falling back to the CPU said so on stderr.
    let chosen = (args.backend == Backend::Auto)
        .then(|| renderer.chosen().map(str::to_owned))
        .flatten();
    if args.explain {
        match renderer.gpu() {
            Some(gpu) => {
                writeln!(
                    out,
                    "passes (gpu, in order; frustum form on the CPU first):"
                )?;
                for line in surfcast_gpu::graph::explain(&gpu.plan(&scene)) {
                    writeln!(out, "  {line}")?;
                }
            }
            None => explain_cpu(&scene, out)?,
        }
    }
    // Fault injection for the tests: a device lost between setup and the frame, as a
    // driver reset would leave it.
    if let Some(gpu) = renderer.gpu()
        && std::env::var("SURFCAST_INJECT_FAULT").as_deref() == Ok("device-lost")
    {
        gpu.context().device.destroy();
    }
    let (frame, ran_on) = renderer
        .render_reporting(&scene)
        .map_err(|e| gpu_context(e, "GPU render"))?;
    if let Some(s) = spinner {
        s.finish();
    }
    for t in &frame.timings {
        log::debug!("stage {}: {:.3} ms", t.stage, t.seconds * 1e3);
    }
    let render_ms = t_render.elapsed().as_secs_f64() * 1e3;

    let t_write = Instant::now();
    if let Some(staged) = &mut png {
        frame.write_png_with_scene_to(staged, &scene.description)?;
    }
    if let Some(staged) = &mut exr {
        frame.write_exr_to(staged)?;
    }
    surfcast_core::output::commit_all(png.into_iter().chain(exr).collect())?;
    let write_ms = t_write.elapsed().as_secs_f64() * 1e3;

    let r = &scene.render;
    let (device, finder, tolerance, clock) = match &ran_on {
        surfcast::RanOn::Cpu(what) => (what.clone(), r.finder, format!("{:e}", r.tolerance), ""),
        surfcast::RanOn::Gpu {
            adapter,
            timestamps,
            polished,
            finder,
        } => {
            let used = r.tolerance.max(surfcast_gpu::F32_TOLERANCE_FLOOR);
            let tolerance = if used > r.tolerance {
                format!("{used:e} (f32 floor; asked {:e})", r.tolerance)
            } else {
                format!("{used:e}")
            };
            let clock = if *timestamps {
                " (GPU timestamps)"
            } else {
                " (wall clock)"
            };
            let precision = if *polished { "f32, f64 polish" } else { "f32" };
            (
                format!("gpu ({precision}) {adapter}"),
                *finder,
                tolerance,
                clock,
            )
        }
    };
    writeln!(
        out,
        "rendered {} (degree {}, {}x{}) on {device}, {} tolerance {tolerance} cap {}",
        scene.origin,
        scene.degree(),
        frame.width,
        frame.height,
        finder.name(),
        r.max_iterations
    )?;
    if let Some(chosen) = &chosen {
        writeln!(out, "  backend auto: {chosen}")?;
    }
    if let Some(remedy) = &frame.remedy {
        writeln!(
            out,
            "  {} ({} of {} sampled rays ambiguous in f32)",
            remedy.action, remedy.ambiguous_rays, remedy.sampled_rays
        )?;
    }
    let s = &frame.stats;
    writeln!(
        out,
        "  {:.1}% of pixels hit; {} rays searched, iterations mean {:.2} max {}{}",
        100.0 * frame.hit_fraction(),
        s.rays_searched,
        s.mean(),
        s.max_iterations,
        if s.not_converged > 0 {
            format!(", {} stopped at the cap", s.not_converged)
        } else {
            String::new()
        }
    )?;
    let stages: Vec<String> = std::iter::once(format!("parse {parse_ms:.2}"))
        .chain(
            frame
                .timings
                .iter()
                .map(|t| format!("{} {:.2}", t.stage, t.seconds * 1e3)),
        )
        .chain(std::iter::once(format!("write {write_ms:.2}")))
        .collect();
    writeln!(
        out,
        "  ms{clock}: {}; render total {render_ms:.1}",
        stages.join(", ")
    )?;
    for p in [&args.output, &args.exr].into_iter().flatten() {
        if defaulted {
            writeln!(out, "  wrote {} (no -o given)", p.display())?;
        } else {
            writeln!(out, "  wrote {}", p.display())?;
        }
    }
    Ok(())
}

/// Renders on the GPU; without any adapter, warns once and renders on the CPU instead. Any
/// other GPU failure (device creation, out of memory, device loss) is an error.
/// The CPU renderer's stages for `--explain`.
fn explain_cpu(scene: &Scene, out: &mut impl Write) -> anyhow::Result<()> {
    writeln!(out, "passes (cpu):")?;
    let mut stages = vec!["frustum_form", "ray_coefficients", "roots"];
    if scene.lights.iter().any(|l| l.shadows) {
        stages.push("shadows");
    }
    stages.push("shade");
    if scene.effects.transparency {
        stages.push("transparency");
    }
    if scene.effects.singularities {
        stages.push("singularities");
    }
    if scene.effects.fog {
        stages.push("fog");
    }
    if scene.effects.antialias {
        stages.push("antialias");
    }
    writeln!(out, "  {}", stages.join(" -> "))?;
    Ok(())
}

/// A library error, GPU ones prefixed with `what` (the CLI's "GPU backend: …" lines).
fn gpu_context(e: surfcast::Error, what: &'static str) -> anyhow::Error {
    match e {
        surfcast::Error::Gpu(e) => anyhow::Error::new(e).context(what),
        e => anyhow::Error::new(e),
    }
}

/// The library's renderer for `--backend`: `auto` as `surfcast::Renderer::auto_with`; `gpu`
/// the kernels on whatever adapter the environment chooses, or the CPU fast path after one
/// warning line where there is none, it is GL-only or its device fails; `cpu` the fast
/// path; `reference` the f64 renderer.
pub(crate) fn renderer_for(
    backend: Backend,
    cpu: &surfcast_core::packet::FastOptions,
    cull: bool,
) -> anyhow::Result<surfcast::Renderer> {
    let options = surfcast::Options {
        gpu: surfcast_gpu::RendererOptions {
            cull,
            ..Default::default()
        },
        cpu: *cpu,
    };
    // A WGPU_BACKEND naming no backend is a typo to report, not "no GPU".
    if matches!(backend, Backend::Auto | Backend::Gpu) {
        surfcast_gpu::check_backend_env().map_err(anyhow::Error::msg)?;
    }
    Ok(match backend {
        Backend::Auto => surfcast::Renderer::auto_with(&options),
        Backend::Gpu => {
            let renderer = surfcast::Renderer::gpu_or_cpu_with(&options)
                .map_err(|e| gpu_context(e, "GPU backend"))?;
            if let Some(why) = renderer.chosen() {
                if why.starts_with("no GPU adapter") {
                    eprintln!(
                        "surfcast: warning: {why}; rendering on the CPU. For a GPU driver \
                         install one, e.g. `apt-get install mesa-vulkan-drivers` (lavapipe)"
                    );
                } else {
                    eprintln!(
                        "surfcast: warning: cannot use the GPU ({why}); rendering on the CPU"
                    );
                }
            }
            renderer
        }
        Backend::Cpu => surfcast::Renderer::cpu_with(*cpu),
        Backend::Reference => surfcast::Renderer::reference(),
    })
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory as _;
    use clap::{Args as _, FromArgMatches as _};
    use surfcast_core::scene::{SceneDescription, SceneOverrides};

    /// Every flag derived from the scene's sections reaches the scene: given a value, it
    /// changes the description (a flag whose section were left out of the overlay would not).
    #[test]
    fn every_scene_flag_sets_its_key() {
        let command = SceneOverrides::augment_args(clap::Command::new("flags"));
        let flags: Vec<&clap::Arg> = command.get_arguments().collect();
        assert!(flags.len() >= 25, "{} scene flags", flags.len());
        for arg in flags {
            let long = arg.get_long().expect("a long flag");
            let value = match arg.get_value_names().map(|v| v[0].as_str()) {
                _ if super::is_toggle(arg) => None,
                Some("X,Y,Z" | "R,G,B") => Some("0.5,0.25,0.125".to_string()),
                _ => Some(match arg.get_possible_values().last() {
                    Some(v) => v.get_name().to_string(),
                    None => "3".to_string(),
                }),
            };
            let mut argv = vec!["flags".to_string(), format!("--{long}")];
            argv.extend(value);
            let matches = command.clone().try_get_matches_from(&argv).expect("parse");
            let overrides = SceneOverrides::from_arg_matches(&matches).expect("overrides");
            let mut d = SceneDescription::from_equation("x");
            let before = d.clone();
            overrides.apply(&mut d).expect("apply");
            assert_ne!(d, before, "--{long} changed nothing");
        }
    }

    /// An on/off flag given twice takes the last value, as before the flags were derived
    /// (`--fog --no-fog` in a script that appends flags).
    #[test]
    fn the_last_of_an_on_off_flag_wins() {
        use clap::FromArgMatches as _;
        for (args, fog, shadows) in [
            (
                ["--fog", "--no-fog", "--no-shadows", "--shadows"],
                false,
                true,
            ),
            (
                ["--no-fog", "--fog=true", "--shadows", "--shadows=false"],
                true,
                false,
            ),
        ] {
            let mut command = super::Cli::command();
            let argv = ["surfcast", "render", "--gallery", "torus"]
                .into_iter()
                .chain(args)
                .map(std::ffi::OsString::from);
            let argv = super::negations_spelled_out(&command, argv);
            let matches = command.try_get_matches_from_mut(&argv).expect("parse");
            let super::Command::Render(render) =
                super::Cli::from_arg_matches(&matches).expect("cli").command
            else {
                panic!("not render");
            };
            assert_eq!(render.overrides.scene.effects.fog, Some(fog), "{args:?}");
            assert_eq!(render.overrides.shadows, Some(shadows), "{args:?}");
        }
    }

    /// `--no-NAME` is `--NAME=false` for the on/off flags only, and not after `--`.
    #[test]
    fn negations_are_spelled_out_for_toggles_only() {
        let spelled = super::negations_spelled_out(
            &super::Cli::command(),
            [
                "surfcast",
                "render",
                "--no-fog",
                "--no-apng",
                "--fog",
                "--",
                "--no-fog",
            ]
            .map(std::ffi::OsString::from),
        );
        assert_eq!(
            spelled,
            [
                "surfcast",
                "render",
                "--fog=false",
                "--no-apng",
                "--fog",
                "--",
                "--no-fog"
            ]
            .map(std::ffi::OsString::from)
        );
    }

    /// Every flag of every subcommand says what it does (and `--root-finder` what each value
    /// does): `surfcast help render` once listed eight flags with no text.
    #[test]
    fn every_flag_and_value_has_help() {
        let cli = super::Cli::command();
        for sub in cli.get_subcommands() {
            for arg in sub.get_arguments().filter(|a| !a.is_hide_set()) {
                let name = arg.get_id().as_str();
                if name == "help" || name == "version" {
                    continue;
                }
                let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
                assert!(
                    help.trim().len() > 10,
                    "{} --{name}: no help",
                    sub.get_name()
                );
                // On/off flags' values are `true` and `false`, which need no words.
                let values = if arg.get_action().takes_values() && !super::is_toggle(arg) {
                    arg.get_possible_values()
                } else {
                    Vec::new()
                };
                for value in values {
                    assert!(
                        value.get_help().is_some(),
                        "{} --{name} {}: no help",
                        sub.get_name(),
                        value.get_name()
                    );
                }
            }
        }
    }
}

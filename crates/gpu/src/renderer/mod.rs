//! The GPU renderer: uploads one view's data, runs the passes tile by tile and reads back a
//! [`Frame`], the same type the CPU reference renderer returns.
//!
//! Passes, in order (each the twin of a CPU stage in surfcast-core):
//! 1. `column_coefficients`, once per frame: H_p = Σ_i g_ijk B_i(u_p) for every column p;
//! 2. `ray_coefficients`: c_k = Σ_j H_p[j][k] B_j(v_r) for every pixel of the tile;
//! 3. `clip`: the clip-sphere interval [w0, w1] and the restriction of c to it;
//! 4. `roots`: the smallest root by knot insertion or Bézier subdivision (f32);
//! 5. `shade`: normal, two-sided Blinn-Phong, RGBA8 and the AOVs.
//!
//! Images whose per-pixel buffers would not fit one storage binding are split into tiles of
//! whole rows. Pass times come from timestamp queries when the device has them, else from
//! the wall clock around one submission per pass.

use std::collections::HashMap;
use std::sync::Mutex;
use std::time::Instant;

use bytemuck::Pod;
use surfcast_core::frame::{Frame, IterationStats, PixelFlags, StageTiming};
use surfcast_core::scene::Scene;
use surfcast_core::shade::{self, ResolvedLight};
use surfcast_core::vff::FrustumForm;
use surfcast_core::{Frustum, MAX_DEGREE, RootFinder, RootSettings};
use surfcast_core::{bernstein, effects};

use crate::GpuError;
use crate::context::Context;
use crate::graph::{self, Pass, Resource};
use crate::layout::{self, Shading, View};
use crate::shaders::{ConstantSpace, Dispatch, Kernel};

mod buffers;
mod options;
mod passes;
mod pipelines;
#[cfg(feature = "testing")]
mod single_pass;

use buffers::bytes_per_pixel;
pub(crate) use buffers::{Buffers, PassTimes};
pub use options::{RendererOptions, ShadeOutput};
#[cfg(feature = "testing")]
pub use single_pass::FusedOutput;

/// The GPU works in f32: tolerances below this (in w) are raised to it. It is 8 ulps of f32
/// at 1, the top of the w range; below it successive estimates can no longer be told apart
/// from rounding.
pub const F32_TOLERANCE_FLOOR: f64 = 1e-6;

/// A pipeline's kernel, degree constant (0: read at run time) and, for kernels compiled for
/// one polynomial, its term exponents.
type PipelineKey = (Kernel, u32, Option<Vec<[u32; 3]>>);

/// Polynomial-specific pipelines kept before those of other polynomials are dropped.
const MAX_POLYNOMIAL_PIPELINES: usize = 32;

/// Runs the passes on one [`Context`]. Pipelines are created on first use and kept in one
/// table, keyed by kernel and degree constant.
#[derive(Debug)]
pub struct Renderer {
    context: Context,
    options: RendererOptions,
    constants: ConstantSpace,
    pipelines: Mutex<HashMap<PipelineKey, wgpu::ComputePipeline>>,
    /// The last frame's buffers, for the next frame of the same size and degree to write
    /// into instead of allocating: on lavapipe new buffers cost page faults and wgpu's zero
    /// fill of every byte, each frame (see [`Renderer::recycle`]).
    spare_buffers: Mutex<Option<Buffers>>,
    /// Each kernel's bind-group and pipeline layout, shared by all its pipelines, so that a
    /// bind group made once for a frame's buffers serves every variant.
    layouts: Mutex<HashMap<Kernel, (wgpu::BindGroupLayout, wgpu::PipelineLayout)>>,
}

impl Renderer {
    /// A renderer on `context`. Shader modules and pipelines are created on first use, for
    /// the kernels and degree a frame runs (naga validates every kernel in the tests): a
    /// frame runs 6 of the 27 kernels, and parsing, validating and compiling the rest cost
    /// about half of a `--backend gpu` process on lavapipe.
    pub fn new(context: &Context, options: RendererOptions) -> Result<Renderer, GpuError> {
        let device = &context.device;
        let constants = options
            .constant_space
            .unwrap_or_else(|| ConstantSpace::for_limits(&device.limits()));
        Ok(Renderer {
            context: context.clone(),
            options,
            constants,
            pipelines: Mutex::new(HashMap::new()),
            spare_buffers: Mutex::new(None),
            layouts: Mutex::new(HashMap::new()),
        })
    }

    pub fn context(&self) -> &Context {
        &self.context
    }

    pub fn options(&self) -> RendererOptions {
        self.options
    }

    /// Where the kernels read the per-frame constants from on this device.
    pub fn constant_space(&self) -> ConstantSpace {
        self.constants
    }

    /// The passes a frame of `scene` runs on this device, in order (see [`graph::plan`]): the
    /// polish where this renderer and the scene's `gpu_precision` ask for it and the device
    /// has f64.
    pub fn plan(&self, scene: &Scene) -> Vec<Pass> {
        let polish =
            self.polishes() && scene.gpu_precision == surfcast_core::scene::GpuPrecision::F64Polish;
        graph::plan_shaped(
            scene,
            self.finder(scene),
            polish,
            self.options.cull,
            self.options.fused_roots,
        )
    }

    /// The root finder the kernels run for `scene`: the scene's where it names one (its
    /// description's `root_finder`, or a finder other than the default set in code), else
    /// [`RendererOptions::default_finder`].
    pub fn finder(&self, scene: &Scene) -> RootFinder {
        let named = scene.description.render.root_finder.is_some()
            || scene.render.finder != RootSettings::default().finder;
        if named {
            scene.render.finder
        } else {
            self.options.default_finder
        }
    }

    /// Whether frames get the f64 polishing pass (asked for, and the device has f64).
    pub fn polishes(&self) -> bool {
        self.options.polish && self.context.has_f64()
    }

    /// Renders `scene`: the view frustum form on the CPU (f64), everything per pixel on the GPU.
    ///
    /// With [`RendererOptions::auto_f64`], a view that f32 cannot resolve (see
    /// `surfcast_core::accuracy::f32_risk`) is rendered on the CPU instead (the fast path),
    /// and the frame's `remedy` records it; the estimate's time is the `f32_risk` stage.
    pub fn render(&self, scene: &Scene) -> Result<Frame, GpuError> {
        let frustum = scene.frustum()?;
        let t = Instant::now();
        let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
        let vff_seconds = t.elapsed().as_secs_f64();
        let (risk_seconds, fallback) = self.f64_fallback(scene, &form, &frustum)?;
        if let Some(frame) = fallback {
            return Ok(frame);
        }
        let mut frame = self.render_with_form(scene, &frustum, &form)?;
        let mut first = vec![StageTiming {
            stage: "frustum_form",
            seconds: vff_seconds,
        }];
        if let Some(seconds) = risk_seconds {
            first.push(StageTiming {
                stage: "f32_risk",
                seconds,
            });
        }
        frame.timings.splice(0..0, first);
        Ok(frame)
    }

    /// With [`RendererOptions::auto_f64`]: the time the f32 risk estimate took and, where f32
    /// cannot resolve the view, the frame rendered on the CPU instead (its `remedy` says so,
    /// its first stage is `f32_risk`): by the CPU fast path, whose coefficients, proofs of
    /// emptiness and polish are f64 and which hands the scenes it does not cover to the f64
    /// reference renderer. (The f32 in question is the GPU's: its coefficient passes and
    /// search, which the estimate models; the fast path matches the reference within the
    /// hard cases' CPU bounds, `hard_cases_stay_within_their_bounds`.)
    pub(crate) fn f64_fallback(
        &self,
        scene: &Scene,
        form: &FrustumForm,
        frustum: &Frustum,
    ) -> Result<(Option<f64>, Option<Frame>), GpuError> {
        if !self.options.auto_f64 {
            return Ok((None, None));
        }
        let t = Instant::now();
        let risk = surfcast_core::accuracy::f32_risk(form, frustum);
        let risk_seconds = t.elapsed().as_secs_f64();
        let polished =
            self.polishes() && scene.gpu_precision == surfcast_core::scene::GpuPrecision::F64Polish;
        if !risk.needs_f64(polished) {
            return Ok((Some(risk_seconds), None));
        }
        let mut frame = surfcast_core::render_fast(scene)?;
        let limit = surfcast_core::accuracy::F32_AMBIGUOUS_SHARE * risk.sampled_rays as f64;
        frame.remedy = Some(surfcast_core::Remedy {
            ambiguous_rays: if risk.hit_ambiguous as f64 > limit {
                risk.hit_ambiguous
            } else {
                risk.depth_ambiguous
            },
            sampled_rays: risk.sampled_rays,
            action: "f32 cannot resolve this view on the GPU: rendered on the CPU (f64 coefficients and polish)",
        });
        // The CPU frame records its own frustum form.
        frame.timings.insert(
            0,
            StageTiming {
                stage: "f32_risk",
                seconds: risk_seconds,
            },
        );
        Ok((Some(risk_seconds), Some(frame)))
    }

    /// Rows per tile for an image of `width` columns and ray degree `degree`, with the ray
    /// coefficients' buffer (a frame that does not read them has room for more).
    pub fn tile_rows(&self, width: u32, height: u32, degree: usize) -> u32 {
        self.tile_rows_with(width, height, degree, true)
    }

    /// [`Renderer::tile_rows`], with or without the ray coefficients' buffer
    /// ([`graph::ray_coefficients_read`]).
    fn tile_rows_with(&self, width: u32, height: u32, degree: usize, coefficients: bool) -> u32 {
        let limits = self.context.device.limits();
        let bytes = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let mut pixels = bytes / bytes_per_pixel(degree, coefficients);
        if let Some(cap) = self.options.max_tile_pixels {
            pixels = pixels.min(cap);
        }
        // Dispatches are 8 rows per workgroup, at most 65535 workgroups per dimension.
        let rows = (pixels / u64::from(width)).clamp(1, 65535 * 8);
        rows.min(u64::from(height)) as u32
    }

    /// The `View` and `Shading` uniforms of a frame of `scene` with form `form` that runs
    /// `passes` (its [`Renderer::plan`]).
    pub(crate) fn uniforms(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        passes: &[Pass],
    ) -> (View, Shading) {
        let lights: Vec<ResolvedLight> = scene.lights.iter().map(|l| l.resolve(frustum)).collect();
        let mut view = frame_view(scene, frustum, form.degree());
        if scene.effects.singularities {
            let epsilon = effects::frame_epsilon(&scene.effects, frustum);
            view.singular_epsilon = epsilon as f32;
            view.singular_threshold = (epsilon * form.max_abs()) as f32;
        }
        // Culled tiles must stay culled for g ± the f32 rounding, and (with singular points
        // shown) keep every ray the singular pass would test, those with min |g| below
        // ε · singular_threshold.
        view.cull_margin = (surfcast_core::cull::rounding_margin(form.degree()) * form.max_abs())
            as f32
            + view.singular_threshold * view.singular_epsilon;
        view.crease_cos = scene.effects.crease_cos as f32;
        view.keep_coefficients = u32::from(graph::ray_coefficients_read(passes));
        if scene.effects.fog {
            view.fog_density = scene.effects.fog_density as f32;
            let fog = scene.effects.fog_color.unwrap_or(scene.background);
            view.fog_rgba = layout::pack_rgba8(shade::to_rgba8(fog));
        }
        (view, Shading::new(scene, &lights))
    }

    /// Renders with a precomputed view frustum form (which must belong to `frustum`).
    pub fn render_with_form(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
    ) -> Result<Frame, GpuError> {
        // Every pixel of every output is written by the readback (`read_tile`).
        let mut frame = Frame::unfilled(frustum.width, frustum.height);
        let degree = form.degree();
        let passes = self.plan(scene);
        let (view, shading) = self.uniforms(scene, frustum, form, &passes);
        let coefficients = view.keep_coefficients != 0;

        self.scoped(|| {
            let t = Instant::now();
            let tile_rows =
                self.tile_rows_with(frustum.width, frustum.height, degree, coefficients);
            let buffers = self.buffers(
                scene,
                frustum,
                form,
                &view,
                &shading,
                tile_rows,
                coefficients,
            );
            let mut times = PassTimes::default();
            let upload = t.elapsed().as_secs_f64();
            let mut readback = 0.0;
            let mut edges = 0;
            let (per_frame, per_tile): (Vec<Kernel>, Vec<Kernel>) = (
                passes
                    .iter()
                    .filter(|p| p.per_frame)
                    .map(|p| p.kernel)
                    .collect(),
                passes
                    .iter()
                    .filter(|p| !p.per_frame)
                    .map(|p| p.kernel)
                    .collect(),
            );
            // The once-per-frame passes go in the first tile's submission (they read no row of
            // the view): a submission and its wait fewer for a frame of one tile.
            let first: Vec<Kernel> = per_frame.iter().chain(&per_tile).copied().collect();
            for row_offset in (0..frustum.height).step_by(tile_rows as usize) {
                let rows = tile_rows.min(frustum.height - row_offset);
                let tile_view = View {
                    row_offset,
                    tile_rows: rows,
                    ..view
                };
                let batch = if row_offset == 0 { &first } else { &per_tile };
                self.run(batch, &buffers, &tile_view, degree, &mut times)?;
                let t = Instant::now();
                edges += self.read_tile(&buffers, &mut frame, row_offset, rows)?;
                readback += t.elapsed().as_secs_f64();
            }
            times.record_frame(&mut frame, upload, readback);
            frame.edge_pixels = if scene.effects.antialias { edges } else { 0 };
            self.recycle(buffers);
            Ok(())
        })?;
        Ok(frame)
    }

    /// Reads the tile of `rows` rows from `row_offset` back into `frame` (image, AOVs,
    /// iterations, statistics); returns the tile's edge-pixel count.
    pub(crate) fn read_tile(
        &self,
        buffers: &Buffers,
        frame: &mut Frame,
        row_offset: u32,
        rows: u32,
    ) -> Result<u64, GpuError> {
        let width = frame.width as usize;
        let pixels = rows as usize * width;
        let p = pixels as u64;
        // The flags words carry the root records' status and iterations (`record_of_flags`).
        let parts = [
            (&buffers.rgba, 4 * p),
            (&buffers.depth, 4 * p),
            (&buffers.normals, 12 * p),
            (&buffers.flags, 4 * p),
            (&buffers.edge_count, 4),
        ];
        let start = row_offset as usize * width;
        let end = start + pixels;
        let mut tile_stats = IterationStats::default();
        let mut edges = 0;
        self.read_with(&parts, |bytes| {
            frame.rgba[4 * start..4 * end].copy_from_slice(bytes[0]);
            frame.depth[start..end].copy_from_slice(bytemuck::cast_slice(bytes[1]));
            let normals: &[[f32; 3]] = bytemuck::cast_slice(bytes[2]);
            frame.normal[start..end].copy_from_slice(normals);
            let flags: &[u32] = bytemuck::cast_slice(bytes[3]);
            let pixels = frame.flags[start..end]
                .iter_mut()
                .zip(&mut frame.iterations[start..end]);
            for ((out, iterations), &f) in pixels.zip(flags) {
                *out = PixelFlags(f as u8);
                let record = layout::record_of_flags(f);
                *iterations = record.iterations;
                if record.searched() {
                    tile_stats.add(record.iterations, record.hit(), record.converged());
                }
            }
            let count: &[u32] = bytemuck::cast_slice(bytes[4]);
            edges = u64::from(count[0]);
        })?;
        frame.stats.merge(&tile_stats);
        Ok(edges)
    }

    /// Runs `f` inside out-of-memory and validation error scopes and turns what they catch,
    /// and errors that escaped them, into a [`GpuError`].
    pub(crate) fn scoped(&self, f: impl FnOnce() -> Result<(), GpuError>) -> Result<(), GpuError> {
        let device = &self.context.device;
        let lost = |context: &Context| context.lost().map(GpuError::DeviceLost);
        if let Some(e) = lost(&self.context) {
            return Err(e);
        }
        let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = f();
        let validation = pollster::block_on(validation.pop());
        let oom = pollster::block_on(oom.pop());
        // Work on a lost device fails in every way; the loss is the error to report. wgpu
        // calls the device-lost callback from a poll.
        let _ = device.poll(wgpu::PollType::Poll);
        if let Some(e) = lost(&self.context) {
            return Err(e);
        }
        if let Some(e) = oom {
            return Err(GpuError::OutOfMemory(crate::context::one_line(&e)));
        }
        if let Some(e) = validation {
            return Err(GpuError::Validation(crate::context::one_line(&e)));
        }
        if let Some(e) = self.context.take_uncaptured() {
            return Err(GpuError::Validation(e));
        }
        result
    }
}

/// The `View` uniform of a whole frame of `scene`.
fn frame_view(scene: &Scene, frustum: &Frustum, degree: usize) -> View {
    View {
        // layout::terms adds one zero term to the zero polynomial.
        term_count: scene.polynomial.terms().len().max(1) as u32,
        max_iterations: scene.render.max_iterations,
        tolerance: scene.render.tolerance.max(F32_TOLERANCE_FLOOR) as f32,
        light_count: scene.lights.len().min(layout::MAX_LIGHTS) as u32,
        background: layout::pack_rgba8(shade::to_rgba8(scene.background)),
        singular_rgba: layout::pack_rgba8(shade::to_rgba8(scene.effects.singular_color)),
        layers: scene.effects.layers,
        marching_steps: scene.render.marching_steps,
        view_mode: scene.view_mode.code(),
        ..View::new(frustum, degree as u32)
    }
}

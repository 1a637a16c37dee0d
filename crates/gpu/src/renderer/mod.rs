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
use surfcast_core::{Frustum, MAX_DEGREE};
use surfcast_core::{bernstein, effects};

use crate::GpuError;
use crate::context::Context;
use crate::graph::{self, Pass, Resource};
use crate::layout::{self, RootOut, Shading, View};
use crate::shaders::{ConstantSpace, Dispatch, Kernel};

mod buffers;
mod options;
#[cfg(feature = "testing")]
mod single_pass;

pub(crate) use buffers::{BufferSizes, Buffers, PassTimes};
use buffers::{STORAGE, bytes_per_pixel};
pub use options::{RendererOptions, ShadeOutput};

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
        graph::plan_shaped(scene, polish, self.options.cull, self.options.fused_roots)
    }

    /// Whether frames get the f64 polishing pass (asked for, and the device has f64).
    pub fn polishes(&self) -> bool {
        self.options.polish && self.context.has_f64()
    }

    /// The key of `kernel`'s pipeline for `degree` and, where the kernel evaluates f from its
    /// terms, these term exponents.
    fn pipeline_key(&self, kernel: Kernel, degree: usize, exponents: &[[u32; 3]]) -> PipelineKey {
        let constant = if self.options.specialize_degree {
            degree as u32
        } else {
            0
        };
        let per_polynomial = constant != 0
            && self.options.generated_kernels
            && !exponents.is_empty()
            && exponents.len() <= crate::generated::MAX_GENERATED_TERMS
            && graph::bindings(kernel)
                .iter()
                .any(|(r, _)| *r == Resource::Terms);
        (kernel, constant, per_polynomial.then(|| exponents.to_vec()))
    }

    /// The pipeline of `kernel` for `degree` (or the run-time-degree one) and, where the
    /// kernel evaluates f from its terms, for these term exponents; created once.
    fn pipeline(
        &self,
        kernel: Kernel,
        degree: usize,
        exponents: &[[u32; 3]],
    ) -> wgpu::ComputePipeline {
        let key = self.pipeline_key(kernel, degree, exponents);
        if let Some(pipeline) = self
            .pipelines
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key)
        {
            return pipeline.clone();
        }
        let pipeline = self.create_pipeline(&key);
        self.keep_pipeline(key, pipeline.clone());
        pipeline
    }

    fn keep_pipeline(&self, key: PipelineKey, pipeline: wgpu::ComputePipeline) {
        let mut table = self.pipelines.lock().unwrap_or_else(|e| e.into_inner());
        // Pipelines of earlier polynomials go once there are many (a viewer session that
        // edits its equation); the per-degree ones stay.
        if key.2.is_some() && !table.contains_key(&key) {
            let others = table.keys().filter(|k| k.2.is_some()).count();
            if others >= MAX_POLYNOMIAL_PIPELINES {
                table.retain(|k, _| k.2.is_none() || k.2 == key.2);
            }
        }
        table.insert(key, pipeline);
    }

    /// Creates the pipelines of `kernels` that do not exist yet, each on its own thread:
    /// lavapipe compiles (or loads from its cache) inside the call, and a frame's first
    /// pipelines are most of a `--backend gpu` process's serial time. A pipeline whose
    /// creation reports an error is not kept, so the frame creates it again inside its error
    /// scope and reports the error there.
    fn prepare_pipelines(&self, kernels: &[Kernel], degree: usize, exponents: &[[u32; 3]]) {
        let mut missing: Vec<PipelineKey> = {
            let table = self.pipelines.lock().unwrap_or_else(|e| e.into_inner());
            kernels
                .iter()
                .map(|&k| self.pipeline_key(k, degree, exponents))
                .filter(|key| !table.contains_key(key))
                .collect()
        };
        missing.sort_by_key(|key| (key.0, key.1));
        missing.dedup();
        if missing.len() < 2 {
            return;
        }
        // Layouts on this thread, inside the frame's error scope: one beyond the device's
        // limits is reported there.
        for key in &missing {
            self.layouts(key.0);
        }
        let device = &self.context.device;
        let created: Vec<(PipelineKey, Option<wgpu::ComputePipeline>)> = std::thread::scope(|s| {
            let handles: Vec<_> = missing
                .into_iter()
                .map(|key| {
                    s.spawn(move || {
                        // Error scopes are per thread.
                        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
                        let pipeline = self.create_pipeline(&key);
                        let failed = pollster::block_on(scope.pop()).is_some();
                        (key, (!failed).then_some(pipeline))
                    })
                })
                .collect();
            handles.into_iter().filter_map(|h| h.join().ok()).collect()
        });
        for (key, pipeline) in created {
            if let Some(pipeline) = pipeline {
                self.keep_pipeline(key, pipeline);
            }
        }
    }

    fn create_pipeline(&self, key: &PipelineKey) -> wgpu::ComputePipeline {
        let (kernel, constant, exponents) = (key.0, key.1, key.2.as_deref());
        let source = match (constant, exponents) {
            (0, _) => kernel.source(),
            (_, Some(exponents)) => kernel.source_for_polynomial(constant, exponents),
            _ if self.options.generated_kernels => kernel.source_for_degree(constant),
            _ => kernel.hand_written_source_for_degree(constant),
        };
        let module = &self
            .context
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(kernel.file()),
                source: wgpu::ShaderSource::Wgsl(self.constants.apply(source).into()),
            });
        let [gx, gy] = self.options.roots_workgroup;
        let roots = [
            ("DEGREE", f64::from(constant)),
            ("ROOTS_GROUP_X", f64::from(gx)),
            ("ROOTS_GROUP_Y", f64::from(gy)),
        ];
        let constants = if kernel.is_roots() {
            &roots[..]
        } else {
            &roots[..1]
        };
        let (_, layout) = self.layouts(kernel);
        self.context
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(kernel.file()),
                layout: Some(&layout),
                module,
                entry_point: Some("main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    zero_initialize_workgroup_memory: false,
                },
                cache: None,
            })
    }

    /// `kernel`'s bind-group and pipeline layouts, from the binding table (`graph::bindings`,
    /// checked against the WGSL by naga's reflection in the tests) rather than from what the
    /// compiled module happens to use: a kernel compiled for one polynomial reads no `terms`,
    /// and its bind groups stay those of every other variant. Created once per kernel.
    fn layouts(&self, kernel: Kernel) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
        let mut table = self.layouts.lock().unwrap_or_else(|e| e.into_inner());
        table
            .entry(kernel)
            .or_insert_with(|| self.new_layouts(kernel))
            .clone()
    }

    fn new_layouts(&self, kernel: Kernel) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
        let entries: Vec<wgpu::BindGroupLayoutEntry> = graph::bindings(kernel)
            .iter()
            .enumerate()
            .map(|(i, (_, access))| {
                let ty = match (access, self.constants) {
                    (graph::Access::Uniform, ConstantSpace::Uniform) => {
                        wgpu::BufferBindingType::Uniform
                    }
                    (graph::Access::Uniform | graph::Access::Read, _) => {
                        wgpu::BufferBindingType::Storage { read_only: true }
                    }
                    (graph::Access::ReadWrite, _) => {
                        wgpu::BufferBindingType::Storage { read_only: false }
                    }
                };
                wgpu::BindGroupLayoutEntry {
                    binding: i as u32,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                }
            })
            .collect();
        let device = &self.context.device;
        let group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(kernel.file()),
            entries: &entries,
        });
        let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(kernel.file()),
            bind_group_layouts: &[Some(&group)],
            immediate_size: 0,
        });
        (group, pipeline)
    }

    /// Renders `scene`: the view frustum form on the CPU (f64), everything per pixel on the GPU.
    ///
    /// With [`RendererOptions::auto_f64`], a view that f32 cannot resolve (see
    /// `surfcast_core::accuracy::f32_risk`) is rendered by the f64 CPU renderer instead, and
    /// the frame's `remedy` records it; the estimate's time is the `f32_risk` stage.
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
    /// cannot resolve the view, the frame rendered in f64 on the CPU instead (its `remedy`
    /// says so, its first stage is `f32_risk`).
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
        let mut frame = surfcast_core::render_cpu(scene)?;
        let limit = surfcast_core::accuracy::F32_AMBIGUOUS_SHARE * risk.sampled_rays as f64;
        frame.remedy = Some(surfcast_core::Remedy {
            ambiguous_rays: if risk.hit_ambiguous as f64 > limit {
                risk.hit_ambiguous
            } else {
                risk.depth_ambiguous
            },
            sampled_rays: risk.sampled_rays,
            action: "f32 cannot resolve this view: rendered in f64 on the CPU",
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

    /// Rows per tile for an image of `width` columns and ray degree `degree`.
    pub fn tile_rows(&self, width: u32, height: u32, degree: usize) -> u32 {
        let limits = self.context.device.limits();
        let bytes = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let mut pixels = bytes / bytes_per_pixel(degree);
        if let Some(cap) = self.options.max_tile_pixels {
            pixels = pixels.min(cap);
        }
        // Dispatches are 8 rows per workgroup, at most 65535 workgroups per dimension.
        let rows = (pixels / u64::from(width)).clamp(1, 65535 * 8);
        rows.min(u64::from(height)) as u32
    }

    /// The `View` and `Shading` uniforms of a frame of `scene` with form `form`.
    pub(crate) fn uniforms(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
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
        let background = shade::to_rgba8(scene.background);
        let mut frame = Frame::new(frustum.width, frustum.height, background);
        let degree = form.degree();
        let (view, shading) = self.uniforms(scene, frustum, form);

        self.scoped(|| {
            let t = Instant::now();
            let tile_rows = self.tile_rows(frustum.width, frustum.height, degree);
            let buffers = self.buffers(scene, frustum, form, &view, &shading, tile_rows);
            let mut times = PassTimes::default();
            let upload = t.elapsed().as_secs_f64();
            let mut readback = 0.0;
            let mut edges = 0;
            let passes = self.plan(scene);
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
            let all: Vec<Kernel> = passes.iter().map(|p| p.kernel).collect();
            self.prepare_pipelines(&all, degree, &buffers.exponents);
            self.run(&per_frame, &buffers, &view, degree, &mut times)?;
            for row_offset in (0..frustum.height).step_by(tile_rows as usize) {
                let rows = tile_rows.min(frustum.height - row_offset);
                let tile_view = View {
                    row_offset,
                    tile_rows: rows,
                    ..view
                };
                self.run(&per_tile, &buffers, &tile_view, degree, &mut times)?;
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
        let parts = [
            (&buffers.roots, 16 * p),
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
            let roots: &[RootOut] = bytemuck::cast_slice(bytes[0]);
            frame.rgba[4 * start..4 * end].copy_from_slice(bytes[1]);
            frame.depth[start..end].copy_from_slice(bytemuck::cast_slice(bytes[2]));
            let normals: &[[f32; 3]] = bytemuck::cast_slice(bytes[3]);
            frame.normal[start..end].copy_from_slice(normals);
            let flags: &[u32] = bytemuck::cast_slice(bytes[4]);
            for (out, f) in frame.flags[start..end].iter_mut().zip(flags) {
                *out = PixelFlags(*f as u8);
            }
            for (out, r) in frame.iterations[start..end].iter_mut().zip(roots) {
                *out = r.iterations;
            }
            tile_stats = stats(roots);
            let count: &[u32] = bytemuck::cast_slice(bytes[5]);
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
            return Err(GpuError::OutOfMemory(e.to_string()));
        }
        if let Some(e) = validation {
            return Err(GpuError::Validation(e.to_string()));
        }
        if let Some(e) = self.context.take_uncaptured() {
            return Err(GpuError::Validation(e));
        }
        result
    }

    pub(crate) fn storage(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.context.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            // Bindings must not be empty; sizes are kept multiples of 4.
            size: bytes.max(16).next_multiple_of(4),
            usage: STORAGE,
            mapped_at_creation: false,
        })
    }

    fn init<T: Pod>(&self, label: &str, data: &[T], usage: wgpu::BufferUsages) -> wgpu::Buffer {
        let padded = padded(data);
        // Not `create_buffer_init`: it panics when the device is lost (its mapped range is
        // missing); a write on a lost device is an error the scope reports.
        let buffer = self.context.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: padded.len() as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.context.queue.write_buffer(&buffer, 0, &padded);
        buffer
    }

    /// Keeps `buffers` for the next frame's [`Renderer::buffers`] (the GPU work written into
    /// them is queued before anything the next frame writes, so it may still be running).
    pub(crate) fn recycle(&self, buffers: Buffers) {
        *self.spare_buffers.lock().unwrap_or_else(|e| e.into_inner()) = Some(buffers);
    }

    /// The buffers of a frame of `scene`, its inputs written: the spare ones of an earlier
    /// frame where their sizes match ([`BufferSizes`]), else new ones.
    pub(crate) fn buffers(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        view: &View,
        shading: &Shading,
        tile_rows: u32,
    ) -> Buffers {
        let f = &scene.polynomial;
        let n = form.degree() + 1;
        let basis = |count: u32, t: &dyn Fn(u32) -> f64| {
            let mut out = vec![0.0f32; count as usize * n];
            let mut b = [0.0f64; MAX_DEGREE as usize + 1];
            for (p, row) in out.chunks_mut(n).enumerate() {
                bernstein::basis_into(t(p as u32), &mut b[..n]);
                for (o, x) in row.iter_mut().zip(&b) {
                    *o = *x as f32;
                }
            }
            out
        };
        let form32: Vec<f32> = form.coefficients().iter().map(|&g| g as f32).collect();
        let pixels = u64::from(frustum.width) * u64::from(tile_rows);
        // Bound as uniform or storage buffers (see `ConstantSpace`).
        let uniform = wgpu::BufferUsages::UNIFORM
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST;
        let fr = frustum;
        let view64: Vec<f64> = [fr.eye, fr.fwd, fr.right, fr.up]
            .iter()
            .flat_map(|v| v.to_array())
            .chain([fr.tx, fr.ty, fr.z_near, fr.z_far])
            .collect();
        let terms = layout::terms(f);
        let mut coefficients64: Vec<f64> = f.terms().iter().map(|t| t.coefficient).collect();
        coefficients64.resize(terms.len(), 0.0);
        let degree = form.degree();
        let shadow_basis: Vec<f32> = if degree > 0 {
            surfcast_core::vff::collocation_inverse(degree)
                .iter()
                .chain(&surfcast_core::vff::chebyshev_nodes(degree))
                .map(|&x| x as f32)
                .collect()
        } else {
            vec![0.0]
        };
        let background: Vec<u32> = (0..frustum.height)
            .map(|r| layout::pack_rgba8(scene.background_rgba8(r)))
            .collect();
        let tile_ranges = vec![[0.0f32, 1.0]; tile_count(frustum.width, tile_rows)];
        let sizes = BufferSizes {
            width: frustum.width,
            height: frustum.height,
            tile_rows,
            degree,
            inputs: [
                padded(&terms).len(),
                padded(&coefficients64).len(),
                padded(&shadow_basis).len(),
                padded(&tile_ranges).len(),
            ],
        };
        let spare = self
            .spare_buffers
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        // Empty: this frame is too small for kernels compiled for its polynomial.
        let image = u64::from(frustum.width) * u64::from(frustum.height);
        let exponents: Vec<[u32; 3]> = if image >= self.options.polynomial_kernel_min_pixels {
            terms.iter().map(|t| [t.x, t.y, t.z]).collect()
        } else {
            Vec::new()
        };
        if let Some(mut old) = spare.filter(|old| old.sizes == sizes) {
            old.exponents = exponents;
            let queue = &self.context.queue;
            let write =
                |buffer: &wgpu::Buffer, bytes: Vec<u8>| queue.write_buffer(buffer, 0, &bytes);
            write(&old.view, padded(std::slice::from_ref(view)));
            write(&old.view64, padded(&view64));
            write(&old.coefficients64, padded(&coefficients64));
            write(&old.shading, padded(std::slice::from_ref(shading)));
            write(&old.terms, padded(&terms));
            write(&old.form, padded(&form32));
            write(
                &old.column_basis,
                padded(&basis(frustum.width, &|p| frustum.u_of_column(p))),
            );
            write(
                &old.row_basis,
                padded(&basis(frustum.height, &|r| frustum.v_of_row(r))),
            );
            write(&old.shadow_basis, padded(&shadow_basis));
            write(&old.background, padded(&background));
            write(&old.tile_ranges, padded(&tile_ranges));
            // Zero (no light blocked) unless this frame's shadows pass writes it.
            let mut encoder =
                self.context
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("recycled buffers"),
                    });
            encoder.clear_buffer(&old.shadow_mask, 0, None);
            queue.submit([encoder.finish()]);
            return old;
        }
        Buffers {
            sizes,
            exponents,
            bind_groups: Mutex::new(HashMap::new()),
            view: self.init("view", std::slice::from_ref(view), uniform),
            view64: self.init("view f64", &view64, STORAGE),
            coefficients64: self.init("term coefficients f64", &coefficients64, STORAGE),
            shading: self.init("shading", std::slice::from_ref(shading), uniform),
            terms: self.init("terms", &terms, STORAGE),
            form: self.init("frustum form", &form32, STORAGE),
            column_basis: self.init(
                "column basis",
                &basis(frustum.width, &|p| frustum.u_of_column(p)),
                STORAGE,
            ),
            row_basis: self.init(
                "row basis",
                &basis(frustum.height, &|r| frustum.v_of_row(r)),
                STORAGE,
            ),
            columns: self.storage("columns", 4 * u64::from(frustum.width) * (n * n) as u64),
            coefficients: self.storage("ray coefficients", 4 * pixels * n as u64),
            intervals: self.storage("clip intervals", 8 * pixels),
            roots: self.storage("roots", 16 * pixels),
            rgba: self.storage("rgba", 4 * pixels),
            depth: self.storage("depth", 4 * pixels),
            normals: self.storage("normals", 12 * pixels),
            flags: self.storage("flags", 4 * pixels),
            edge_count: self.storage("edge count", 4),
            edge_list: self.storage("edge list", 4 * pixels),
            blended: self.storage("blended edge colours", 4 * pixels),
            shadow_basis: self.init("shadow basis", &shadow_basis, STORAGE),
            // Zero (no light blocked) unless the shadows pass writes it.
            shadow_mask: self.storage("shadow mask", 4 * pixels),
            background: self.init("background rows", &background, STORAGE),
            iteration_stats: self.storage("iteration statistics", 24),
            // The full range for every tile, unless the tile bounds pass overwrites it.
            tile_ranges: self.init("tile w-ranges", &tile_ranges, STORAGE),
            edge_args: self.context.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("edge dispatch"),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
        }
    }

    /// The bind group of `kernel`'s pipeline over `buffers`, in binding order.
    fn bind_group(&self, kernel: Kernel, b: &Buffers) -> wgpu::BindGroup {
        let mut groups = b.bind_groups.lock().unwrap_or_else(|e| e.into_inner());
        groups
            .entry(kernel)
            .or_insert_with(|| {
                let entries: Vec<wgpu::BindGroupEntry> = graph::bindings(kernel)
                    .iter()
                    .enumerate()
                    .map(|(i, (resource, _))| wgpu::BindGroupEntry {
                        binding: i as u32,
                        resource: b.get(*resource).as_entire_binding(),
                    })
                    .collect();
                self.context
                    .device
                    .create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some(kernel.file()),
                        layout: &self.layouts(kernel).0,
                        entries: &entries,
                    })
            })
            .clone()
    }

    /// Workgroup counts of `kernel` for `view`'s tile.
    fn workgroups(&self, kernel: Kernel, view: &View, degree: usize) -> (u32, u32) {
        let n = degree as u32 + 1;
        match kernel.info().dispatch {
            Dispatch::Roots => {
                let [gx, gy] = self.options.roots_workgroup;
                (view.width.div_ceil(gx), view.tile_rows.div_ceil(gy))
            }
            Dispatch::Columns => ((n * n).div_ceil(64), view.width),
            Dispatch::Single | Dispatch::Indirect => (1, 1),
            Dispatch::ScreenTiles => {
                let tile = surfcast_core::cull::TILE;
                let last = view.row_offset + view.tile_rows - 1;
                let down = last / tile - view.row_offset / tile + 1;
                (view.width.div_ceil(tile).div_ceil(8), down.div_ceil(8))
            }
            Dispatch::Pixels => (view.width.div_ceil(8), view.tile_rows.div_ceil(8)),
        }
    }

    /// Writes `view`, runs `kernels` in order and waits for them. With timestamps all passes
    /// go in one submission; without, each pass is its own submission timed on the wall clock.
    pub(crate) fn run(
        &self,
        kernels: &[Kernel],
        buffers: &Buffers,
        view: &View,
        degree: usize,
        times: &mut PassTimes,
    ) -> Result<(), GpuError> {
        self.prepare_pipelines(kernels, degree, &buffers.exponents);
        let ctx = &self.context;
        ctx.queue
            .write_buffer(&buffers.view, 0, bytemuck::bytes_of(view));
        if kernels.contains(&Kernel::EdgeDetect) {
            ctx.queue.write_buffer(&buffers.edge_count, 0, &[0; 4]);
        }
        if kernels.contains(&Kernel::IterationStats) {
            ctx.queue
                .write_buffer(&buffers.iteration_stats, 0, &[0; 24]);
        }
        let encode = |encoder: &mut wgpu::CommandEncoder,
                      kernel: Kernel,
                      timestamps: Option<(&wgpu::QuerySet, u32)>| {
            let pipeline = self.pipeline(kernel, degree, &buffers.exponents);
            let group = self.bind_group(kernel, buffers);
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(kernel.pass()),
                timestamp_writes: timestamps.map(|(query_set, i)| {
                    wgpu::ComputePassTimestampWrites {
                        query_set,
                        beginning_of_pass_write_index: Some(2 * i),
                        end_of_pass_write_index: Some(2 * i + 1),
                    }
                }),
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            match kernel.info().dispatch {
                // Sized by the edge count on the GPU: the work grows with the edges only.
                Dispatch::Indirect => pass.dispatch_workgroups_indirect(&buffers.edge_args, 0),
                _ => {
                    let (x, y) = self.workgroups(kernel, view, degree);
                    pass.dispatch_workgroups(x, y, 1);
                }
            }
        };
        if ctx.has_timestamps() && self.options.gpu_timestamps {
            let count = 2 * kernels.len() as u32;
            let query_set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            });
            let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size: 8 * u64::from(count),
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let mut encoder = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("passes"),
                });
            for (i, &k) in kernels.iter().enumerate() {
                encode(&mut encoder, k, Some((&query_set, i as u32)));
            }
            encoder.resolve_query_set(&query_set, 0..count, &resolve, 0);
            ctx.queue.submit([encoder.finish()]);
            let ticks: Vec<u64> = self.read(&resolve, count as usize)?;
            let period = f64::from(ctx.queue.get_timestamp_period()) * 1e-9;
            for (i, &k) in kernels.iter().enumerate() {
                let dt = ticks[2 * i + 1].saturating_sub(ticks[2 * i]);
                times.add(k.pass(), dt as f64 * period);
            }
        } else {
            for &k in kernels {
                let t = Instant::now();
                let mut encoder =
                    ctx.device
                        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                            label: Some(k.pass()),
                        });
                encode(&mut encoder, k, None);
                let index = ctx.queue.submit([encoder.finish()]);
                self.wait(Some(index))?;
                times.add(k.pass(), t.elapsed().as_secs_f64());
            }
        }
        Ok(())
    }

    pub(crate) fn wait(&self, index: Option<wgpu::SubmissionIndex>) -> Result<(), GpuError> {
        self.context
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: index,
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| GpuError::DeviceLost(e.to_string()))
    }

    /// Copies the first `count` elements of `buffer` back to the host.
    pub(crate) fn read<T: Pod>(
        &self,
        buffer: &wgpu::Buffer,
        count: usize,
    ) -> Result<Vec<T>, GpuError> {
        let bytes = (count * std::mem::size_of::<T>()) as u64;
        let mut out = Vec::new();
        self.read_with(&[(buffer, bytes)], |b| {
            out = bytemuck::pod_collect_to_vec(b[0]);
        })?;
        Ok(out)
    }

    /// Copies the first `bytes` of each buffer into staging buffers (one submission, one
    /// wait) and hands the mapped bytes to `f`, without further copies. The parts share as
    /// few staging buffers as the device's buffer size allows (each part alone fits, as its
    /// source buffer does).
    fn read_with(
        &self,
        parts: &[(&wgpu::Buffer, u64)],
        f: impl FnOnce(&[&[u8]]),
    ) -> Result<(), GpuError> {
        let ctx = &self.context;
        // Copy offsets must be multiples of 4 (and of 16 keeps every cast aligned).
        let padded = |b: u64| b.next_multiple_of(16);
        let limit = ctx.device.limits().max_buffer_size;
        let mut sizes: Vec<u64> = Vec::new();
        let mut places = Vec::with_capacity(parts.len());
        for (_, bytes) in parts {
            let p = padded(*bytes);
            if sizes.last().is_none_or(|&s| s > 0 && s + p > limit) {
                sizes.push(0);
            }
            let i = sizes.len() - 1;
            places.push((i, sizes[i]));
            sizes[i] += p;
        }
        let staging: Vec<wgpu::Buffer> = sizes
            .iter()
            .map(|&size| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("readback"),
                    size: size.max(16),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })
            .collect();
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        for ((buffer, bytes), &(i, offset)) in parts.iter().zip(&places) {
            if *bytes > 0 {
                encoder.copy_buffer_to_buffer(buffer, 0, &staging[i], offset, *bytes);
            }
        }
        let index = ctx.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        for buffer in &staging {
            let tx = tx.clone();
            buffer.map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
        }
        drop(tx);
        self.wait(Some(index))?;
        for _ in &staging {
            rx.recv()
                .map_err(|e| GpuError::Map(e.to_string()))?
                .map_err(|e| GpuError::Map(e.to_string()))?;
        }
        {
            let views = staging
                .iter()
                .map(|b| b.get_mapped_range(..))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| GpuError::Map(e.to_string()))?;
            let slices: Vec<&[u8]> = parts
                .iter()
                .zip(&places)
                .map(|((_, bytes), &(i, offset))| {
                    &views[i][offset as usize..(offset + bytes) as usize]
                })
                .collect();
            f(&slices);
        }
        for buffer in &staging {
            buffer.unmap();
        }
        Ok(())
    }
}

/// Screen tiles (of `surfcast_core::cull::TILE` pixels) that a row tile of `rows` image rows
/// touches: a screen-tile row more than `rows` alone would need, as row tiles need not start
/// on a screen-tile row.
/// `data`'s bytes padded as buffers are: at least 16 (bindings must not be empty), a
/// multiple of 4.
fn padded<T: Pod>(data: &[T]) -> Vec<u8> {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    let mut padded = bytes.to_vec();
    padded.resize(bytes.len().max(16).next_multiple_of(4), 0);
    padded
}

fn tile_count(width: u32, rows: u32) -> usize {
    let tile = surfcast_core::cull::TILE;
    (width.div_ceil(tile) * (rows.div_ceil(tile) + 1)) as usize
}

/// Root-finder statistics of one tile's root records.
fn stats(roots: &[RootOut]) -> IterationStats {
    let mut s = IterationStats::default();
    for r in roots.iter().filter(|r| r.searched()) {
        s.add(r.iterations, r.hit(), r.converged());
    }
    s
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

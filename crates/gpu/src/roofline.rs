//! The roofline: what the adapter can attain (an f32 multiply-add rate and a memory
//! bandwidth, from the micro-benchmarks in `shaders/roofline/`) and what each pass of a frame
//! computes, counted analytically from the degree, the image and the frame's iteration
//! statistics. `cargo bench --bench roofline` divides one by the other.
//!
//! The counts are flops (a multiply-add is 2) of the arithmetic the pass's WGSL does per
//! item, n = d + 1 coefficients:
//! - column coefficients: each of the W columns contracts the (d+1)^3 form with B_i(u_p):
//!   2 n^3 per column;
//! - ray coefficients: 2 n^2 per pixel (c_k = Σ_j H_p\[j\]\[k\] B_j(v));
//! - clip: the restriction to [a, b] is two de Casteljau passes, n(n−1)/2 lerps of 3 flops
//!   each: 3 n (n − 1) per pixel with a non-empty interval;
//! - roots: knot insertion (and the other finders) update about n coefficients of 3 flops per
//!   iteration: 3 n per iteration, over the frame's total iterations (the arithmetic alone:
//!   an undercount of what a lane executes);
//! - coefficients, clip and roots in one pass (the default, generated per degree), counted
//!   for Bézier subdivision (the kernels' default search) and knot insertion (the hybrid's
//!   and sign marching's steps are not counted): the ray coefficients and the clip
//!   restriction of each pixel with a non-empty interval as above, plus, per iteration,
//!   every operation a lane executes in a steady-state step of the generated search,
//!   compares, selects, logic and register moves included
//!   ([`crate::generated::search_ops_per_step`], counted on the WGSL);
//! - shade: f and ∇f from the monomials (4 flops per term for the value and three partials,
//!   Horner-free) plus about 60 for the lighting of each light, per hit pixel.
//!
//! Passes whose work is mostly memory or control flow (polish in f64, effects) are not
//! counted.
//!
//! [`pass_bytes`] counts the storage traffic the same way, per item, as if nothing were
//! cached: ray coefficients read H_p (n^2 floats) and B(v) (n) and write n; clip reads and
//! writes n and writes its interval; roots read n and the interval and write a 16-byte
//! record; the fused pass reads the list entry, interval, H_p and B(v) of each listed ray and
//! writes its record; shading reads the record and f's monomials (16 bytes each) and writes
//! 24 bytes of image, depth, normal and flags.

use std::time::Instant;

use surfcast_core::{Frame, RootFinder};

use crate::GpuError;
use crate::renderer::Renderer;

/// Rounds of the multiply-add benchmark per invocation (`ROUNDS` in `fma.wgsl`).
pub const FMA_ROUNDS: u32 = 1024;
/// Invocations of the multiply-add benchmark.
pub const FMA_INVOCATIONS: u32 = 64 * 1024;
/// Flops per invocation and round: 8 chains × 4 lanes × 2.
pub const FMA_FLOPS_PER_ROUND: f64 = 64.0;
/// Bytes of the copy benchmark's source (and destination).
pub const COPY_BYTES: u64 = 64 << 20;

/// What the adapter attains in the micro-benchmarks (medians after a warm-up run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attainable {
    pub gflops: f64,
    pub bandwidth_gb_s: f64,
}

/// The value invocation `id` of `fma.wgsl` writes, computed on the CPU in f32 (its twin).
pub fn fma_twin(id: u32, rounds: u32) -> f32 {
    let s = (id % 7) as f32 * 0.001;
    let base = [s, s + 0.1, s + 0.2, s + 0.3];
    let mut sum = 0.0f32;
    let mut chains = [[0.0f32; 4]; 8];
    for (c, chain) in chains.iter_mut().enumerate() {
        *chain = base.map(|x| x + 0.01 * c as f32);
    }
    for _ in 0..rounds {
        for chain in &mut chains {
            for x in chain.iter_mut() {
                *x = x.mul_add(0.9999, 0.0001);
            }
        }
    }
    // The WGSL adds the eight vec4s, then the four lanes.
    let mut total = [0.0f32; 4];
    for chain in &chains {
        for (t, x) in total.iter_mut().zip(chain) {
            *t += x;
        }
    }
    for t in total {
        sum += t;
    }
    sum
}

/// Flops of `pass` in `frame` (degree `degree`, `terms` monomials in f, `lights` lights,
/// searched by `finder`), as the module documentation counts them; `None` for passes not
/// counted.
pub fn pass_flops(
    pass: &str,
    frame: &Frame,
    degree: usize,
    terms: usize,
    lights: usize,
    finder: RootFinder,
) -> Option<f64> {
    let n = degree as f64 + 1.0;
    let pixels = f64::from(frame.width) * f64::from(frame.height);
    let searched = frame.stats.rays_searched as f64;
    let hits = frame.flags.iter().filter(|f| f.hit()).count() as f64;
    match pass {
        "column_coefficients" => Some(f64::from(frame.width) * 2.0 * n.powi(3)),
        "ray_coefficients" => Some(pixels * 2.0 * n * n),
        "clip" => Some(searched * 3.0 * n * (n - 1.0)),
        "roots" => Some(frame.stats.total_iterations as f64 * 3.0 * n),
        "coefficients_clip_roots" => {
            let step = crate::generated::search_ops_per_step(finder, degree as u32)?;
            Some(
                searched * (2.0 * n * n + 3.0 * n * (n - 1.0))
                    + frame.stats.total_iterations as f64 * step as f64,
            )
        }
        "shade" => Some(hits * (4.0 * terms as f64 + 60.0 * lights as f64)),
        _ => None,
    }
}

/// Bytes of storage traffic of `pass` in `frame`, as the module documentation counts them;
/// `None` for passes not counted.
pub fn pass_bytes(pass: &str, frame: &Frame, degree: usize, terms: usize) -> Option<f64> {
    let n = degree as f64 + 1.0;
    let pixels = f64::from(frame.width) * f64::from(frame.height);
    let searched = frame.stats.rays_searched as f64;
    let hits = frame.flags.iter().filter(|f| f.hit()).count() as f64;
    match pass {
        "column_coefficients" => Some(f64::from(frame.width) * 4.0 * (n.powi(3) + n + n * n)),
        "ray_coefficients" => Some(pixels * 4.0 * (n * n + 2.0 * n)),
        "clip" => Some(pixels * 8.0 + searched * 8.0 * n),
        "roots" => Some(pixels * 24.0 + searched * 4.0 * n),
        // Over the rows' spans: per searched ray three words of the span table and its
        // tile's w-range in, its interval and record out, the column data and the row basis
        // in (the coefficients are written only for transparency and singular points, which
        // the roofline's scenes do not have; the few span pixels outside the clip region are
        // not counted).
        "coefficients_clip_roots" => Some(searched * (44.0 + 4.0 * (n * n + n))),
        "shade" => Some(pixels * 16.0 + hits * (16.0 * terms as f64 + 24.0)),
        _ => None,
    }
}

impl Renderer {
    /// Runs the roofline micro-benchmarks (`fma.wgsl`, `copy.wgsl`), five timed runs each
    /// after a warm-up, and checks their results against the twins.
    pub fn attainable(&self) -> Result<Attainable, GpuError> {
        let device = &self.context().device;
        let pipeline = |path: &str, constants: &[(&str, f64)]| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(path),
                source: wgpu::ShaderSource::Wgsl(crate::shaders::wgsl(path).into()),
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(path),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    zero_initialize_workgroup_memory: false,
                },
                cache: None,
            })
        };
        let mut result = None;
        self.scoped(|| {
            let fma = pipeline("roofline/fma.wgsl", &[("ROUNDS", f64::from(FMA_ROUNDS))]);
            let sums = self.storage("roofline sums", 4 * u64::from(FMA_INVOCATIONS));
            let fma_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("roofline fma"),
                layout: &fma.get_bind_group_layout(0),
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: sums.as_entire_binding(),
                }],
            });
            let fma_seconds = self.time_dispatches(&fma, &fma_group, (FMA_INVOCATIONS / 64, 1))?;
            let got: Vec<f32> = self.read(&sums, FMA_INVOCATIONS as usize)?;
            for id in [0, 1, 6, FMA_INVOCATIONS - 1] {
                let want = fma_twin(id, FMA_ROUNDS);
                // Same operations in the same order; a GPU without fused fma rounds twice.
                if (got[id as usize] - want).abs() > 1e-4 * want.abs().max(1.0) {
                    return Err(GpuError::Validation(format!(
                        "roofline fma: invocation {id} wrote {}, its twin {want}",
                        got[id as usize]
                    )));
                }
            }
            let copy = pipeline("roofline/copy.wgsl", &[]);
            let vectors = COPY_BYTES / 16;
            let src = self.storage("roofline source", COPY_BYTES);
            let dst = self.storage("roofline destination", COPY_BYTES);
            let pattern: Vec<f32> = (0..vectors * 4).map(|i| (i % 1021) as f32).collect();
            self.context()
                .queue
                .write_buffer(&src, 0, bytemuck::cast_slice(&pattern));
            let copy_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("roofline copy"),
                layout: &copy.get_bind_group_layout(0),
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: src.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: dst.as_entire_binding(),
                    },
                ],
            });
            let groups = vectors.div_ceil(64) as u32;
            let copy_seconds = self.time_dispatches(
                &copy,
                &copy_group,
                (groups.min(32768), groups.div_ceil(32768)),
            )?;
            let copied: Vec<f32> = self.read(&dst, pattern.len())?;
            if copied != pattern {
                return Err(GpuError::Validation(
                    "roofline copy: dst differs from src".into(),
                ));
            }
            let flops = f64::from(FMA_INVOCATIONS) * f64::from(FMA_ROUNDS) * FMA_FLOPS_PER_ROUND;
            result = Some(Attainable {
                gflops: flops / fma_seconds * 1e-9,
                bandwidth_gb_s: 2.0 * COPY_BYTES as f64 / copy_seconds * 1e-9,
            });
            Ok(())
        })?;
        result.ok_or_else(|| GpuError::Map("roofline measured nothing".into()))
    }

    /// Median wall time of five dispatches of `pipeline` (each submitted and waited for)
    /// after one warm-up dispatch.
    fn time_dispatches(
        &self,
        pipeline: &wgpu::ComputePipeline,
        group: &wgpu::BindGroup,
        (x, y): (u32, u32),
    ) -> Result<f64, GpuError> {
        let ctx = self.context();
        let mut times = Vec::new();
        for run in 0..6 {
            let mut encoder = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("roofline"),
                });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups(x, y, 1);
            }
            let t = Instant::now();
            let index = ctx.queue.submit([encoder.finish()]);
            self.wait(Some(index))?;
            if run > 0 {
                times.push(t.elapsed().as_secs_f64());
            }
        }
        times.sort_by(f64::total_cmp);
        Ok(times[times.len() / 2])
    }
}

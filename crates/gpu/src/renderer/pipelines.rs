//! The renderer's pipelines, layouts and bind groups: one table of pipelines keyed by kernel,
//! degree and (for kernels that evaluate f) term exponents, each kernel's layouts from the
//! kernel table, bind groups kept with the frame's buffers.

use super::*;

impl Renderer {
    /// The key of `kernel`'s pipeline for `degree` and, where the kernel evaluates f from its
    /// terms, these term exponents.
    pub(super) fn pipeline_key(
        &self,
        kernel: Kernel,
        degree: usize,
        exponents: &[[u32; 3]],
    ) -> PipelineKey {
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
    pub(super) fn pipeline(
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

    pub(super) fn keep_pipeline(&self, key: PipelineKey, pipeline: wgpu::ComputePipeline) {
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
    pub(super) fn prepare_pipelines(
        &self,
        kernels: &[Kernel],
        degree: usize,
        exponents: &[[u32; 3]],
    ) {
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

    pub(super) fn create_pipeline(&self, key: &PipelineKey) -> wgpu::ComputePipeline {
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
    pub(super) fn layouts(&self, kernel: Kernel) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
        let mut table = self.layouts.lock().unwrap_or_else(|e| e.into_inner());
        table
            .entry(kernel)
            .or_insert_with(|| self.new_layouts(kernel))
            .clone()
    }

    pub(super) fn new_layouts(
        &self,
        kernel: Kernel,
    ) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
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

    /// The bind group of `kernel`'s pipeline over `buffers`, in binding order.
    pub(super) fn bind_group(&self, kernel: Kernel, b: &Buffers) -> wgpu::BindGroup {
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
}

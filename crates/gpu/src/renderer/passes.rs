//! Encoding and running a frame's passes (dispatch sizes from the kernel table, timestamps
//! or wall-clock pass times) and reading buffers back.

use super::*;

impl Renderer {
    /// Workgroup counts of `kernel` for `view`'s tile, whose ray spans hold `rays` rays.
    pub(super) fn workgroups(
        &self,
        kernel: Kernel,
        view: &View,
        degree: usize,
        rays: u32,
    ) -> (u32, u32) {
        let n = degree as u32 + 1;
        // The reflected size of the kernel's workgroups, or the renderer's for the roots.
        let [gx, gy, _] = kernel.workgroup_size().unwrap_or({
            let [gx, gy] = self.options.roots_workgroup;
            [gx, gy, 1]
        });
        match kernel.info().dispatch {
            Dispatch::Columns => ((n * n).div_ceil(gx), view.width),
            Dispatch::Single | Dispatch::Indirect(_) => (1, 1),
            Dispatch::RaySpans => layout::list_dispatch(rays),
            Dispatch::PixelQuads => {
                layout::list_dispatch((view.width * view.tile_rows).div_ceil(4))
            }
            Dispatch::ScreenTiles => {
                let tile = surfcast_core::cull::TILE;
                let last = view.row_offset + view.tile_rows - 1;
                let down = last / tile - view.row_offset / tile + 1;
                (view.width.div_ceil(tile).div_ceil(gx), down.div_ceil(gy))
            }
            Dispatch::Pixels | Dispatch::Roots => {
                (view.width.div_ceil(gx), view.tile_rows.div_ceil(gy))
            }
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
        // A list starts empty in the batch whose kernel appends to it (its count first).
        for list in [Resource::EdgeCount, Resource::HitList] {
            if kernels.iter().any(|&k| graph::appends_to(k, list)) {
                ctx.queue.write_buffer(buffers.get(list), 0, &[0; 4]);
            }
        }
        let rays = self.write_ray_spans(kernels, buffers, view);
        if kernels.contains(&Kernel::IterationStats) {
            ctx.queue
                .write_buffer(&buffers.iteration_stats, 0, &[0; 24]);
        }
        let encode = |encoder: &mut wgpu::CommandEncoder,
                      kernel: Kernel,
                      timestamps: Option<(&wgpu::QuerySet, u32)>| {
            let pipeline = self.pipeline(kernel, degree, &buffers.exponents);
            let group = self.bind_group(kernel, buffers);
            if kernel.info().dispatch == Dispatch::RaySpans {
                // The empty interval and record, which every pixel outside the spans keeps.
                let pixels = u64::from(view.width) * u64::from(view.tile_rows);
                encoder.clear_buffer(&buffers.intervals, 0, Some(8 * pixels));
                encoder.clear_buffer(&buffers.roots, 0, Some(16 * pixels));
            }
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
                // Sized by a count on the GPU: the work grows with the edges or hits only.
                Dispatch::Indirect(args) => pass.dispatch_workgroups_indirect(buffers.get(args), 0),
                _ => {
                    let (x, y) = self.workgroups(kernel, view, degree, rays);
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

    /// For a batch with a kernel over the tile's ray spans: writes the tile's span table;
    /// returns how many rays the spans hold (0 for other batches).
    fn write_ray_spans(&self, kernels: &[Kernel], buffers: &Buffers, view: &View) -> u32 {
        if !kernels
            .iter()
            .any(|k| k.info().dispatch == Dispatch::RaySpans)
        {
            return 0;
        }
        let first = view.row_offset as usize;
        let rows = &buffers.row_columns[first..first + view.tile_rows as usize];
        let mut table = Vec::new();
        let rays = layout::ray_spans(&layout::ray_groups(rows), &mut table);
        self.context
            .queue
            .write_buffer(&buffers.ray_spans, 0, bytemuck::cast_slice(&table));
        rays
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
    pub(super) fn read_with(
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

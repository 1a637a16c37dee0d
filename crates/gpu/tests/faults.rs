//! GPU faults surface as typed errors, never as panics, and a new context recovers: the
//! faults that can be provoked on lavapipe.
//!
//! - Device loss: `wgpu::Device::destroy`, as a driver reset would leave it.
//! - Validation: kernels whose bindings exceed the device's limits (storage-buffer
//!   constants forced on a device with WebGPU's default of 8 storage buffers per stage).
//! - Allocation beyond the limits: a frame larger than a device's buffer limits is rendered
//!   in row tiles that each fit (and is refused by the single-pass API that cannot tile), so
//!   no buffer beyond the limits is ever asked for.
//!
//! Out of memory cannot be provoked safely here: lavapipe's buffers are host memory under
//! Linux overcommit, so an allocation too large for the machine gets the process killed
//! rather than an error. The renderer maps wgpu's out-of-memory scope to
//! `GpuError::OutOfMemory` the same way it maps validation errors.

use surfcast_core::{FrustumForm, gallery};
use surfcast_gpu::{ConstantSpace, Context, GpuError, Renderer, RendererOptions, testing};

fn small(name: &str, width: u32, height: u32) -> surfcast_core::Scene {
    gallery::scene(name)
        .expect("gallery scene")
        .with_size(width, height)
        .expect("size")
}

/// A device of the test adapter with `limits` instead of the ones surfcast asks for.
fn device_with(limits: wgpu::Limits) -> Context {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .expect("adapter");
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("limited device"),
        required_limits: limits,
        ..Default::default()
    }))
    .expect("device");
    Context::from_device(device, queue, info)
}

#[test]
fn a_destroyed_device_is_a_typed_error_and_a_new_context_recovers() {
    let Some(ctx) = testing::context_or_skip("a_destroyed_device_is_a_typed_error") else {
        return;
    };
    let scene = small("torus", 24, 16);
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders");
    let good = renderer.render(&scene).expect("render before the loss");
    assert!(ctx.lost().is_none());
    ctx.device.destroy();
    // The callback may run on the next poll; the next frame polls.
    let err = renderer
        .render(&scene)
        .expect_err("a frame on a destroyed device");
    assert!(matches!(err, GpuError::DeviceLost(_)), "{err:?}");
    assert!(ctx.lost().is_some(), "the device-lost callback ran");
    assert!(!err.to_string().contains('\n'), "one line: {err}");
    // And again: every later call fails the same way, without panicking.
    let again = renderer.render(&scene).expect_err("still lost");
    assert!(matches!(again, GpuError::DeviceLost(_)), "{again:?}");
    // Recovery is a new context and renderer (what the viewer's restart does).
    let fresh = Context::new().expect("a new context");
    let frame = Renderer::new(&fresh, RendererOptions::gpu_only())
        .expect("shaders")
        .render(&scene)
        .expect("render after recovery");
    assert_eq!(frame.depth, good.depth);
}

#[test]
fn bindings_beyond_the_device_limits_are_a_validation_error() {
    if testing::context_or_skip("bindings_beyond_the_device_limits").is_none() {
        return;
    }
    let ctx = device_with(wgpu::Limits::default());
    assert_eq!(ctx.device.limits().max_storage_buffers_per_shader_stage, 8);
    let scene = small("torus", 24, 16);
    // Chosen by the limits: uniform constants, and the frame renders.
    let auto = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders");
    assert_eq!(auto.constant_space(), ConstantSpace::Uniform);
    auto.render(&scene).expect("render with uniform constants");
    // Forced to storage: the shade kernel binds 10 storage buffers, more than the device's 8.
    let forced = Renderer::new(
        &ctx,
        RendererOptions {
            constant_space: Some(ConstantSpace::Storage),
            ..RendererOptions::gpu_only()
        },
    )
    .expect("modules compile; pipelines are created on first use");
    let err = forced
        .render(&scene)
        .expect_err("pipelines beyond the limits");
    match &err {
        GpuError::Validation(message) => {
            assert!(message.contains("StorageBuffers"), "{message}")
        }
        other => panic!("expected a validation error, got {other:?}"),
    }
    // The device is still usable: the error was caught in its scope.
    auto.render(&scene)
        .expect("render after the validation error");
}

#[test]
fn frames_beyond_the_buffer_limits_are_tiled_or_refused() {
    let Some(full) = testing::context_or_skip("frames_beyond_the_buffer_limits") else {
        return;
    };
    // 64 KiB buffers: 4096 pixels of 16-byte root records, so 64 × 64 needs several tiles.
    let ctx = device_with(wgpu::Limits {
        max_buffer_size: 1 << 16,
        max_storage_buffer_binding_size: 1 << 16,
        ..wgpu::Limits::default()
    });
    let scene = small("barth_sextic", 64, 96);
    // The limited device has no SHADER_F64: compare without the polish on both.
    let options = RendererOptions {
        polish: false,
        ..RendererOptions::gpu_only()
    };
    let limited = Renderer::new(&ctx, options).expect("shaders");
    assert!(limited.tile_rows(64, 96, 6) < 96, "the frame needs tiles");
    let tiled = limited.render(&scene).expect("tiled render");
    let whole = Renderer::new(&full, options)
        .expect("shaders")
        .render(&scene)
        .expect("render");
    let differ = tiled
        .depth
        .iter()
        .zip(&whole.depth)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differ, 0, "tiles do not change the frame");
    let frustum = scene.frustum().expect("view");
    let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
    let err = limited
        .ray_coefficients(&scene, &frustum, &form)
        .expect_err("a single pass cannot tile");
    assert!(matches!(err, GpuError::ImageTooLarge(_)), "{err:?}");
}

/// A 64×16 RGBA texture on `device` that a texture frame can be copied into.
fn texture_on(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("target texture"),
        size: wgpu::Extent3d {
            width: 64,
            height: 16,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}

/// A texture made by another device (here another instance's) is refused with an error, not
/// a panic inside wgpu.
#[test]
fn a_texture_of_another_device_is_an_error() {
    let Some(ctx) = testing::context_or_skip("a_texture_of_another_device_is_an_error") else {
        return;
    };
    // Two devices of one instance: a texture of another instance cannot be detected (see
    // `render_to_texture`).
    let _ = ctx;
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .expect("adapter");
    let device = |label| {
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some(label),
            required_features: wgpu::Features::TIMESTAMP_QUERY,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .expect("device");
        Context::from_device(device, queue, adapter.get_info())
    };
    let (ctx, other) = (device("renderer's"), device("other"));
    let scene = small("torus", 64, 16);
    // Both ways a frame reaches the texture: the kernels' copy, and the upload of a CPU frame.
    for cpu_texture_frames in [false, true] {
        let options = RendererOptions {
            cpu_texture_frames,
            ..RendererOptions::gpu_only()
        };
        let renderer = Renderer::new(&ctx, options).expect("shaders");
        let err = renderer
            .render_to_texture(&scene, &texture_on(&other.device))
            .expect_err("another device's texture");
        let message = err.to_string();
        assert!(!message.contains('\n'), "one line: {message}");
        assert!(
            message.contains("other") && message.contains("renderer's"),
            "{message}"
        );
        // The renderer's own device is unharmed.
        renderer
            .render_to_texture(&scene, &texture_on(&ctx.device))
            .expect("own texture");
    }
}

//! surfcast inside an application's own wgpu device: the application creates the device
//! (asking for what surfcast uses, where the adapter has it), hands it to surfcast, and gets
//! frames rendered straight into a texture it owns — no readback, as a viewer would show it.
//! Here the texture is read back once at the end only to write a PNG.
//!
//! `cargo run -p surfcast-examples --example render_into_texture -- texture.png`

use surfcast::{Context, Renderer, TEXTURE_WIDTH_ALIGNMENT, gallery, wgpu};

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "texture.png".into());
    // The application's own instance, adapter, device and queue.
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))?;
    let (device, queue) =
        pollster::block_on(adapter.request_device(&Context::device_descriptor(&adapter)))?;

    // The texture the application samples or presents; surfcast writes it.
    let (width, height) = (2 * TEXTURE_WIDTH_ALIGNMENT, 96);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("application texture"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });

    let renderer = Renderer::with_device(device.clone(), queue.clone())?;
    let scene = gallery::scene("kummer_quartic")?.with_size(width, height)?;
    let shown = renderer.render_to_texture(&scene, &texture)?;
    println!(
        "rendered {} into the application's {width}x{height} texture on {}; {} root-finder \
         iterations per searched ray",
        scene.origin,
        renderer.describe(),
        format_args!("{:.2}", shown.stats.mean())
    );
    for t in &shown.timings {
        println!("  {:<20} {:.2} ms", t.stage, t.seconds * 1e3);
    }

    // Only for this example: copy the texture back and save it.
    let row_bytes = width * 4;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row_bytes * height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row_bytes),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    readback.map_async(wgpu::MapMode::Read, .., |r| r.expect("map"));
    device.poll(wgpu::PollType::wait_indefinitely())?;
    let rgba = readback.get_mapped_range(..)?.to_vec();
    let mut frame = surfcast::Frame::new(width, height, [0; 4]);
    frame.rgba = rgba;
    frame.write_png(out.as_ref())?;
    println!("wrote {out}");
    Ok(())
}

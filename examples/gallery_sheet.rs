//! Renders every gallery scene small and tiles them into one contact sheet (the README's
//! pictures): the surfaces, or with `--effects` the effect examples.
//!
//! `cargo run --release -p surfcast-examples --example gallery_sheet -- docs/gallery.png`
//! `cargo run --release -p surfcast-examples --example gallery_sheet -- --effects docs/effects.png`

use surfcast_core::{Frame, gallery, render_cpu};

const TILE: u32 = 160;
const COLUMNS: u32 = 6;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let effects = args.iter().any(|a| a == "--effects");
    let out = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .cloned()
        .unwrap_or_else(|| "gallery.png".into());
    let names: Vec<&str> = if effects {
        gallery::effect_names().collect()
    } else {
        gallery::names().collect()
    };
    let columns = COLUMNS.min(names.len() as u32);
    let rows = (names.len() as u32).div_ceil(columns);
    let mut sheet = Frame::new(TILE * columns, TILE * rows, [255, 255, 255, 255]);
    for (n, name) in names.iter().enumerate() {
        let mut d = gallery::description(name)?;
        d.image.width = Some(TILE);
        d.image.height = Some(TILE);
        let scene = surfcast_core::Scene::new(d, name)?;
        let tile = render_cpu(&scene)?;
        let (x0, y0) = ((n as u32 % columns) * TILE, (n as u32 / columns) * TILE);
        for r in 0..TILE {
            for c in 0..TILE {
                let src = 4 * tile.index(c, r);
                let dst = 4 * sheet.index(x0 + c, y0 + r);
                sheet.rgba[dst..dst + 4].copy_from_slice(&tile.rgba[src..src + 4]);
            }
        }
    }
    sheet.write_png(out.as_ref())?;
    println!("wrote {out}: {} scenes", names.len());
    Ok(())
}

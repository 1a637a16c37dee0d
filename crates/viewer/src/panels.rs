//! The panels: gallery, equation and parameters, render settings, clipping, materials,
//! lights, effects, files, the stats strip and the help window. Each edits the scene
//! description; an edit that changes it rebuilds the scene.

use std::ops::RangeInclusive;

use eframe::egui;
use surfcast_core::RootFinder;
use surfcast_core::frame::ViewMode;
use surfcast_core::scene::{ClipKind, GpuPrecision};
use surfcast_core::shade::{Light, LightSpace, Material};

use crate::app::ViewerApp;
use crate::thumbnails::{THUMBNAIL_SIDE, Thumbnail, gallery_names};

const ERROR_RED: egui::Color32 = egui::Color32::from_rgb(220, 60, 60);

/// The shortcuts, as the help window lists them.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("drag", "orbit"),
    ("right or middle drag", "pan"),
    (
        "wheel",
        "zoom (camera distance, or the clip radius if chosen)",
    ),
    ("R", "reset the view"),
    ("Tab", "hide or show the panels"),
    ("Ctrl+S", "save the scene to the file path"),
    ("Ctrl+E", "export PNG (or EXR) at the export size"),
    ("F1", "this help"),
];

impl ViewerApp {
    pub(crate) fn controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("surfcast");
        // Each section edits the description and says whether it changed it (the gallery
        // and the file panel replace the scene themselves).
        type Section = fn(&mut ViewerApp, &mut egui::Ui) -> bool;
        let sections: [(&str, Section); 8] = [
            ("Gallery", |app, ui| {
                app.gallery(ui);
                false
            }),
            ("Surface", ViewerApp::surface),
            ("Render", ViewerApp::settings),
            ("Clipping", ViewerApp::clipping),
            ("Effects", ViewerApp::effects),
            ("Materials", ViewerApp::materials),
            ("Lights", ViewerApp::lights),
            ("Files", |app, ui| {
                app.files(ui);
                false
            }),
        ];
        let mut changed = false;
        for (title, section) in sections {
            egui::CollapsingHeader::new(title)
                .default_open(true)
                .show(ui, |ui| changed |= section(self, ui));
        }
        ui.separator();
        if ui.button("Reset view (R)").clicked() {
            self.reset_view();
        }
        if changed {
            self.rebuild();
        }
    }

    /// Thumbnails with a line about each surface; a click opens it.
    fn gallery(&mut self, ui: &mut egui::Ui) {
        if let Ok(gpu) = &mut self.gpu {
            self.thumbnails.request(gpu);
        }
        let current = self.description.surface.name.clone().unwrap_or_default();
        let mut chosen = None;
        egui::ScrollArea::vertical()
            .id_salt("gallery")
            .max_height(280.0)
            .show(ui, |ui| {
                for name in gallery_names() {
                    let note = surfcast_core::gallery::description(name)
                        .ok()
                        .and_then(|d| d.surface.note)
                        .unwrap_or_default();
                    ui.horizontal(|ui| {
                        let side = THUMBNAIL_SIDE as f32;
                        let picture = match self.thumbnails.get(name) {
                            Some(Thumbnail::Ready { id, .. }) => Some(
                                ui.add(
                                    egui::Image::new(egui::load::SizedTexture::new(
                                        *id,
                                        egui::vec2(side, side),
                                    ))
                                    .sense(egui::Sense::click()),
                                ),
                            ),
                            Some(Thumbnail::Failed(e)) => {
                                ui.add_sized([side, side], egui::Label::new("×"))
                                    .on_hover_text(e.as_str());
                                None
                            }
                            // A static placeholder: a spinner would repaint every frame.
                            _ => {
                                ui.add_sized([side, side], egui::Label::new("…"));
                                None
                            }
                        };
                        ui.vertical(|ui| {
                            let title = ui.selectable_label(current == name, name);
                            let degree = self
                                .thumbnails
                                .degree(name)
                                .map(|d| format!("degree {d} · "))
                                .unwrap_or_default();
                            ui.add(
                                egui::Label::new(
                                    egui::RichText::new(format!("{degree}{note}")).small(),
                                )
                                .wrap(),
                            );
                            if title.clicked() || picture.is_some_and(|p| p.clicked()) {
                                chosen = Some(name);
                            }
                        });
                    });
                }
            });
        if let Some(name) = chosen {
            self.open_gallery(name);
        }
    }

    /// The equation editor and a slider (range, play) for every free parameter.
    fn surface(&mut self, ui: &mut egui::Ui) -> bool {
        let label = ui.label("Equation");
        let edit = ui.add(
            egui::TextEdit::multiline(&mut self.equation)
                .desired_rows(2)
                .desired_width(f32::INFINITY),
        );
        let edit = edit.labelled_by(label.id);
        if edit.changed() {
            self.rebuild();
        }
        if let Some(e) = &self.error {
            ui.colored_label(ERROR_RED, e);
        }
        let mut changed = false;
        let names: Vec<String> = self.sliders.keys().cloned().collect();
        for name in names {
            let (Some(value), Some(slider)) = (
                self.description.surface.parameters.get_mut(&name),
                self.sliders.get_mut(&name),
            ) else {
                continue;
            };
            changed |= ui
                .add(egui::Slider::new(value, slider.min..=slider.max).text(name.as_str()))
                .changed();
            ui.horizontal(|ui| {
                ui.label("range");
                ui.add(egui::DragValue::new(&mut slider.min).speed(0.1))
                    .on_hover_text(format!("lowest {name}"));
                ui.add(egui::DragValue::new(&mut slider.max).speed(0.1))
                    .on_hover_text(format!("highest {name}"));
                if slider.max <= slider.min {
                    slider.max = slider.min + 1.0;
                }
                ui.toggle_value(&mut slider.playing, format!("animate {name}"));
            });
        }
        changed
    }

    fn settings(&mut self, ui: &mut egui::Ui) -> bool {
        let has_f64 = self.gpu.as_ref().is_ok_and(|g| g.has_f64());
        let cpu_frames = self.cpu_frames();
        let r = &mut self.description.render;
        let mut changed = false;
        // Unnamed (the default), each renderer takes its fastest exact search (the GPU
        // kernels `RendererOptions::default_finder`); a named finder runs as named.
        const DEFAULT: &str = "default (the fastest exact)";
        let mut finder = r.root_finder;
        egui::ComboBox::from_label("Root finder")
            .selected_text(finder.map_or(DEFAULT, |f| f.name()))
            .show_ui(ui, |ui| {
                changed |= ui.selectable_value(&mut finder, None, DEFAULT).changed();
                for f in RootFinder::ALL {
                    changed |= ui
                        .selectable_value(&mut finder, Some(f), f.name())
                        .changed();
                }
            });
        r.root_finder = finder;
        let mut exponent = -(r.tolerance.unwrap_or(1e-9).log10()) as f32;
        if ui
            .add(egui::Slider::new(&mut exponent, 2.0..=12.0).text("tolerance 10^-x"))
            .changed()
        {
            r.tolerance = Some(10f64.powf(-f64::from(exponent)));
            changed = true;
        }
        let mut cap = r.max_iterations.unwrap_or(200);
        if ui
            .add(egui::Slider::new(&mut cap, 1..=1000).text("iteration cap"))
            .changed()
        {
            r.max_iterations = Some(cap);
            changed = true;
        }
        if finder == Some(RootFinder::SignMarching) {
            let mut steps = r.marching_steps.unwrap_or(64);
            if ui
                .add(egui::Slider::new(&mut steps, 4..=1024).text("marching steps"))
                .changed()
            {
                r.marching_steps = Some(steps);
                changed = true;
            }
        }
        let mut precision = r.gpu_precision.unwrap_or_default();
        let name = |p: GpuPrecision| match p {
            GpuPrecision::F32 => "f32",
            GpuPrecision::F64Polish => "f32 + f64 polish",
        };
        // The choice is the GPU kernels'; the CPU fast path picks f32 or f64 per view and
        // polishes every hit in f64.
        ui.add_enabled_ui(has_f64 && !cpu_frames, |ui| {
            egui::ComboBox::from_label("Precision")
                .selected_text(name(precision))
                .show_ui(ui, |ui| {
                    for p in [GpuPrecision::F32, GpuPrecision::F64Polish] {
                        changed |= ui.selectable_value(&mut precision, p, name(p)).changed();
                    }
                })
                .response
                .on_disabled_hover_text(if cpu_frames {
                    "frames on the CPU fast path: f32 or f64 search by the view, every hit polished in f64"
                } else {
                    "the device has no SHADER_F64: roots are f32"
                });
        });
        r.gpu_precision = Some(precision);
        let mut mode = self.description.image.mode.unwrap_or_default();
        let mut error_view = self.error_view.on;
        egui::ComboBox::from_label("View")
            .selected_text(if error_view {
                "error vs f64 reference"
            } else {
                mode.name()
            })
            .show_ui(ui, |ui| {
                for m in ViewMode::ALL {
                    if ui
                        .selectable_label(!error_view && mode == m, m.name())
                        .clicked()
                    {
                        mode = m;
                        error_view = false;
                        changed = true;
                    }
                }
                if ui
                    .selectable_label(error_view, "error vs f64 reference")
                    .clicked()
                {
                    error_view = true;
                }
            });
        self.description.image.mode = Some(mode);
        self.error_view.on = error_view;
        if error_view {
            self.error_legend(ui);
        }
        ui.checkbox(&mut self.wheel_zooms_clip, "Wheel zooms the clip radius");
        ui.add(egui::Slider::new(&mut self.resolution_scale, 0.25..=1.0).text("resolution"));
        changed
    }

    /// What the error view shows, and its numbers.
    fn error_legend(&self, ui: &mut egui::Ui) {
        ui.small(
            "|ΔZ| / (far − near) against the f64 reference (tolerance 1e-14): dark 1e-8 … white \
             1e-2; magenta: the hit masks differ.",
        );
        if let Some(m) = &self.error_view.message {
            ui.small(m.as_str());
        } else if let Some(s) = &self.error_view.stats {
            ui.small(format!(
                "mask {:.3}% · depth p50 {:.1e} p99 {:.1e} max {:.1e}",
                s.mask_percent, s.depth_p50, s.depth_p99, s.depth_max
            ));
        }
    }

    fn clipping(&mut self, ui: &mut egui::Ui) -> bool {
        let c = &mut self.description.clip;
        let mut changed = false;
        let mut kind = c.kind.unwrap_or_default();
        let name = |k: ClipKind| match k {
            ClipKind::Sphere => "sphere",
            ClipKind::Box => "box",
            ClipKind::None => "none",
        };
        let before = kind;
        egui::ComboBox::from_label("Clip")
            .selected_text(name(kind))
            .show_ui(ui, |ui| {
                for k in [ClipKind::Sphere, ClipKind::Box, ClipKind::None] {
                    ui.selectable_value(&mut kind, k, name(k));
                }
            });
        if kind != before {
            changed = true;
            let center = c.center.unwrap_or([0.0; 3]);
            let radius = c.radius.unwrap_or(2.0);
            match kind {
                ClipKind::Box => {
                    // The cube the sphere was inscribed in.
                    c.min = Some(center.map(|x| x - radius));
                    c.max = Some(center.map(|x| x + radius));
                    c.center = None;
                    c.radius = None;
                }
                _ if before == ClipKind::Box => {
                    let (min, max) = (c.min.unwrap_or([-1.0; 3]), c.max.unwrap_or([1.0; 3]));
                    c.center = Some(std::array::from_fn(|i| 0.5 * (min[i] + max[i])));
                    c.radius = Some((0..3).map(|i| 0.5 * (max[i] - min[i])).fold(0.0, f64::max));
                    c.min = None;
                    c.max = None;
                }
                _ => {}
            }
            c.kind = Some(kind);
        }
        match kind {
            ClipKind::Box => {
                for (label, corner) in [("min", &mut c.min), ("max", &mut c.max)] {
                    changed |= vector(ui, label, corner, [0.0; 3]);
                }
            }
            ClipKind::Sphere | ClipKind::None => {
                let mut radius = c.radius.unwrap_or(2.0);
                let label = if kind == ClipKind::Sphere {
                    "clip radius"
                } else {
                    "bounding radius"
                };
                if ui
                    .add(
                        egui::Slider::new(&mut radius, 0.1..=20.0)
                            .logarithmic(true)
                            .text(label),
                    )
                    .changed()
                {
                    c.radius = Some(radius);
                    changed = true;
                }
            }
        }
        changed
    }

    fn effects(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        let d = &mut self.description;
        // On when any light casts shadows; a click turns them on or off for every light.
        let mut shadows = d.lights.iter().any(|l| l.shadows);
        if ui.checkbox(&mut shadows, "Shadows").changed() {
            if d.lights.is_empty() {
                d.lights = Light::defaults();
            }
            for l in &mut d.lights {
                l.shadows = shadows;
            }
            changed = true;
        }
        let defaults = surfcast_core::effects::Effects::default();
        let e = &mut d.effects;
        // Each effect: its toggle, and while on, the slider of its setting.
        type Setting<'a> = (&'a mut Option<f64>, f64, RangeInclusive<f64>, &'a str);
        let effects: [(&str, &mut Option<bool>, Setting); 3] = [
            (
                "Singular points",
                &mut e.singularities,
                (
                    &mut e.singular_epsilon,
                    defaults.singular_epsilon,
                    1e-6..=1e-1,
                    "singular ε",
                ),
            ),
            (
                "Antialiasing",
                &mut e.antialias,
                (
                    &mut e.crease_cos,
                    defaults.crease_cos,
                    -1.0..=1.0,
                    "crease cos",
                ),
            ),
            (
                "Fog",
                &mut e.fog,
                (
                    &mut e.fog_density,
                    defaults.fog_density,
                    0.0..=3.0,
                    "fog density",
                ),
            ),
        ];
        for (label, flag, (setting, default, range, text)) in effects {
            if toggle(ui, label, flag, &mut changed) {
                changed |= optional_slider(ui, setting, default, range, text);
            }
        }
        if toggle(ui, "Transparency", &mut e.transparency, &mut changed) {
            changed |= optional_slider(ui, &mut e.layers, defaults.layers, 1..=32, "layers");
            ui.small("Each side's alpha (Materials) sets how much it lets through.");
        }
        changed
    }

    fn materials(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        let m = &mut self.description.materials;
        for (label, side, default) in [
            ("Front", &mut m.front, Material::DEFAULT_FRONT),
            ("Back", &mut m.back, Material::DEFAULT_BACK),
        ] {
            let patch = side.get_or_insert_default();
            ui.horizontal(|ui| {
                ui.label(label);
                // Scene colours are sRGB in [0, 1], as egui's sRGB picker shows them.
                let mut srgb = to_srgb8(patch.color.unwrap_or(default.color));
                if ui.color_edit_button_srgb(&mut srgb).changed() {
                    patch.color = Some(from_srgb8(srgb));
                    changed = true;
                }
                let mut alpha = patch.alpha.unwrap_or(default.alpha);
                if ui
                    .add(egui::Slider::new(&mut alpha, 0.0..=1.0).text("alpha"))
                    .changed()
                {
                    patch.alpha = Some(alpha);
                    changed = true;
                }
            });
            egui::CollapsingHeader::new(format!("{label} shading"))
                .default_open(false)
                .show(ui, |ui| {
                    for (name, slot, value, range) in [
                        ("ambient", &mut patch.ambient, default.ambient, 0.0..=1.0),
                        ("diffuse", &mut patch.diffuse, default.diffuse, 0.0..=1.0),
                        ("specular", &mut patch.specular, default.specular, 0.0..=1.0),
                        (
                            "shininess",
                            &mut patch.shininess,
                            default.shininess,
                            1.0..=200.0,
                        ),
                    ] {
                        changed |= optional_slider(ui, slot, value, range, name);
                    }
                });
        }
        changed
    }

    /// Each light: directional or point, where, colour, intensity, space, shadows.
    fn lights(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        let lights = &mut self.description.lights;
        if lights.is_empty() {
            ui.small("The default lights (two directional, camera space).");
            if ui.button("Edit the lights").clicked() {
                *lights = Light::defaults();
                changed = true;
            }
            return changed;
        }
        let mut remove = None;
        for (i, light) in lights.iter_mut().enumerate() {
            ui.push_id(i, |ui| {
                ui.horizontal(|ui| {
                    ui.strong(format!("Light {}", i + 1));
                    let mut point = light.position.is_some();
                    let before = point;
                    ui.selectable_value(&mut point, false, "directional");
                    ui.selectable_value(&mut point, true, "point");
                    if point != before {
                        // Keep the light on the same side of the surface.
                        let v = light
                            .direction
                            .or(light.position)
                            .unwrap_or([0.0, 0.0, 1.0]);
                        let (direction, position) = if point {
                            (None, Some(v.map(|x| 3.0 * x)))
                        } else {
                            (Some(v), None)
                        };
                        light.direction = direction;
                        light.position = position;
                        changed = true;
                    }
                    if ui.small_button("remove").clicked() {
                        remove = Some(i);
                    }
                });
                let is_point = light.position.is_some();
                let slot = if is_point {
                    &mut light.position
                } else {
                    &mut light.direction
                };
                let label = if is_point { "position" } else { "towards" };
                changed |= vector(ui, label, slot, [0.0, 0.0, 1.0]);
                ui.horizontal(|ui| {
                    let mut srgb = to_srgb8(light.color);
                    if ui.color_edit_button_srgb(&mut srgb).changed() {
                        light.color = from_srgb8(srgb);
                        changed = true;
                    }
                    changed |= ui
                        .add(egui::Slider::new(&mut light.intensity, 0.0..=3.0).text("intensity"))
                        .changed();
                });
                ui.horizontal(|ui| {
                    changed |= ui
                        .selectable_value(&mut light.space, LightSpace::Camera, "camera space")
                        .changed();
                    changed |= ui
                        .selectable_value(&mut light.space, LightSpace::World, "world space")
                        .changed();
                    changed |= ui.checkbox(&mut light.shadows, "casts shadows").changed();
                });
            });
        }
        if let Some(i) = remove {
            lights.remove(i);
            changed = true;
        }
        if lights.len() < surfcast_core::scene::MAX_LIGHTS && ui.button("Add a light").clicked() {
            lights.push(Light::directional([0.0, 1.0, 0.5], 0.5));
            changed = true;
        }
        changed
    }

    fn files(&mut self, ui: &mut egui::Ui) {
        let label = ui.label("File path");
        ui.text_edit_singleline(&mut self.path)
            .labelled_by(label.id);
        ui.horizontal(|ui| {
            if ui.button("Open").clicked() {
                let path = std::path::PathBuf::from(&self.path);
                self.status = Some(match self.open_scene(&path) {
                    Ok(()) => format!("opened {}", path.display()),
                    Err(e) => e,
                });
            }
            if ui.button("Save (Ctrl+S)").clicked() {
                self.save_to_path();
            }
        });
        ui.horizontal_wrapped(|ui| {
            let w = ui.label("Export width");
            ui.add(egui::DragValue::new(&mut self.export_size[0]).range(2..=16384))
                .labelled_by(w.id);
            let h = ui.label("height");
            ui.add(egui::DragValue::new(&mut self.export_size[1]).range(2..=16384))
                .labelled_by(h.id);
            if ui.button("Export (Ctrl+E)").clicked() {
                self.export_to_path();
            }
        });
        ui.small("Export writes PNG, or EXR for a path ending in .exr.");
        if let Some(s) = &self.status {
            ui.small(s.as_str());
        }
    }

    /// Adapter, degree, frame time and rate, iterations, and each pass's milliseconds.
    pub(crate) fn stats(&mut self, ui: &mut egui::Ui) {
        if let Some(e) = &self.gpu_error {
            let mut dismissed = false;
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(ERROR_RED, e);
                dismissed = ui.small_button("dismiss").clicked();
            });
            if dismissed {
                self.gpu_error = None;
            }
        }
        ui.horizontal_wrapped(|ui| {
            match &self.gpu {
                Ok(gpu) => ui.label(format!("GPU: {}", gpu.adapter)),
                Err(e) => ui.colored_label(ERROR_RED, e),
            };
            if let Some(s) = &self.scene {
                ui.label(format!("degree {}", s.degree()));
            }
            let Some(f) = &self.shown else { return };
            let fps = self.frames_per_second();
            ui.label(format!(
                "{}×{} · frame {:.1} ms{}",
                f.size[0],
                f.size[1],
                f.seconds * 1e3,
                if fps > 0 {
                    format!(" · {fps} fps")
                } else {
                    String::new()
                }
            ));
            ui.label(format!(
                "iterations mean {:.1} max {} over {} rays",
                f.stats.mean(),
                f.stats.max_iterations,
                f.stats.rays_searched
            ));
            if let Some(r) = &f.remedy {
                ui.label(r.as_str());
            }
        });
        if let Some(f) = &self.shown {
            let passes: Vec<String> = f
                .timings
                .iter()
                .map(|(stage, ms)| format!("{stage} {ms:.1}"))
                .collect();
            ui.small(format!("ms: {}", passes.join(", ")));
        }
    }

    pub(crate) fn help_window(&mut self, ctx: &egui::Context) {
        let mut show_help = self.show_help;
        egui::Window::new("Shortcuts")
            .open(&mut show_help)
            .show(ctx, |ui| {
                for (keys, what) in SHORTCUTS {
                    ui.label(format!("{keys}: {what}"));
                }
            });
        self.show_help = show_help;
    }
}

/// x, y and z of a scene vector that may be unset (then it shows `default`, and is set once
/// shown); whether one was dragged.
fn vector(ui: &mut egui::Ui, label: &str, slot: &mut Option<[f64; 3]>, default: [f64; 3]) -> bool {
    let mut v = slot.unwrap_or(default);
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(label);
        for (axis, x) in ["x", "y", "z"].iter().zip(&mut v) {
            changed |= ui
                .add(
                    egui::DragValue::new(x)
                        .speed(0.02)
                        .prefix(format!("{axis} ")),
                )
                .changed();
        }
    });
    *slot = Some(v);
    changed
}

/// A checkbox for a scene flag that may be unset (off); whether it is on.
fn toggle(ui: &mut egui::Ui, label: &str, slot: &mut Option<bool>, changed: &mut bool) -> bool {
    let mut on = slot.unwrap_or(false);
    if ui.checkbox(&mut on, label).changed() {
        *slot = Some(on);
        *changed = true;
    }
    on
}

/// A slider for a scene value that may be unset (then it shows `default`); whether it moved.
/// Ranges spanning more than two decades are logarithmic.
fn optional_slider<T: egui::emath::Numeric>(
    ui: &mut egui::Ui,
    slot: &mut Option<T>,
    default: T,
    range: RangeInclusive<T>,
    text: &str,
) -> bool {
    let (lo, hi) = (range.start().to_f64(), range.end().to_f64());
    let logarithmic = lo > 0.0 && hi / lo > 100.0;
    let mut v = slot.unwrap_or(default);
    let moved = ui
        .add(
            egui::Slider::new(&mut v, range)
                .logarithmic(logarithmic)
                .text(text),
        )
        .changed();
    if moved {
        *slot = Some(v);
    }
    moved
}

fn to_srgb8(c: [f64; 3]) -> [u8; 3] {
    c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn from_srgb8(c: [u8; 3]) -> [f64; 3] {
    c.map(|x| f64::from(x) / 255.0)
}

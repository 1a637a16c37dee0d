//! Gallery thumbnails: each gallery scene rendered once, small, by the worker (behind the
//! view), when the gallery is first shown.

use std::collections::BTreeMap;

use eframe::egui;
use surfcast_core::gallery;
use surfcast_core::scene::Scene;

use crate::gpu::Gpu;
use crate::worker::{Job, JobKind, Rendered};

/// Thumbnail side in pixels (a multiple of the texture-width alignment, 64).
pub const THUMBNAIL_SIDE: u32 = 64;

pub enum Thumbnail {
    Pending,
    Ready {
        _texture: wgpu::Texture,
        id: egui::TextureId,
    },
    Failed(String),
}

#[derive(Default)]
pub struct Thumbnails {
    entries: BTreeMap<&'static str, Thumbnail>,
    /// The degree of each gallery scene, for the line under its name.
    degrees: BTreeMap<&'static str, u32>,
}

/// Every gallery scene: the surfaces, then the effect examples.
pub fn gallery_names() -> impl Iterator<Item = &'static str> {
    gallery::names().chain(gallery::effect_names())
}

/// The gallery scene `name` at thumbnail size.
fn thumbnail_scene(name: &str) -> Result<Scene, String> {
    gallery::scene(name)
        .and_then(|s| s.with_size(THUMBNAIL_SIDE, THUMBNAIL_SIDE))
        .map_err(|e| e.to_string())
}

impl Thumbnails {
    /// Sends a job for every thumbnail not yet rendered or on its way (once, unless a GPU
    /// restart dropped them).
    pub fn request(&mut self, gpu: &mut Gpu) {
        for name in gallery_names() {
            if self.entries.contains_key(name) {
                continue;
            }
            match thumbnail_scene(name) {
                Ok(scene) => {
                    self.degrees.insert(name, scene.degree());
                    let texture = gpu.texture([THUMBNAIL_SIDE; 2], "gallery thumbnail");
                    gpu.worker.send(Job {
                        kind: JobKind::Thumbnail(name),
                        scene,
                        texture,
                    });
                    self.entries.insert(name, Thumbnail::Pending);
                }
                Err(e) => {
                    self.entries.insert(name, Thumbnail::Failed(e));
                }
            }
        }
    }

    pub fn finish(
        &mut self,
        gpu: &Gpu,
        name: &'static str,
        texture: wgpu::Texture,
        result: Result<Rendered, String>,
    ) {
        let entry = match result {
            Ok(_) => Thumbnail::Ready {
                id: gpu.point(None, &texture),
                _texture: texture,
            },
            Err(e) => Thumbnail::Failed(e),
        };
        self.entries.insert(name, entry);
    }

    /// The thumbnails still on their way.
    pub fn pending(&self) -> Vec<&'static str> {
        self.entries
            .iter()
            .filter(|(_, t)| matches!(t, Thumbnail::Pending))
            .map(|(n, _)| *n)
            .collect()
    }

    /// Forgets the pending ones (their worker is gone), so that they are requested again.
    pub fn forget_pending(&mut self) {
        self.entries.retain(|_, t| !matches!(t, Thumbnail::Pending));
    }

    pub fn ready(&self) -> usize {
        self.entries
            .values()
            .filter(|t| matches!(t, Thumbnail::Ready { .. }))
            .count()
    }

    pub fn get(&self, name: &str) -> Option<&Thumbnail> {
        self.entries.get(name)
    }

    pub fn degree(&self, name: &str) -> Option<u32> {
        self.degrees.get(name).copied()
    }
}

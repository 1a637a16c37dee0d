//! OpenEXR: a frame's AOVs as f32 channels.

use std::path::Path;

use super::{OutputError, StagedFile};
use crate::frame::{Frame, PixelFlags};

impl Frame {
    /// Writes the AOVs as f32 channels of an EXR: `Z`, `N.x`, `N.y`, `N.z`, `iterations`, and
    /// 0/1 flag channels `hit`, `back`, `singular`, `edge`. Completely or not at all.
    pub fn write_exr(&self, path: &Path) -> Result<(), OutputError> {
        let mut staged = StagedFile::create(path)?;
        self.write_exr_to(&mut staged)?;
        staged.commit()
    }

    /// [`Frame::write_exr`] into a staged output, committed by the caller. An error for a
    /// frame rendered without its depth, normals or iterations ([`crate::FrameBuffers`]).
    pub fn write_exr_to(&self, staged: &mut StagedFile) -> Result<(), OutputError> {
        use exr::prelude::*;
        let n = self.pixel_count();
        if self.depth.len() != n || self.normal.len() != n || self.iterations.len() != n {
            return Err(OutputError::Encode {
                path: staged.target.clone(),
                message: "the frame was rendered without its depth, normals or iteration \
                          counts (FrameBuffers), which the EXR holds"
                    .to_string(),
            });
        }
        let size = (self.width as usize, self.height as usize);
        let flag = |bit: u8| -> Vec<f32> {
            self.flags
                .iter()
                .map(|f| if f.has(bit) { 1.0 } else { 0.0 })
                .collect()
        };
        let normal = |c: usize| -> Vec<f32> { self.normal.iter().map(|n| n[c]).collect() };
        let channel = |name: &str, data: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(data));
        let channels = AnyChannels::sort(SmallVec::from_vec(vec![
            channel("Z", self.depth.clone()),
            channel("N.x", normal(0)),
            channel("N.y", normal(1)),
            channel("N.z", normal(2)),
            channel(
                "iterations",
                self.iterations.iter().map(|&i| i as f32).collect(),
            ),
            channel("hit", flag(PixelFlags::HIT)),
            channel("back", flag(PixelFlags::BACK)),
            channel("singular", flag(PixelFlags::SINGULAR)),
            channel("edge", flag(PixelFlags::EDGE)),
        ]));
        let layer = Layer::new(
            size,
            LayerAttributes::named("surfcast"),
            Encoding::SMALL_LOSSLESS,
            channels,
        );
        let image = Image::from_layer(layer);
        staged.write(|file| image.write().to_buffered(file).map_err(|e| e.to_string()))
    }
}

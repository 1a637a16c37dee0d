//! Scene values given from outside a scene file, the command line's flags, laid over a scene
//! key by key.

use serde::{Serialize, de::DeserializeOwned};

use super::{
    CameraSection, ClipKind, ClipSection, ImageSection, RenderSection, SceneDescription, SceneError,
};
use crate::effects::EffectsSection;

/// Values that replace a scene's: every key set here replaces the scene's value, every key
/// left unset keeps it.
///
/// With the `cli` feature this is also the `surfcast` command's scene flags
/// (`#[command(flatten)]`): one flag per key of these sections, named after it, with its doc
/// comment as help and its section as help heading. A key added to a section is a flag and
/// an override without another edit.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct SceneOverrides {
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Camera"))]
    pub camera: CameraSection,
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Clip region"))]
    pub clip: ClipSection,
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Image"))]
    pub image: ImageSection,
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Root finding"))]
    pub render: RenderSection,
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Effects"))]
    pub effects: EffectsSection,
}

impl SceneOverrides {
    /// Lays these values over `scene`.
    ///
    /// Choosing a clip shape (the kind, or a box corner, which implies a box) drops the
    /// scene's keys of the other shape: a sphere scene given box corners keeps no radius to
    /// be refused for.
    pub fn apply(&self, scene: &mut SceneDescription) -> Result<(), SceneError> {
        let implied_box =
            (self.clip.min.is_some() || self.clip.max.is_some()).then_some(ClipKind::Box);
        if let Some(kind) = self.clip.kind.or(implied_box) {
            let clip = &mut scene.clip;
            clip.kind = Some(kind);
            if kind == ClipKind::Box {
                (clip.center, clip.radius) = (None, None);
            } else {
                (clip.min, clip.max) = (None, None);
            }
        }
        overlay(&mut scene.camera, &self.camera)?;
        overlay(&mut scene.clip, &self.clip)?;
        overlay(&mut scene.image, &self.image)?;
        overlay(&mut scene.render, &self.render)?;
        overlay(&mut scene.effects, &self.effects)
    }
}

/// Replaces each key of the section `base` that `patch` sets. Both go through TOML tables, in
/// which an unset `Option` writes no key, so this covers every key a section has or gains
/// without naming one. The sections' values are scalars and arrays, so replacing the
/// top-level keys is the whole merge.
fn overlay<T: Serialize + DeserializeOwned>(base: &mut T, patch: &T) -> Result<(), SceneError> {
    let invalid = |message: String| SceneError::Invalid {
        origin: "overrides".into(),
        message,
    };
    let mut table = toml::Table::try_from(&*base).map_err(|e| invalid(e.to_string()))?;
    table.extend(toml::Table::try_from(patch).map_err(|e| invalid(e.to_string()))?);
    *base = table.try_into().map_err(|e| invalid(e.to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(toml: &str) -> SceneDescription {
        SceneDescription::from_toml(toml, "test").expect("scene")
    }

    #[test]
    fn set_keys_replace_and_unset_keys_stay() {
        let mut d = scene(
            "[surface]\nequation = \"x\"\n[camera]\neye = [0, 0, 5]\nfov_y_deg = 30\n\
             [render]\ntolerance = 1e-7\nmax_iterations = 50\n[effects]\nfog = true\n",
        );
        let mut o = SceneOverrides::default();
        o.camera.fov_y_deg = Some(45.0);
        o.render.max_iterations = Some(9);
        o.effects.fog = Some(false);
        o.effects.layers = Some(3);
        o.apply(&mut d).expect("apply");
        assert_eq!(d.camera.eye, Some([0.0, 0.0, 5.0]));
        assert_eq!(d.camera.fov_y_deg, Some(45.0));
        assert_eq!(d.render.tolerance, Some(1e-7));
        assert_eq!(d.render.max_iterations, Some(9));
        assert_eq!(d.effects.fog, Some(false));
        assert_eq!(d.effects.layers, Some(3));
        // Nothing set: nothing changes.
        let before = d.clone();
        SceneOverrides::default().apply(&mut d).expect("apply");
        assert_eq!(d, before);
    }

    #[test]
    fn a_clip_shape_drops_the_other_shapes_keys() {
        let sphere = "[surface]\nequation = \"x\"\n[clip]\nradius = 3\ncenter = [1, 0, 0]\n";
        let mut d = scene(sphere);
        let mut o = SceneOverrides::default();
        o.clip.min = Some([-1.0; 3]);
        o.clip.max = Some([1.0; 3]);
        o.apply(&mut d).expect("apply");
        assert_eq!(d.clip.kind, Some(ClipKind::Box));
        assert_eq!((d.clip.center, d.clip.radius), (None, None));
        assert_eq!(d.clip.max, Some([1.0; 3]));
        let mut o = SceneOverrides::default();
        o.clip.kind = Some(ClipKind::Sphere);
        o.apply(&mut d).expect("apply");
        assert_eq!((d.clip.min, d.clip.max), (None, None));
    }
}

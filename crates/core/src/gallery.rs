//! The built-in gallery of classic surfaces: scene files embedded in the library.
//!
//! The scene files live in `crates/core/gallery/`; equations and clip radii come from the
//! project's shared gallery (`shared/gallery.toml`).

use crate::scene::{Scene, SceneDescription, SceneError};

/// (name, scene file text) of every built-in scene, in gallery order.
pub const SCENES: &[(&str, &str)] = &[
    ("sphere", include_str!("../gallery/sphere.toml")),
    ("torus", include_str!("../gallery/torus.toml")),
    (
        "whitney_umbrella",
        include_str!("../gallery/whitney_umbrella.toml"),
    ),
    ("dingdong", include_str!("../gallery/dingdong.toml")),
    ("cayley_cubic", include_str!("../gallery/cayley_cubic.toml")),
    (
        "clebsch_cubic",
        include_str!("../gallery/clebsch_cubic.toml"),
    ),
    (
        "steiner_roman",
        include_str!("../gallery/steiner_roman.toml"),
    ),
    ("cyclide", include_str!("../gallery/cyclide.toml")),
    (
        "kummer_quartic",
        include_str!("../gallery/kummer_quartic.toml"),
    ),
    ("tangle_cube", include_str!("../gallery/tangle_cube.toml")),
    (
        "togliatti_quintic",
        include_str!("../gallery/togliatti_quintic.toml"),
    ),
    ("barth_sextic", include_str!("../gallery/barth_sextic.toml")),
    ("heart", include_str!("../gallery/heart.toml")),
    (
        "chmutov_octic",
        include_str!("../gallery/chmutov_octic.toml"),
    ),
    ("barth_decic", include_str!("../gallery/barth_decic.toml")),
    (
        "sarti_dodecic",
        include_str!("../gallery/sarti_dodecic.toml"),
    ),
    ("zitrus", include_str!("../gallery/zitrus.toml")),
];

/// Scenes that show one effect or scene feature each (in `crates/core/gallery/effects/`),
/// reachable by name like the surfaces but not part of the surface gallery that the accuracy
/// tests sweep.
pub const EFFECT_SCENES: &[(&str, &str)] = &[
    (
        "kummer_shadows",
        include_str!("../gallery/effects/kummer_shadows.toml"),
    ),
    (
        "clebsch_transparent",
        include_str!("../gallery/effects/clebsch_transparent.toml"),
    ),
    (
        "barth_box",
        include_str!("../gallery/effects/barth_box.toml"),
    ),
    (
        "dingdong_unclipped",
        include_str!("../gallery/effects/dingdong_unclipped.toml"),
    ),
    (
        "cayley_singularities",
        include_str!("../gallery/effects/cayley_singularities.toml"),
    ),
    (
        "torus_lights",
        include_str!("../gallery/effects/torus_lights.toml"),
    ),
];

/// The names of the built-in surfaces.
pub fn names() -> impl Iterator<Item = &'static str> {
    SCENES.iter().map(|(n, _)| *n)
}

/// The names of the effect examples.
pub fn effect_names() -> impl Iterator<Item = &'static str> {
    EFFECT_SCENES.iter().map(|(n, _)| *n)
}

/// The scene file text of a built-in scene or effect example.
pub fn source(name: &str) -> Option<&'static str> {
    SCENES
        .iter()
        .chain(EFFECT_SCENES)
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
}

/// The description of a built-in scene, to adjust before validating.
pub fn description(name: &str) -> Result<SceneDescription, SceneError> {
    let text = source(name).ok_or_else(|| SceneError::Invalid {
        origin: format!("gallery:{name}"),
        message: format!(
            "no such gallery scene (try one of: {})",
            names().chain(effect_names()).collect::<Vec<_>>().join(", ")
        ),
    })?;
    SceneDescription::from_toml(text, &format!("gallery:{name}"))
}

/// A validated built-in scene.
pub fn scene(name: &str) -> Result<Scene, SceneError> {
    Scene::new(description(name)?, &format!("gallery:{name}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_gallery_scene_validates_and_names_itself() {
        assert!(SCENES.len() >= 12);
        for name in names().chain(effect_names()) {
            let s = scene(name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(s.description.surface.name.as_deref(), Some(name));
            assert!(s.description.surface.title.is_some() && s.description.surface.note.is_some());
        }
        assert!(scene("nope").is_err());
    }
}

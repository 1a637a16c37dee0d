//! The bodies of surfcast's fuzz targets, one per input format: each takes arbitrary bytes,
//! runs them through the same path the CLI and the viewer take, and panics only when an
//! invariant breaks. The cargo-fuzz targets (`fuzz/fuzz_targets/`, libFuzzer on nightly) and
//! the stable, proptest-driven equivalent (`crates/core/tests/fuzz.rs`, run by `cargo test`)
//! both call these, with the same seed corpus (`fuzz/corpus/<target>/`).
//!
//! The invariants, beyond "no panic, no hang, no unbounded memory":
//! - a rejected input gets one non-empty line of error that points inside the input;
//! - an accepted equation has a degree in 1..=[`MAX_DEGREE`] and finite coefficients, and
//!   its printed form parses back to the same polynomial;
//! - an accepted scene writes TOML that reads back to the same scene (for every format: TOML,
//!   SURFER's `.jsurf`, the scene a PNG carries).

use std::collections::HashMap;

use crate::parse::parse_equation;
use crate::poly::MAX_DEGREE;
use crate::scene::{Scene, SceneDescription};

/// The names of the targets, as `fuzz/fuzz_targets/<name>.rs` and `fuzz/corpus/<name>/`.
pub const TARGETS: [&str; 4] = ["equation", "scene", "jsurf", "png_scene"];

/// Runs the target `name` on `data`; `false` for an unknown name.
pub fn run(name: &str, data: &[u8]) -> bool {
    match name {
        "equation" => equation(data),
        "scene" => scene(data),
        "jsurf" => jsurf(data),
        "png_scene" => png_scene(data),
        _ => return false,
    }
    true
}

/// Parameters the equation target knows, so that parameterised seeds parse.
fn parameters() -> HashMap<String, f64> {
    [("a", 0.5), ("b", -1.25), ("c", 2.0), ("t", 0.0)]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
}

fn assert_one_line(message: &str, input: &str) {
    assert!(
        !message.is_empty() && !message.contains('\n'),
        "error {message:?} for {input:?} is not one line"
    );
}

/// Equation text (lossy UTF-8): [`parse_equation`] with parameters a, b, c and t.
pub fn equation(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let params = parameters();
    match parse_equation(&text, &params) {
        Ok(p) => {
            assert!(
                (1..=MAX_DEGREE).contains(&p.degree()),
                "degree {} accepted for {text:?}",
                p.degree()
            );
            assert!(
                p.terms().iter().all(|t| t.coefficient.is_finite()),
                "non-finite coefficient accepted for {text:?}"
            );
            let printed = p.to_string();
            let again = parse_equation(&printed, &params)
                .unwrap_or_else(|e| panic!("{printed:?} (printed from {text:?}) fails: {e}"));
            assert_eq!(again, p, "{text:?} does not round-trip through {printed:?}");
        }
        Err(e) => {
            assert!(
                e.offset <= text.len(),
                "offset {} beyond {text:?}",
                e.offset
            );
            assert_one_line(&e.to_string(), &text);
        }
    }
}

/// Scene TOML (lossy UTF-8): [`SceneDescription::from_toml`], then [`Scene::new`] and the
/// view; an accepted scene must survive `to_toml` and back unchanged.
pub fn scene(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    check_description(SceneDescription::from_toml(&text, "fuzz"), &text);
}

/// A SURFER `.jsurf` file (lossy UTF-8): [`crate::jsurf::from_jsurf`], then as [`scene`].
pub fn jsurf(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    check_description(crate::jsurf::from_jsurf(&text, "fuzz"), &text);
}

/// PNG bytes: the scene they carry ([`SceneDescription::from_png_reader`]), then as
/// [`scene`].
pub fn png_scene(data: &[u8]) {
    let found = SceneDescription::from_png_reader(std::io::Cursor::new(data), "fuzz");
    check_description(found, &format!("{} PNG bytes", data.len()));
}

fn check_description(description: Result<SceneDescription, crate::scene::SceneError>, text: &str) {
    let description = match description {
        Ok(d) => d,
        Err(e) => return assert_one_line(&e.to_string(), text),
    };
    let scene = match Scene::new(description, "fuzz") {
        Ok(s) => s,
        Err(e) => return assert_one_line(&e.to_string(), text),
    };
    if let Err(e) = scene.frustum() {
        assert_one_line(&e.to_string(), text);
    }
    let written = scene.description.to_toml();
    let read = SceneDescription::from_toml(&written, "fuzz")
        .unwrap_or_else(|e| panic!("written scene does not parse: {e}\n{written}"));
    let again = Scene::new(read, "fuzz")
        .unwrap_or_else(|e| panic!("written scene is refused: {e}\n{written}"));
    assert_eq!(again, scene, "scene does not round-trip:\n{written}");
}

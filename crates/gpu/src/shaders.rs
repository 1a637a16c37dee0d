//! The WGSL sources in `shaders/`, embedded at build time, and the `#import` preprocessor.
//!
//! A line `#import shared/NAME.wgsl` is replaced by that file (itself preprocessed), once per
//! kernel: a second import of the same file is dropped, so shared files may import each
//! other freely.

/// Every WGSL file, by its path under `shaders/`.
const SOURCES: &[(&str, &str)] = &[
    (
        "shared/layout.wgsl",
        include_str!("../../../shaders/shared/layout.wgsl"),
    ),
    (
        "shared/bernstein.wgsl",
        include_str!("../../../shaders/shared/bernstein.wgsl"),
    ),
    (
        "shared/roots.wgsl",
        include_str!("../../../shaders/shared/roots.wgsl"),
    ),
    (
        "column_coefficients.wgsl",
        include_str!("../../../shaders/column_coefficients.wgsl"),
    ),
    (
        "ray_coefficients.wgsl",
        include_str!("../../../shaders/ray_coefficients.wgsl"),
    ),
    ("clip.wgsl", include_str!("../../../shaders/clip.wgsl")),
    (
        "roots_knot_insertion.wgsl",
        include_str!("../../../shaders/roots_knot_insertion.wgsl"),
    ),
    (
        "roots_bezier_subdivision.wgsl",
        include_str!("../../../shaders/roots_bezier_subdivision.wgsl"),
    ),
    ("shade.wgsl", include_str!("../../../shaders/shade.wgsl")),
];

/// One compute kernel: a file under `shaders/` with entry point `main`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernel {
    ColumnCoefficients,
    RayCoefficients,
    Clip,
    RootsKnotInsertion,
    RootsBezierSubdivision,
    Shade,
}

impl Kernel {
    pub const ALL: [Kernel; 6] = [
        Kernel::ColumnCoefficients,
        Kernel::RayCoefficients,
        Kernel::Clip,
        Kernel::RootsKnotInsertion,
        Kernel::RootsBezierSubdivision,
        Kernel::Shade,
    ];

    /// The kernel's file under `shaders/`.
    pub fn file(self) -> &'static str {
        match self {
            Kernel::ColumnCoefficients => "column_coefficients.wgsl",
            Kernel::RayCoefficients => "ray_coefficients.wgsl",
            Kernel::Clip => "clip.wgsl",
            Kernel::RootsKnotInsertion => "roots_knot_insertion.wgsl",
            Kernel::RootsBezierSubdivision => "roots_bezier_subdivision.wgsl",
            Kernel::Shade => "shade.wgsl",
        }
    }

    /// The pass name used in timings.
    pub fn pass(self) -> &'static str {
        match self {
            Kernel::ColumnCoefficients => "column_coefficients",
            Kernel::RayCoefficients => "ray_coefficients",
            Kernel::Clip => "clip",
            Kernel::RootsKnotInsertion | Kernel::RootsBezierSubdivision => "roots",
            Kernel::Shade => "shade",
        }
    }

    /// The kernel's WGSL with its imports resolved.
    pub fn source(self) -> String {
        let mut imported = Vec::new();
        let mut out = String::new();
        expand(self.file(), &mut imported, &mut out);
        out
    }
}

fn file(path: &str) -> &'static str {
    SOURCES
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, s)| *s)
        // Every path is a literal of this crate, checked by the tests.
        .unwrap_or_else(|| panic!("shader file {path} is not in the source table"))
}

fn expand(path: &str, imported: &mut Vec<String>, out: &mut String) {
    imported.push(path.to_owned());
    for line in file(path).lines() {
        match line.trim().strip_prefix("#import ") {
            Some(dep) => {
                let dep = dep.trim();
                if !imported.iter().any(|p| p == dep) {
                    expand(dep, imported, out);
                }
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
}

/// The paths of all embedded files (for tests).
pub fn files() -> impl Iterator<Item = &'static str> {
    SOURCES.iter().map(|(p, _)| *p)
}

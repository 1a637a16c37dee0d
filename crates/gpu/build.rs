//! Embeds every WGSL file under the workspace's `shaders/` (the source table of
//! `src/shaders.rs`), so that adding a file needs no hand-kept list, and validates every
//! kernel with naga, as the renderer assembles it at run time for any degree, so that a WGSL
//! error fails the build. The kernels are found by the layout of `shaders/`: each top-level
//! file is a kernel, and each search role under `shared/` (a file with an entry point) goes
//! with each finder (a file defining `search(ray: RayInput, d: u32)`). Each kernel's
//! reflected workgroup size goes into `reflected.rs`, from which the renderer sizes its
//! dispatches (a test checks that these kernels are exactly `shaders::Kernel::ALL`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[path = "src/preprocess.rs"]
mod preprocess;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let root = manifest.join("../../shaders");
    println!("cargo:rerun-if-changed={}", root.display());
    let mut files = Vec::new();
    collect(&root, &root, &mut files);
    files.sort();
    let mut out = String::from(
        "/// Every WGSL file under `shaders/`, by its path there (written by build.rs).\n\
         const SOURCES: &[(&str, &str)] = &[\n",
    );
    for (name, path) in &files {
        out.push_str(&format!("    ({name:?}, include_str!({path:?})),\n"));
    }
    out.push_str("];\n");
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo"));
    std::fs::write(out_dir.join("sources.rs"), out).expect("OUT_DIR is writable");

    let text: BTreeMap<String, String> = files
        .iter()
        .map(|(name, path)| {
            let content =
                std::fs::read_to_string(path).unwrap_or_else(|e| panic!("shaders/{name}: {e}"));
            (name.clone(), content)
        })
        .collect();
    let mut reflected = String::from(
        "/// Each kernel's workgroup size as naga reflects it (`None`: set by overrides), by its\n\
         /// imports (`Kernel::imports`), written by build.rs after validating it.\n\
         const REFLECTED_WORKGROUPS: &[(&str, Option<[u32; 3]>)] = &[\n",
    );
    for imports in kernels(&text) {
        let size = validate(&imports, &text);
        reflected.push_str(&format!("    ({imports:?}, {size:?}),\n"));
    }
    reflected.push_str("];\n");
    std::fs::write(out_dir.join("reflected.rs"), reflected).expect("OUT_DIR is writable");
}

/// Every kernel's import lines: each top-level file, and each role file with each finder's.
fn kernels(text: &BTreeMap<String, String>) -> Vec<String> {
    let mut kernels: Vec<String> = text
        .keys()
        .filter(|name| !name.contains('/'))
        .map(|name| format!("#import {name}\n"))
        .collect();
    let shared = |test: &dyn Fn(&str) -> bool| -> Vec<&String> {
        text.iter()
            .filter(|(name, body)| name.starts_with("shared/") && test(body))
            .map(|(name, _)| name)
            .collect()
    };
    let roles = shared(&|body| body.contains("@compute"));
    let finders = shared(&|body| body.contains("fn search(ray: RayInput, d: u32)"));
    for role in &roles {
        for finder in &finders {
            kernels.push(format!("#import {role}\n#import {finder}\n"));
        }
    }
    kernels
}

/// Validates the kernel of `imports` with the capabilities the renderer asks for (none
/// beyond core WGSL, but f64 where the kernel uses it: the renderer creates those kernels
/// only on devices with SHADER_F64) and returns its entry point's workgroup size.
fn validate(imports: &str, text: &BTreeMap<String, String>) -> Option<[u32; 3]> {
    // "shared/roots.wgsl + shared/hybrid.wgsl" in messages.
    let kernel = imports.replace("#import ", "").trim().replace('\n', " + ");
    let file = |path: &str| -> &str {
        text.get(path)
            .unwrap_or_else(|| panic!("{kernel}: no shader file {path}"))
    };
    let mut source = String::new();
    preprocess::expand_text(imports, &file, &mut Vec::new(), &mut source);
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{kernel}: {}", e.emit_to_string(&source)));
    let capabilities = if source.contains("f64") {
        naga::valid::Capabilities::FLOAT64
    } else {
        naga::valid::Capabilities::empty()
    };
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{kernel}: {}", e.emit_to_string(&source)));
    let entry = module
        .entry_points
        .iter()
        .find(|e| e.name == "main")
        .unwrap_or_else(|| panic!("{kernel}: no entry point main"));
    entry
        .workgroup_size_overrides
        .is_none()
        .then_some(entry.workgroup_size)
}

/// (path under `root` with `/` separators, absolute path) of every `.wgsl` file below `dir`.
fn collect(root: &Path, dir: &Path, files: &mut Vec<(String, String)>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry.expect("readable directory entry").path();
        if path.is_dir() {
            collect(root, &path, files);
        } else if path.extension().is_some_and(|e| e == "wgsl") {
            let name = path
                .strip_prefix(root)
                .expect("below the root")
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            let absolute = path.canonicalize().expect("an existing file");
            files.push((name, absolute.to_string_lossy().into_owned()));
        }
    }
}

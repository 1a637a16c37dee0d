//! Shader validation and layout tests: no adapter needed.

use crate::layout::{LightUniform, MaterialUniform, RootOut, Shading, Term, View};
use crate::shaders::{self, Kernel};

/// naga with the capabilities the renderer asks for: none beyond core WGSL, except f64 for
/// the polishing kernel (timestamp queries are not a shader capability).
fn validate(kernel: Kernel) -> (naga::Module, naga::valid::ModuleInfo) {
    validate_source(kernel, kernel.source())
}

fn validate_source(kernel: Kernel, source: String) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{}: {}", kernel.file(), e.emit_to_string(&source)));
    // The polishing kernel is created only on devices with SHADER_F64.
    let capabilities = if kernel.needs_f64() {
        naga::valid::Capabilities::FLOAT64
    } else {
        naga::valid::Capabilities::empty()
    };
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {}", kernel.file(), e.emit_to_string(&source)));
    (module, info)
}

#[test]
fn every_kernel_parses_and_validates() {
    for kernel in Kernel::ALL {
        let (module, _) = validate(kernel);
        let entry = module
            .entry_points
            .iter()
            .find(|e| e.name == "main")
            .unwrap_or_else(|| panic!("{}: no entry point main", kernel.file()));
        assert_eq!(entry.stage, naga::ShaderStage::Compute, "{}", kernel.file());
        assert!(
            module
                .overrides
                .iter()
                .any(|(_, o)| o.name.as_deref() == Some("DEGREE")),
            "{}: no DEGREE override",
            kernel.file()
        );
    }
}

/// Both constant spaces validate, and the storage one leaves no uniform binding behind.
#[test]
fn kernels_validate_with_constants_in_storage_buffers() {
    for kernel in Kernel::ALL {
        let source = shaders::ConstantSpace::Storage.apply(kernel.source_for_degree(6));
        assert!(!source.contains("var<uniform>"), "{}", kernel.file());
        validate_source(kernel, source);
    }
    let needed = Kernel::ALL.iter().map(|k| k.binding_count()).max();
    assert_eq!(needed, Some(10), "shade binds the most buffers");
    let mut limits = wgpu::Limits::default();
    assert_eq!(
        shaders::ConstantSpace::for_limits(&limits),
        shaders::ConstantSpace::Uniform
    );
    limits.max_storage_buffers_per_shader_stage = 10;
    assert_eq!(
        shaders::ConstantSpace::for_limits(&limits),
        shaders::ConstantSpace::Storage
    );
}

#[test]
fn degree_specialised_kernels_validate() {
    for kernel in Kernel::ALL {
        for degree in [1, 2, 6, 12, crate::layout::MAX_DEGREE] {
            let source = kernel.source_for_degree(degree);
            assert!(source.contains(&format!("const MAX_COEFFS: u32 = {}u;", degree + 1)));
            assert!(source.contains(&format!("const WINDOW: u32 = {}u;", 3 * (degree + 1))));
            validate_source(kernel, source);
        }
    }
}

#[test]
fn source_table_holds_every_file_under_shaders() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let mut on_disk = Vec::new();
    for sub in ["", "shared", "roofline"] {
        for entry in std::fs::read_dir(dir.join(sub)).expect("shaders/ exists") {
            let path = entry.expect("readable").path();
            if path.extension().is_some_and(|e| e == "wgsl") {
                let name = path
                    .file_name()
                    .expect("file")
                    .to_string_lossy()
                    .into_owned();
                on_disk.push(if sub.is_empty() {
                    name
                } else {
                    format!("{sub}/{name}")
                });
            }
        }
    }
    on_disk.sort();
    let mut table: Vec<String> = shaders::files().map(str::to_owned).collect();
    table.sort();
    assert_eq!(on_disk, table);
    // Each kernel file is one kernel; the rest are shared (the searches' role files among
    // them, compiled with each finder's).
    for kernel in Kernel::ALL {
        assert_eq!(
            kernel.file().starts_with("shared/"),
            kernel.search().is_some(),
            "{kernel:?}"
        );
    }
}

#[test]
fn roofline_kernels_validate() {
    for path in ["roofline/fma.wgsl", "roofline/copy.wgsl"] {
        let module = naga::front::wgsl::parse_str(shaders::wgsl(path)).expect("parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{path}: {e:?}"));
    }
}

#[test]
fn only_the_polishing_kernel_needs_f64() {
    for kernel in Kernel::ALL {
        let source = kernel.source();
        let parsed = naga::front::wgsl::parse_str(&source).expect("parses");
        let without_f64 = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&parsed);
        assert_eq!(
            without_f64.is_err(),
            kernel.needs_f64(),
            "{}",
            kernel.file()
        );
    }
}

#[test]
fn imports_are_resolved_once() {
    let source = Kernel::roots(surfcast_core::RootFinder::KnotInsertion).source();
    assert!(!source.contains("#import"));
    assert_eq!(source.matches("struct View {").count(), 1);
}

#[test]
fn layouts_match_naga() {
    let (module, _) = validate(Kernel::Shade);
    let size_of = |name: &str| {
        module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .map(|(_, t)| t.inner.size(module.to_ctx()) as usize)
            .unwrap_or_else(|| panic!("no WGSL struct {name}"))
    };
    assert_eq!(size_of("View"), std::mem::size_of::<View>());
    assert_eq!(size_of("RootOut"), std::mem::size_of::<RootOut>());
    assert_eq!(size_of("Term"), std::mem::size_of::<Term>());
    assert_eq!(size_of("Material"), std::mem::size_of::<MaterialUniform>());
    assert_eq!(size_of("Light"), std::mem::size_of::<LightUniform>());
    assert_eq!(size_of("Shading"), std::mem::size_of::<Shading>());
}

#[test]
fn wgsl_constants_match_rust() {
    let source = Kernel::Shade.source();
    let value = |name: &str| -> u32 {
        let line = source
            .lines()
            .find(|l| l.starts_with(&format!("const {name}: u32 = ")))
            .unwrap_or_else(|| panic!("no const {name}"));
        line.trim_end_matches("u;")
            .rsplit(' ')
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("cannot read {line}"))
    };
    let d = crate::layout::MAX_DEGREE;
    assert_eq!(d, surfcast_core::MAX_DEGREE);
    assert_eq!(value("MAX_DEGREE"), d);
    assert_eq!(value("MAX_COEFFS"), d + 1);
    let window = surfcast_core::roots::window_capacity(d as usize) as u32;
    assert_eq!(value("WINDOW"), window);
    assert_eq!(value("WINDOW_KNOTS"), window + d + 1);
    assert_eq!(value("MAX_LIGHTS") as usize, crate::layout::MAX_LIGHTS);
    assert_eq!(value("RAY_ROWS"), crate::layout::RAY_ROWS);
    assert_eq!(value("STATUS_HIT"), crate::layout::STATUS_HIT);
    assert_eq!(value("STATUS_SEARCHED"), crate::layout::STATUS_SEARCHED);
    assert_eq!(value("STATUS_CONVERGED"), crate::layout::STATUS_CONVERGED);
    assert_eq!(value("RECORD_SHIFT"), crate::layout::RECORD_SHIFT);
    assert_eq!(value("ITERATIONS_SHIFT"), crate::layout::ITERATIONS_SHIFT);
}

#[test]
fn binding_table_matches_naga_reflection() {
    use crate::graph::{Access, bindings};
    for kernel in Kernel::ALL {
        let (module, _) = validate(kernel);
        let mut globals: Vec<(u32, naga::AddressSpace)> = module
            .global_variables
            .iter()
            .filter_map(|(_, g)| g.binding.as_ref().map(|b| (b.binding, g.space)))
            .collect();
        globals.sort_by_key(|g| g.0);
        let table = bindings(kernel);
        assert_eq!(
            globals.len(),
            table.len(),
            "{}: binding count",
            kernel.file()
        );
        for (i, ((binding, space), (resource, access))) in globals.iter().zip(table).enumerate() {
            assert_eq!(
                *binding as usize,
                i,
                "{}: bindings must be 0..n",
                kernel.file()
            );
            let expected = match access {
                Access::Uniform => naga::AddressSpace::Uniform,
                Access::Read => naga::AddressSpace::Storage {
                    access: naga::StorageAccess::LOAD,
                },
                Access::ReadWrite => naga::AddressSpace::Storage {
                    access: naga::StorageAccess::LOAD | naga::StorageAccess::STORE,
                },
            };
            assert_eq!(
                *space,
                expected,
                "{}: binding {i} ({resource})",
                kernel.file()
            );
        }
    }
}

#[test]
fn plan_adds_exactly_the_passes_of_enabled_effects() {
    use crate::graph::plan;
    let kernels = |s: &surfcast_core::Scene| -> Vec<Kernel> {
        plan(s, true, false).iter().map(|p| p.kernel).collect()
    };
    let mut scene = surfcast_core::gallery::scene("kummer_quartic").expect("gallery");
    let base = kernels(&scene);
    assert_eq!(
        base,
        [
            Kernel::ColumnCoefficients,
            Kernel::RayCoefficients,
            Kernel::Clip,
            Kernel::roots(surfcast_core::RootFinder::KnotInsertion),
            Kernel::HitList,
            Kernel::HitArgs,
            Kernel::Polish,
            Kernel::ShadeMisses,
            Kernel::Shade
        ]
    );
    assert!(
        !plan(&scene, false, false)
            .iter()
            .any(|p| p.kernel == Kernel::Polish)
    );
    scene.effects.singularities = true;
    assert_eq!(kernels(&scene), [&base[..], &[Kernel::Singular]].concat());
    scene.effects.singularities = false;
    scene.effects.antialias = true;
    let aa = [
        Kernel::EdgeDetect,
        Kernel::EdgeArgs,
        Kernel::Antialias,
        Kernel::AntialiasResolve,
    ];
    assert_eq!(kernels(&scene), [&base[..], &aa[..]].concat());
    scene.effects.antialias = false;
    scene.effects.fog = true;
    assert_eq!(kernels(&scene), [&base[..], &[Kernel::Fog]].concat());
    scene.effects.singularities = true;
    scene.effects.antialias = true;
    let all = [&base[..], &[Kernel::Singular, Kernel::Fog], &aa[..]].concat();
    assert_eq!(kernels(&scene), all, "antialiasing last");
    // Shadows (a light that casts them) before shading, transparency after it; both with the
    // scene's finder.
    let mut lit = surfcast_core::gallery::scene("kummer_quartic").expect("gallery");
    lit.lights[0].shadows = true;
    lit.effects.transparency = true;
    let mut expected = base.clone();
    expected.insert(7, Kernel::shadows(surfcast_core::RootFinder::KnotInsertion));
    expected.push(Kernel::layers(surfcast_core::RootFinder::KnotInsertion));
    assert_eq!(kernels(&lit), expected);
    lit.render.finder = surfcast_core::RootFinder::BezierSubdivision;
    let k = kernels(&lit);
    assert!(
        k.contains(&Kernel::shadows(
            surfcast_core::RootFinder::BezierSubdivision
        )) && k.contains(&Kernel::layers(
            surfcast_core::RootFinder::BezierSubdivision
        ))
    );
    scene.render.finder = surfcast_core::RootFinder::BezierSubdivision;
    assert!(kernels(&scene).contains(&Kernel::roots(surfcast_core::RootFinder::BezierSubdivision)));
    for line in crate::graph::explain(&plan(&scene, true, true)) {
        assert!(
            line.contains(" reads ") && line.contains(" -> writes "),
            "{line}"
        );
    }
}

/// The kernel table: one entry per kernel of its own file in the order of `Kernel::ALL`, one
/// per search role, every kernel of `ALL` once (each finder in each role); the kernels
/// `build.rs` found and validated are exactly these, and the workgroup size it reflected is
/// what each kernel declares, the per-degree and generated variants too (the roots kernels'
/// is set by overrides).
#[test]
fn kernel_table_matches_the_kernels_and_their_workgroup_sizes() {
    use crate::shaders::{Dispatch, KERNELS, SEARCHES, SearchRole};
    let mut seen = std::collections::BTreeSet::new();
    for (i, kernel) in Kernel::ALL.into_iter().enumerate() {
        assert!(seen.insert(kernel), "{kernel:?} twice in ALL");
        match kernel.search() {
            None => assert_eq!(KERNELS[i].0, kernel, "entry {i}"),
            Some((finder, role)) => {
                assert_eq!(kernel, Kernel::Search(role, finder));
                assert!(SEARCHES.iter().any(|(r, _)| *r == role), "{role:?}");
            }
        }
        let reflected = kernel.workgroup_size();
        assert_eq!(
            reflected.is_none(),
            kernel.info().dispatch == Dispatch::Roots,
            "{kernel:?}: only the roots kernels' shape is an override"
        );
        for source in [
            kernel.source(),
            kernel.source_for_degree(6),
            kernel.source_for_degree(12),
        ] {
            let (module, _) = validate_source(kernel, source);
            let entry = module
                .entry_points
                .iter()
                .find(|e| e.name == "main")
                .expect("entry point main");
            match reflected {
                Some(size) => assert_eq!(entry.workgroup_size, size, "{kernel:?}"),
                None => assert!(entry.workgroup_size_overrides.is_some(), "{kernel:?}"),
            }
        }
    }
    assert_eq!(
        shaders::reflected_kernels().count(),
        Kernel::ALL.len(),
        "build.rs validated other kernels than Kernel::ALL"
    );
    assert_eq!(
        seen.len(),
        KERNELS.len() + SearchRole::ALL.len() * surfcast_core::RootFinder::ALL.len()
    );
    for (i, (role, _)) in SEARCHES.iter().enumerate() {
        assert_eq!(*role, SearchRole::ALL[i]);
    }
}

//! The stable equivalent of the cargo-fuzz targets (`fuzz/`): replays every file of the seed
//! corpus (`fuzz/corpus/<target>/`, where crashes found become regression inputs too), then
//! mutates the seeds with proptest for a bounded time: byte deletions, insertions,
//! duplications, splices of two seeds and tokens from a dictionary of the format. Each input
//! goes through `surfcast_core::fuzz_targets`, the same bodies the libFuzzer targets run.
//!
//! `SURFCAST_FUZZ_SECONDS` sets the time per target (default 3; `.ci/run` gives each 30 when
//! libFuzzer is not available). On a failure proptest shrinks the mutations and the message
//! shows the smallest failing input.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use surfcast_core::fuzz_targets;

fn corpus_dir(target: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../fuzz/corpus/{target}"))
}

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = corpus_dir(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| {
            let path = entry.expect("corpus entry").path();
            let bytes = std::fs::read(&path).expect("corpus file");
            (path.display().to_string(), bytes)
        })
        .collect();
    files.sort();
    files
}

/// Tokens of each format that byte mutations alone would rarely produce.
fn dictionary(target: &str) -> &'static [&'static str] {
    match target {
        "equation" => &[
            "x", "y", "z", "a", "t", "pi", "^", "^2", "^32", "^200", "(", ")", "*", "/", "+", "-",
            "=", "sqrt(", "cos(", "ln(", "exp(", "abs(", "tan(", "1e308", "1e-320", "0", ".5",
            "nan", "inf", "((((((((", "))))))))", " ", "é",
        ],
        "jsurf" => &[
            "surface_equation=",
            "surface_parameter_a=",
            "camera_type=ORTHOGRAPHIC_CAMERA\n",
            "camera_type=PERSPECTIVE_CAMERA\n",
            "camera_fov_y=",
            "camera_height=",
            "camera_transform=",
            "rotation_matrix=",
            "transform_matrix=",
            "surface_transform_matrix=",
            "scale_factor=",
            "light_status_0=ON\n",
            "light_position_0=",
            "front_material_color=",
            "background_color=",
            " 0.0",
            " 1.0",
            " -3.0",
            " 1e308",
            " nan",
            "\\\n",
            "\\u00e9",
            "\\n",
            "\\t",
            "\n",
            "=",
        ],
        "png_scene" => &[
            "iTXt",
            "tEXt",
            "IEND",
            "IDAT",
            "surfcast-scene\0",
            "\0\0\0\0",
            "PNG\r\n\u{1a}\n",
            "[surface]\nequation = \"x\"\n",
        ],
        _ => &[
            "[surface]\n",
            "[camera]\n",
            "[image]\n",
            "[clip]\n",
            "[render]\n",
            "[effects]\n",
            "[[lights]]\n",
            "[front]\n",
            "equation = \"x^2+y^2+z^2-1\"\n",
            "parameters = { a = 1.0 }\n",
            "eye = [0.0, 0.0, 3.0]\n",
            "target = [0.0, 0.0, 3.0]\n",
            "up = [0.0, 0.0, 1.0]\n",
            "fov_y_deg = 0.0\n",
            "kind = \"box\"\n",
            "min = [1.0, 1.0, 1.0]\n",
            "max = [-1.0, -1.0, -1.0]\n",
            "radius = -1.0\n",
            "width = 0\n",
            "height = 4294967295\n",
            "root_finder = \"bisection\"\n",
            "tolerance = 1.0\n",
            "max_iterations = 0\n",
            "layers = 1000\n",
            "nan",
            "inf",
            "-inf",
            "1e400",
            "-0.0",
            "\"",
            "=",
            "\n",
        ],
    }
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, byte: u8 },
    Token { at: usize, token: usize },
    Duplicate { at: usize, len: usize },
    Splice { from: usize, at: usize, len: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..16).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Insert { at, byte }),
        (any::<usize>(), any::<usize>()).prop_map(|(at, token)| Mutation::Token { at, token }),
        (any::<usize>(), 1usize..64).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        (any::<usize>(), any::<usize>(), 1usize..64).prop_map(|(from, at, len)| Mutation::Splice {
            from,
            at,
            len
        }),
    ]
}

fn apply(seed: &[u8], mutations: &[Mutation], seeds: &[Vec<u8>], tokens: &[&str]) -> Vec<u8> {
    let mut s = seed.to_vec();
    for m in mutations {
        let at = |a: usize, s: &Vec<u8>| a % (s.len() + 1);
        match *m {
            Mutation::Delete { at: a, len } => {
                let a = at(a, &s);
                s.drain(a..(a + len).min(s.len()));
            }
            Mutation::Insert { at: a, byte } => {
                let a = at(a, &s);
                s.insert(a, byte);
            }
            Mutation::Token { at: a, token } => {
                let a = at(a, &s);
                let t = tokens[token % tokens.len()].as_bytes();
                s.splice(a..a, t.iter().copied());
            }
            Mutation::Duplicate { at: a, len } => {
                let a = at(a, &s);
                let part: Vec<u8> = s[a..(a + len).min(s.len())].to_vec();
                s.splice(a..a, part);
            }
            Mutation::Splice { from, at: a, len } => {
                let other = &seeds[from % seeds.len()];
                let start = at(a, other);
                let part = &other[start..(start + len).min(other.len())];
                let a = at(a, &s);
                s.splice(a..a, part.iter().copied());
            }
        }
    }
    s
}

fn seconds() -> f64 {
    std::env::var("SURFCAST_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0)
}

/// Replays the corpus, then fuzzes `target` for the set time; the number of inputs run.
fn fuzz(target: &str) -> u64 {
    let files = corpus(target);
    assert!(!files.is_empty(), "no seed corpus for {target}");
    for (path, bytes) in &files {
        assert!(fuzz_targets::run(target, bytes), "unknown target {target}");
        eprintln!("replayed {path}");
    }
    let seeds: Vec<Vec<u8>> = files.into_iter().map(|(_, b)| b).collect();
    let tokens = dictionary(target);
    let strategy = (0..seeds.len(), proptest::collection::vec(mutation(), 1..8));
    let start = Instant::now();
    let deadline = start + Duration::from_secs_f64(seconds());
    let mut runs = seeds.len() as u64;
    let mut batch: u64 = 0;
    const CASES: u32 = 256;
    while Instant::now() < deadline {
        let config = Config {
            cases: CASES,
            failure_persistence: None,
            ..Config::default()
        };
        // A fresh deterministic stream per batch: the same run finds the same inputs.
        let mut seed = [0u8; 32];
        seed[..8].copy_from_slice(&batch.to_le_bytes());
        seed[8..8 + target.len().min(24)]
            .copy_from_slice(&target.as_bytes()[..target.len().min(24)]);
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed));
        let result = runner.run(&strategy, |(which, mutations)| {
            let input = apply(&seeds[which], &mutations, &seeds, tokens);
            std::panic::catch_unwind(|| fuzz_targets::run(target, &input)).map_err(|_| {
                TestCaseError::fail(format!("input {:?}", String::from_utf8_lossy(&input)))
            })?;
            Ok(())
        });
        if let Err(e) = result {
            panic!("fuzz target {target} failed (batch {batch}): {e}");
        }
        runs += u64::from(CASES);
        batch += 1;
    }
    eprintln!(
        "fuzz {target}: {runs} inputs in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    runs
}

#[test]
fn equation_parser_survives_mutated_equations() {
    assert!(fuzz("equation") > 0);
}

#[test]
fn scene_loader_survives_mutated_scene_files() {
    assert!(fuzz("scene") > 0);
}

#[test]
fn jsurf_importer_survives_mutated_surfer_files() {
    assert!(fuzz("jsurf") > 0);
}

#[test]
fn png_scene_reader_survives_mutated_pictures() {
    assert!(fuzz("png_scene") > 0);
}

/// Every target has a corpus, and every corpus directory names a target.
#[test]
fn corpus_and_targets_agree() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus");
    let mut dirs: Vec<String> = std::fs::read_dir(&root)
        .expect("fuzz/corpus")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    dirs.sort();
    let mut targets: Vec<String> = fuzz_targets::TARGETS
        .iter()
        .map(|s| s.to_string())
        .collect();
    targets.sort();
    assert_eq!(dirs, targets);
    for t in fuzz_targets::TARGETS {
        let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../../fuzz/fuzz_targets/{t}.rs"));
        assert!(file.exists(), "{} is missing", file.display());
    }
}

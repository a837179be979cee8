//! The must-fail corpus: every `tests/malformed/x-*` input must be refused with the error kind,
//! location and message listed in `tests/malformed/expected.txt` (generated with the inputs by
//! `tests/malformed/gen.py`), without a panic.
//!
//! Columns of `expected.txt` (tab-separated): file, error kind, location, message substring.
//! - kind: the variant name of the typed error (`VrmlError::kind` for `.wrl`,
//!   `ParamFileError` for `.fap`/`.bap`/`.epf`, `DecodeError` for `.fba`, `RigError` for points
//!   `.json`), read from the derived `Debug` text because the modules have no `kind()` method
//!   returning a name (except the codec, whose `kind()` gives only BadInput/Unsupported/Limit);
//! - location: `L:C` (line:column, 1-based) or `L` for the text formats, `bit N` for streams,
//!   `line L` for JSON, `-` when the error type carries none;
//! - message: a substring of the `Display` text.
//!
//! A parameter file (`.fap`/`.bap`/`.epf`) whose first line is
//! `# test-limits: max_frames=N max_line_bytes=N` is read with those [`ReadLimits`] (the line is
//! a comment to the reader), so the limit errors are checked with small inputs.
//!
//! [`ReadLimits`]: fba::fap::text::ReadLimits
//!
//! Bounded time by construction: every input is at most 64 KiB (checked here) and every parser
//! is linear in its input or capped by its limits; no timing is measured.
//! Inputs known to fail differently live in `tests/malformed/known-failures/` (see
//! `KNOWN_FAILURES.md`) and are not checked here.
//!
//! `MALFORMED_SHOW=1 cargo test --test malformed -- --nocapture` prints what each input gives.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

const MAX_INPUT: usize = 64 * 1024;

/// The head the points files are resolved against (three meshes; `head` is the skin).
const HEAD_OBJ: &str = "o head\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n\
                        o l_eye\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 5 6 7\n\
                        o lower_teeth\nv 0 0 2\nv 1 0 2\nv 0 1 2\nf 8 9 10\n";

/// What an input produced: (kind, location, message), or `None` when it was accepted.
type Outcome = Option<(String, String, String)>;

fn variant(debug: &str) -> String {
    debug.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect()
}

fn text_loc(s: Option<&fba::fap::file::SyntaxError>) -> String {
    match s {
        Some(s) if s.line > 0 && s.column > 0 => format!("{}:{}", s.line, s.column),
        Some(s) if s.line > 0 => format!("{}", s.line),
        _ => "-".into(),
    }
}

/// Reader limits for a parameter-file input: the built-in ones, lowered by a first line
/// `# test-limits: max_frames=N max_line_bytes=N` (a comment to the reader), so the limit
/// errors can be checked with inputs under 64 KiB.
fn test_limits(data: &[u8]) -> fba::fap::text::ReadLimits {
    let mut l = fba::fap::text::ReadLimits::BUILT_IN;
    let first = data.split(|&b| b == b'\n').next().unwrap_or_default();
    let Some(spec) = std::str::from_utf8(first).ok().and_then(|f| f.strip_prefix("# test-limits:")) else {
        return l;
    };
    for kv in spec.split_whitespace() {
        let (k, v) = kv.split_once('=').unwrap_or_else(|| panic!("bad test-limits entry {kv:?}"));
        let v: usize = v.parse().unwrap_or_else(|_| panic!("bad test-limits value {kv:?}"));
        match k {
            "max_frames" => l.max_frames = v,
            "max_line_bytes" => l.max_line_bytes = v,
            _ => panic!("unknown test-limits key {k:?}"),
        }
    }
    l
}

fn run(path: &Path, data: &[u8]) -> Outcome {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("input");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "wrl" => match fba::vrml::parse(data, name) {
            Err(e) => Some((variant(&format!("{:?}", e.kind)), format!("{}:{}", e.line, e.column), e.to_string())),
            Ok(scene) => match fba::face::load::avatar_from_scene(&scene) {
                // Semantic errors carry the byte offset of the value that breaks the rule;
                // the message checked is the node path and the rule in full.
                Err(fba::face::load::LoadError::Invalid { node, rule, offset, .. }) => {
                    let loc = offset.map(|o| fba::vrml::line_col(data, o)).map(|(l, c)| format!("{l}:{c}"));
                    Some(("Invalid".into(), loc.unwrap_or_else(|| "-".into()), format!("{node}: {rule}")))
                }
                Err(e) => Some((variant(&format!("{e:?}")), "-".into(), e.to_string())),
                Ok(_) => None,
            },
        },
        "fap" | "bap" | "epf" => {
            let limits = test_limits(data);
            let opts = fba::fap::file::ReadOptions { limits, ..Default::default() };
            let r = match ext {
                "fap" => fba::fap::file::parse_fap_with(data, name, &opts).map(|_| ()),
                "bap" => fba::bap::file::parse_bap_with(data, name, &opts).map(|_| ()),
                _ => {
                    let eo = fba::stream::epf::EpfOptions { limits, ..Default::default() };
                    fba::stream::epf::parse_epf_with(data, name, &eo).map(|_| ())
                }
            };
            r.err().map(|e| {
                let loc = match &e {
                    fba::fap::text::ParamFileError::Limit { line, .. } => line.to_string(),
                    _ => text_loc(e.syntax()),
                };
                (variant(&format!("{e:?}")), loc, e.to_string())
            })
        }
        "fba" => {
            let out = fba::bitstream::decode(data, &fba::bitstream::DecoderOptions::default());
            out.error.map(|e| (variant(&format!("{e:?}")), format!("bit {}", e.bit()), e.to_string()))
        }
        "json" => {
            let text = match std::str::from_utf8(data) {
                Ok(t) => t,
                Err(e) => return Some(("Utf8".into(), "-".into(), e.to_string())),
            };
            let r = fba::rig::parse_points(text).and_then(|f| {
                let geos = fba::face::obj::parse_obj(HEAD_OBJ, Path::new("head.obj"))?;
                fba::rig::points::resolve(&f, &geos).map(|_| ())
            });
            r.err().map(|e| {
                let loc = match &e {
                    fba::rig::RigError::Points { line, .. } => format!("line {line}"),
                    _ => "-".into(),
                };
                (variant(&format!("{e:?}")), loc, e.to_string())
            })
        }
        other => panic!("{}: unknown extension '{other}'", path.display()),
    }
}

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed")
}

struct Expected {
    file: String,
    kind: String,
    loc: String,
    msg: String,
}

fn expected() -> Vec<Expected> {
    let text = std::fs::read_to_string(dir().join("expected.txt")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 4, "expected.txt: bad line {l:?}");
            Expected { file: f[0].into(), kind: f[1].into(), loc: f[2].into(), msg: f[3].into() }
        })
        .collect()
}

fn outcome(path: &Path) -> Result<Outcome, String> {
    let data = std::fs::read(path).unwrap();
    assert!(data.len() <= MAX_INPUT, "{}: {} bytes, keep corpus inputs under 64 KiB", path.display(), data.len());
    catch_unwind(AssertUnwindSafe(|| run(path, &data))).map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

#[test]
fn every_malformed_input_fails_as_listed() {
    let list = expected();
    assert!(list.len() >= 200, "corpus has only {} inputs", list.len());
    let show = std::env::var_os("MALFORMED_SHOW").is_some();
    let mut failures = Vec::new();
    for e in &list {
        let path = dir().join(&e.file);
        let got = match outcome(&path) {
            Err(p) => {
                failures.push(format!("{}: PANIC: {p}", e.file));
                continue;
            }
            Ok(None) => {
                failures.push(format!("{}: accepted, expected {} at {}", e.file, e.kind, e.loc));
                continue;
            }
            Ok(Some(g)) => g,
        };
        if show {
            println!("{}\t{}\t{}\t{}", e.file, got.0, got.1, got.2.replace('\n', " "));
        }
        if got.0 != e.kind || got.1 != e.loc || !got.2.contains(&e.msg) {
            failures.push(format!(
                "{}: expected {} at {} containing {:?}\n     got {} at {}: {}",
                e.file, e.kind, e.loc, e.msg, got.0, got.1, got.2
            ));
        }
    }
    assert!(failures.is_empty(), "{} of {} inputs:\n{}", failures.len(), list.len(), failures.join("\n"));
}

#[test]
fn corpus_and_golden_list_agree() {
    let listed: std::collections::BTreeSet<String> = expected().into_iter().map(|e| e.file).collect();
    let mut on_disk = std::collections::BTreeSet::new();
    for entry in std::fs::read_dir(dir()).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name.starts_with("x-") {
            on_disk.insert(name);
        }
    }
    let unlisted: Vec<_> = on_disk.difference(&listed).collect();
    let missing: Vec<_> = listed.difference(&on_disk).collect();
    assert!(unlisted.is_empty() && missing.is_empty(), "unlisted: {unlisted:?}, missing: {missing:?}");
}

/// The known failures (accepted although they arguably should fail, see `KNOWN_FAILURES.md`)
/// must at least not panic; their outcome is printed so a change is easy to see.
#[test]
fn known_failures_do_not_panic() {
    let kdir = dir().join("known-failures");
    let mut n = 0;
    for entry in std::fs::read_dir(&kdir).unwrap() {
        let path = entry.unwrap().path();
        let got = outcome(&path);
        assert!(got.is_ok(), "{}: panics: {:?}", path.display(), got);
        println!("known failure {}: {:?}", path.display(), got);
        n += 1;
    }
    assert!(n > 0, "no reproducers in {}", kdir.display());
}

//! Loading a suite: a folder of `NAME.fba` with `NAME.recon.fap` and/or `NAME.recon.bap` beside
//! it (the layout of the reference vectors), encoder inputs `NAME.fap` / `NAME.bap`, and an
//! optional `manifest.json`:
//!
//! ```json
//! { "suite": "fba-bundled", "include": ["../fba", "../fba/bap"],
//!   "streams": [ { "name": "q2_ip5", "features": ["fap_quant=2"],
//!                  "sha256": { "q2_ip5.fba": "…" } } ] }
//! ```
//!
//! `include` names further suite folders (relative to this one) that belong to the suite;
//! `features` replace the features derived from the stream ([`super::features`]); every file
//! listed under `sha256` must exist with that digest, or the suite is refused.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::sha256::sha256_hex;

/// The manifest file name.
pub const MANIFEST: &str = "manifest.json";

/// Where the bundled suite lives in the source tree.
pub fn bundled_suite_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/vectors/suite"))
}

/// A suite that cannot be used (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    /// Folder missing or unreadable.
    #[error("suite folder {}: {source}", .path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The manifest does not parse.
    #[error("{}: invalid manifest: {message}", .path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A listed file is missing or changed.
    #[error("{}: sha256 {found}, the manifest says {expected}", .path.display())]
    Checksum {
        /// The file.
        path: PathBuf,
        /// Digest in the manifest.
        expected: String,
        /// Digest of the file (or "missing").
        found: String,
    },
    /// A stream without expected output.
    #[error("{}: no expected output beside it ({name}.recon.fap or {name}.recon.bap)", .path.display())]
    NoExpected {
        /// The stream.
        path: PathBuf,
        /// Its name.
        name: String,
    },
    /// Two streams (or inputs) of the same name.
    #[error("suite: two entries named {name}: in {} and in {}", .first.display(), .second.display())]
    Duplicate {
        /// The name.
        name: String,
        /// First folder.
        first: PathBuf,
        /// Second folder.
        second: PathBuf,
    },
    /// Nothing to test.
    #[error("suite {}: no {} found", .0.display(), .1)]
    Empty(PathBuf, &'static str),
}

/// One manifest entry.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ManifestEntry {
    /// Stream (or input) name.
    pub name: String,
    /// Syntax features it exercises.
    #[serde(default)]
    pub features: Vec<String>,
    /// File name -> sha256 (hex).
    #[serde(default)]
    pub sha256: BTreeMap<String, String>,
}

/// `manifest.json`.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    /// Suite name.
    #[serde(default)]
    pub suite: String,
    /// How it was made.
    #[serde(default)]
    pub generator: String,
    /// Further suite folders, relative to this one.
    #[serde(default)]
    pub include: Vec<String>,
    /// Entries.
    #[serde(default)]
    pub streams: Vec<ManifestEntry>,
}

/// One stream of a decoder suite.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteStream {
    /// Name (file stem).
    pub name: String,
    /// The `.fba`.
    pub fba: PathBuf,
    /// Expected FAP output.
    pub expected_fap: Option<PathBuf>,
    /// Expected BAP output.
    pub expected_bap: Option<PathBuf>,
    /// Features from the manifest (`None`: derive them from the stream).
    pub features: Option<Vec<String>>,
}

/// One encoder input: a `.fap`, a `.bap` or both with the same name.
#[derive(Clone, Debug, PartialEq)]
pub struct EncoderInput {
    /// Name (file stem).
    pub name: String,
    /// Face input.
    pub fap: Option<PathBuf>,
    /// Body input.
    pub bap: Option<PathBuf>,
    /// Features from the manifest.
    pub features: Option<Vec<String>>,
}

/// The folders of a suite: `dir` and the folders its manifests include (each once), with
/// their manifests (checksums verified).
fn folders(dir: &Path) -> Result<Vec<(PathBuf, Manifest)>, SuiteError> {
    let mut out: Vec<(PathBuf, Manifest)> = Vec::new();
    let mut seen = BTreeSet::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let canon = d.canonicalize().map_err(|source| SuiteError::Folder { path: d.clone(), source })?;
        if !seen.insert(canon) {
            continue;
        }
        let manifest = read_manifest(&d)?;
        for inc in manifest.include.iter().rev() {
            todo.push(d.join(inc));
        }
        out.push((d, manifest));
    }
    Ok(out)
}

/// The manifest of a folder (an empty one when there is none), checksums verified.
pub fn read_manifest(dir: &Path) -> Result<Manifest, SuiteError> {
    let path = dir.join(MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Manifest::default()),
        Err(source) => return Err(SuiteError::Folder { path, source }),
    };
    let m: Manifest =
        serde_json::from_str(&text).map_err(|e| SuiteError::Manifest { path: path.clone(), message: e.to_string() })?;
    for entry in &m.streams {
        for (file, expected) in &entry.sha256 {
            if file.contains('/') || file.contains('\\') || file.starts_with('.') {
                return Err(SuiteError::Manifest { path: path.clone(), message: format!("bad file name {file:?}") });
            }
            let p = dir.join(file);
            let found = std::fs::read(&p).map(|b| sha256_hex(&b)).unwrap_or_else(|_| "missing".into());
            if !found.eq_ignore_ascii_case(expected) {
                return Err(SuiteError::Checksum { path: p, expected: expected.clone(), found });
            }
        }
    }
    Ok(m)
}

/// File names of a folder, sorted.
fn names(dir: &Path) -> Result<Vec<String>, SuiteError> {
    let rd = std::fs::read_dir(dir).map_err(|source| SuiteError::Folder { path: dir.to_path_buf(), source })?;
    let mut v: Vec<String> = rd
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    Ok(v)
}

fn manifest_features(m: &Manifest, name: &str) -> Option<Vec<String>> {
    m.streams.iter().find(|e| e.name == name).map(|e| e.features.clone()).filter(|f| !f.is_empty())
}

fn check_unique(seen: &mut BTreeMap<String, PathBuf>, name: &str, dir: &Path) -> Result<(), SuiteError> {
    if let Some(first) = seen.insert(name.to_string(), dir.to_path_buf()) {
        return Err(SuiteError::Duplicate { name: name.to_string(), first, second: dir.to_path_buf() });
    }
    Ok(())
}

/// The streams of a decoder suite, in folder order then by name.
pub fn load_streams(dir: &Path) -> Result<Vec<SuiteStream>, SuiteError> {
    let mut out = Vec::new();
    let mut seen = BTreeMap::new();
    for (d, manifest) in folders(dir)? {
        let files = names(&d)?;
        for f in &files {
            let Some(name) = f.strip_suffix(".fba") else { continue };
            let has = |ext: &str| files.iter().any(|x| *x == format!("{name}.recon.{ext}"));
            let (fap, bap) = (has("fap"), has("bap"));
            if !fap && !bap {
                return Err(SuiteError::NoExpected { path: d.join(f), name: name.to_string() });
            }
            check_unique(&mut seen, name, &d)?;
            out.push(SuiteStream {
                name: name.to_string(),
                fba: d.join(f),
                expected_fap: fap.then(|| d.join(format!("{name}.recon.fap"))),
                expected_bap: bap.then(|| d.join(format!("{name}.recon.bap"))),
                features: manifest_features(&manifest, name),
            });
        }
    }
    if out.is_empty() {
        return Err(SuiteError::Empty(dir.to_path_buf(), "NAME.fba stream"));
    }
    Ok(out)
}

/// The encoder inputs of a folder (and the folders its manifest includes): every `NAME.fap`
/// and `NAME.bap` that is not an expected output (`NAME.recon.*`), paired by name.
pub fn load_inputs(dir: &Path) -> Result<Vec<EncoderInput>, SuiteError> {
    let mut out = Vec::new();
    let mut seen = BTreeMap::new();
    for (d, manifest) in folders(dir)? {
        let files = names(&d)?;
        let mut stems: BTreeSet<&str> = BTreeSet::new();
        for f in &files {
            if let Some(s) = f.strip_suffix(".fap").or_else(|| f.strip_suffix(".bap")) {
                if !s.ends_with(".recon") {
                    stems.insert(s);
                }
            }
        }
        for name in stems {
            let has = |ext: &str| files.iter().any(|x| *x == format!("{name}.{ext}"));
            check_unique(&mut seen, name, &d)?;
            out.push(EncoderInput {
                name: name.to_string(),
                fap: has("fap").then(|| d.join(format!("{name}.fap"))),
                bap: has("bap").then(|| d.join(format!("{name}.bap"))),
                features: manifest_features(&manifest, name),
            });
        }
    }
    if out.is_empty() {
        return Err(SuiteError::Empty(dir.to_path_buf(), "NAME.fap / NAME.bap input"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_manifest_include_and_checksums() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        for (d, f) in [(&a, "x.fba"), (&a, "x.recon.fap"), (&a, "x.fap"), (&b, "y.fba"), (&b, "y.recon.bap")] {
            std::fs::write(d.join(f), f).unwrap();
        }
        std::fs::write(b.join("y.bap"), "y").unwrap();
        std::fs::write(b.join("y.fap"), "y").unwrap();
        let m = serde_json::json!({ "include": ["../b"], "streams": [
            { "name": "x", "features": ["f1"], "sha256": { "x.fba": sha256_hex(b"x.fba") } } ] });
        std::fs::write(a.join(MANIFEST), m.to_string()).unwrap();
        let s = load_streams(&a).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].name.as_str(), s[0].features.clone()), ("x", Some(vec!["f1".to_string()])));
        assert!(s[0].expected_fap.is_some() && s[0].expected_bap.is_none());
        assert!(s[1].expected_bap.is_some() && s[1].features.is_none());
        let i = load_inputs(&a).unwrap();
        assert_eq!(i.len(), 2);
        assert!(i[1].fap.is_some() && i[1].bap.is_some());
        // A changed file.
        std::fs::write(a.join("x.fba"), "changed").unwrap();
        assert!(matches!(load_streams(&a), Err(SuiteError::Checksum { .. })));
        // No expected output.
        std::fs::write(b.join("z.fba"), "z").unwrap();
        assert!(matches!(load_streams(&b), Err(SuiteError::NoExpected { .. })));
        assert!(matches!(load_streams(&dir.path().join("none")), Err(SuiteError::Folder { .. })));
        std::fs::write(b.join(MANIFEST), "{ nope").unwrap();
        assert!(matches!(load_streams(&b), Err(SuiteError::Manifest { .. })));
    }
}

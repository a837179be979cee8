//! `fba vectors generate`: a reproducible suite that exercises the syntax elements the codec
//! writes (cases in [`super::cases`]). Each case gives `NAME.fba`, its expected output
//! `NAME.recon.fap` / `NAME.recon.bap` (what a conforming decoder reconstructs: the encoder's
//! closed-loop reconstruction, which our decoder reproduces), the inputs `NAME.fap` / `NAME.bap`
//! (for the encoder check) and a `manifest.json` entry with its features and sha256 sums.
//! The same seed gives the same bytes.

use std::collections::BTreeMap;
use std::path::Path;

use super::cases::{cases, long_case, Case};
use super::features::stream_features;
use super::sha256::sha256_hex;
use super::suite::{Manifest, ManifestEntry, MANIFEST};
use crate::bitstream::{encode_fba, encode_fba_controlled, EncodeError};

/// Why generation failed.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// A case did not encode (a bug of the case table or the encoder).
    #[error("case {name}: {source}")]
    Encode {
        /// Case name.
        name: String,
        /// The encoder's error.
        source: Box<EncodeError>,
    },
    /// Writing failed.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    /// The manifest did not serialise.
    #[error("manifest: {0}")]
    Json(#[from] serde_json::Error),
}

/// Files as (file name, bytes).
pub type Files = Vec<(String, Vec<u8>)>;

/// The files of one case: (file name, bytes), and its manifest entry.
pub fn case_files(case: &Case) -> Result<(Files, ManifestEntry), GenerateError> {
    let enc = (if case.controls.is_empty() {
        encode_fba(case.face.as_ref(), case.body.as_ref(), &case.settings)
    } else {
        encode_fba_controlled::<crate::bitstream::model::FenwickModel>(
            case.face.as_ref(),
            case.body.as_ref(),
            &case.settings,
            &case.controls,
        )
    })
    .map_err(|e| GenerateError::Encode { name: case.name.clone(), source: Box::new(e) })?;
    let mut files = vec![(format!("{}.fba", case.name), enc.bytes.clone())];
    if let Some(face) = &case.face {
        let mut rec = enc.reconstruction.clone();
        rec.name.clone_from(&case.name);
        files.push((format!("{}.recon.fap", case.name), crate::fap::file::write_fap(&rec).into_bytes()));
        files.push((format!("{}.fap", case.name), crate::fap::file::write_fap(face).into_bytes()));
    }
    if let Some(body) = &case.body {
        if let Some(mut rec) = enc.body_reconstruction.clone() {
            rec.name.clone_from(&case.name);
            files.push((format!("{}.recon.bap", case.name), crate::bap::file::write_bap(&rec).into_bytes()));
        }
        files.push((format!("{}.bap", case.name), crate::bap::file::write_bap(body).into_bytes()));
    }
    let mut features = stream_features(&enc.bytes);
    features.extend(case.features.iter().map(|f| f.to_string()));
    features.sort();
    features.dedup();
    let sha256: BTreeMap<String, String> = files.iter().map(|(n, b)| (n.clone(), sha256_hex(b))).collect();
    Ok((files, ManifestEntry { name: case.name.clone(), features, sha256 }))
}

/// Every file of the suite for `seed`, the manifest last (`include` recorded in it); `long`
/// adds the long stream that rescales the models ([`long_case`]).
pub fn suite_files(seed: u64, include: &[String], long: bool) -> Result<Vec<(String, Vec<u8>)>, GenerateError> {
    let mut files = Vec::new();
    let mut manifest = Manifest {
        suite: "fba-generated".into(),
        generator: format!("fba vectors generate --seed {seed}{}", if long { " --long" } else { "" }),
        include: include.to_vec(),
        streams: Vec::new(),
    };
    let mut all = cases(seed);
    if long {
        all.push(long_case(seed));
    }
    for case in all {
        let (f, entry) = case_files(&case)?;
        files.extend(f);
        manifest.streams.push(entry);
    }
    let text = serde_json::to_string_pretty(&manifest)? + "\n";
    files.push((MANIFEST.to_string(), text.into_bytes()));
    Ok(files)
}

/// Write the suite into `out` (created when missing); returns the files written.
pub fn generate(out: &Path, seed: u64, include: &[String], long: bool) -> Result<Vec<(String, usize)>, GenerateError> {
    let files = suite_files(seed, include, long)?;
    std::fs::create_dir_all(out).map_err(|e| crate::io::IoError::new(out, "creating", e))?;
    let mut written = Vec::new();
    for (name, bytes) in &files {
        crate::io::write_atomic(&out.join(name), bytes)?;
        written.push((name.clone(), bytes.len()));
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitstream::{decode, DecoderOptions};

    /// Every case encodes, our decoder reproduces its expected output, and its declared
    /// features are really in the stream.
    #[test]
    fn cases_decode_to_their_expected_outputs() {
        for case in cases(1) {
            let (files, entry) = case_files(&case).unwrap();
            let fba = &files[0].1;
            let out = decode(fba, &DecoderOptions { strict: true, resync: false, ..DecoderOptions::default() });
            assert_eq!(out.error, None, "{}", case.name);
            for (name, bytes) in &files {
                if name.ends_with(".recon.fap") {
                    let mut s = out.sequence.clone();
                    s.name.clone_from(&case.name);
                    assert_eq!(crate::fap::file::write_fap(&s).as_bytes(), &bytes[..], "{name}");
                }
                if name.ends_with(".recon.bap") {
                    let mut s = out.body.clone();
                    s.name.clone_from(&case.name);
                    assert_eq!(crate::bap::file::write_bap(&s).as_bytes(), &bytes[..], "{name}");
                }
            }
            for want in case.expect {
                assert!(entry.features.iter().any(|f| f == want), "{}: {want} not in {:?}", case.name, entry.features);
            }
        }
    }

    #[test]
    fn seeds_are_reproducible_and_differ() {
        let a = suite_files(7, &[], false).unwrap();
        assert_eq!(a, suite_files(7, &[], false).unwrap());
        assert_ne!(a, suite_files(8, &[], false).unwrap());
    }
}

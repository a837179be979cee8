//! Interoperability: every face vector in `tests/vectors/fba/` decodes to its `.recon.fap`
//! exactly, and encoding `fap/NAME.fap` with the vector's settings reproduces the `.fba` byte
//! for byte (README there).

use fba::bitstream::{decode, decode_with, encode, model::LinearModel, DecoderOptions, EncoderSettings};
use fba::fap::file::read_fap_file;
use fba::fap::FapSequence;

mod common;
use common::{face_vectors as vectors, vector_dir as dir};

fn assert_same_frames(got: &FapSequence, want: &FapSequence, what: &str) {
    assert_eq!(got.frames.len(), want.frames.len(), "{what}: frame count");
    for (k, (g, w)) in got.frames.iter().zip(&want.frames).enumerate() {
        assert_eq!(g.number, w.number, "{what}: frame {k} number");
        assert_eq!(g.mask, w.mask, "{what}: frame {k} mask");
        for i in 2..68 {
            if w.mask[i] {
                assert_eq!(g.values[i], w.values[i], "{what}: frame {k} FAP {}", i + 1);
            }
        }
        if w.mask[0] {
            assert_eq!(g.viseme, w.viseme, "{what}: frame {k} viseme");
        }
        if w.mask[1] {
            assert_eq!(g.expression, w.expression, "{what}: frame {k} expression");
        }
    }
}

#[test]
fn every_vector_decodes_to_its_reconstruction() {
    for (stem, _, _, _) in vectors() {
        let bytes = std::fs::read(dir().join(format!("{stem}.fba"))).unwrap();
        let out = decode(&bytes, &DecoderOptions::default());
        assert!(out.error.is_none(), "{stem}: {:?}", out.error);
        assert_eq!(out.end_bit, Some(bytes.len() as u64 * 8 - 32), "{stem}: end code position");
        let want = read_fap_file(dir().join(format!("{stem}.recon.fap"))).unwrap().sequence;
        assert_same_frames(&out.sequence, &want, &stem);
        assert_eq!(out.sequence.frame_rate, 25.0);
        assert!(out.warnings.is_empty(), "{stem}: {:?}", out.warnings);
        // The linear reference model decodes identically.
        let lin = decode_with::<LinearModel>(&bytes, &DecoderOptions::default());
        assert_eq!(lin.sequence, out.sequence, "{stem}: linear model");
    }
}

#[test]
fn every_vector_is_reproduced_byte_for_byte() {
    for (stem, input, q, ip) in vectors() {
        let expected = std::fs::read(dir().join(format!("{stem}.fba"))).unwrap();
        let seq = read_fap_file(dir().join(format!("fap/{input}.fap"))).unwrap().sequence;
        let settings = EncoderSettings { fap_quant: q, intra_period: ip, ..EncoderSettings::default() };
        let enc = encode(&seq, &settings).unwrap_or_else(|e| panic!("{stem}: {e}"));
        assert!(enc.stats.hazards.is_empty(), "{stem}: {:?}", enc.stats.hazards);
        assert!(enc.stats.start_codes_inserted.is_empty() && enc.stats.forced_intra.is_empty(), "{stem}");
        if enc.bytes != expected {
            let first = enc.bytes.iter().zip(&expected).position(|(a, b)| a != b);
            panic!(
                "{stem}: {} bytes vs {} expected, first difference at byte {first:?}",
                enc.bytes.len(),
                expected.len()
            );
        }
        let want = read_fap_file(dir().join(format!("{stem}.recon.fap"))).unwrap().sequence;
        assert_same_frames(&enc.reconstruction, &want, &stem);
    }
}

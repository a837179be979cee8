// Shared by `fuzz_targets/codec_roundtrip.rs` and `tests/fuzz_replay_reliab.rs` (via `include!`).
//
// Property: for any FAP sequence the encoder accepts, the tolerant decoder (VQ-14 corrected
// rewind) yields exactly the reconstruction the encoder reports, with no error; when the encoder
// reports no hazard, the default (visage-like) decoder does too; re-encoding the reconstruction
// with the same settings is a fixed point (quantisation is idempotent).
//
// Hazards are segment ends whose trailing zeros, with the bits after them, make a visage decoder
// see a stuffing violation (VQ-14, e.g. a segment ending in zeros right before a plane start
// code). The spec's policy is to detect and report them; the encoder avoids what it can (start
// code, forced I frame) and lists the rest in `stats.hazards`. Found by this target on
// 2026-12-15 (`regressions/crash-c0dd…`): an I frame whose fap segment ends in 13 zeros before
// the next frame's start code.

/// Build a FAP sequence and encoder settings from fuzz bytes.
pub fn seq_from_bytes(data: &[u8]) -> (fba::fap::FapSequence, fba::bitstream::EncoderSettings) {
    use fba::bitstream::{EncoderSettings, RangeChoice};
    use fba::fap::{FapFrame, FapSequence};
    let mut it = data.iter().copied();
    let mut next = move || it.next().unwrap_or(0);
    let s0 = next();
    let s1 = next();
    let settings = EncoderSettings {
        fap_quant: s0 % 32,
        intra_period: usize::from(s1 % 8),
        plane_start_codes: s0 & 0x20 != 0,
        frequency_offset: s0 & 0x40 != 0,
        auto_widen: s0 & 0x80 == 0,
        ranges: RangeChoice::Fixed(if s1 & 0x80 == 0 { 31 } else { (s1 >> 3) & 31 }),
        skips_from_numbers: s1 & 0x04 != 0,
        ..EncoderSettings::default()
    };
    let rate = f64::from(next() % 61);
    let mut seq = FapSequence::new("fuzz", rate);
    let frames = usize::from(next() % 24) + 1;
    let mut number = 0u32;
    let mut mask = [false; fba::fap::NUM_FAPS];
    for _ in 0..frames {
        let ctl = next();
        if ctl & 1 != 0 || seq.frames.is_empty() {
            for chunk in 0..9 {
                let b = next();
                for bit in 0..8 {
                    if let Some(m) = mask.get_mut(chunk * 8 + bit) {
                        *m = b & (1 << bit) != 0;
                    }
                }
            }
        }
        number = number.saturating_add(1 + u32::from(ctl >> 6));
        let mut f = FapFrame::new(number);
        for (i, &m) in mask.iter().enumerate() {
            if !m {
                continue;
            }
            match i {
                0 => {
                    f.mask[0] = true;
                    f.viseme.select1 = next() % 15;
                    f.viseme.select2 = next() % 15;
                    f.viseme.blend = next() % 64;
                    f.viseme.def = next() & 1 != 0;
                }
                1 => {
                    f.mask[1] = true;
                    f.expression.select1 = next() % 7;
                    f.expression.intensity1 = next() % 64;
                    f.expression.select2 = next() % 7;
                    f.expression.intensity2 = next() % 64;
                    let b = next();
                    f.expression.init_face = b & 1 != 0;
                    f.expression.def = b & 2 != 0;
                }
                _ => {
                    let v = i32::from(next() as i8) % 51;
                    f.set(i as u8 + 1, v);
                }
            }
        }
        seq.frames.push(f);
    }
    (seq, settings)
}

pub fn check(data: &[u8]) {
    use fba::bitstream::{decode, encode, DecoderOptions};
    let (seq, settings) = seq_from_bytes(data);
    let Ok(enc) = encode(&seq, &settings) else { return };
    let tolerant = DecoderOptions { rewind: fba::bitstream::arith::Rewind::Tolerant, ..DecoderOptions::default() };
    let out = decode(&enc.bytes, &tolerant);
    assert!(out.error.is_none(), "tolerant decoder rejects the encoder's stream: {:?}", out.error);
    assert!(out.resyncs.is_empty(), "tolerant decoder resynchronised: {:?}", out.resyncs);
    assert_eq!(out.sequence.frames, enc.reconstruction.frames, "decode(encode(s)) != reported reconstruction");
    let visage = decode(&enc.bytes, &DecoderOptions::default());
    if enc.stats.hazards.is_empty() {
        assert!(visage.error.is_none() && visage.resyncs.is_empty(), "no hazard reported, yet {:?}", visage.resyncs);
        assert_eq!(visage.sequence.frames, enc.reconstruction.frames, "no hazard reported, yet frames differ");
    } else {
        // A reported hazard must show as an error or a resynchronisation, never as other values.
        let damaged = visage.error.is_some() || !visage.resyncs.is_empty();
        assert!(damaged || visage.sequence.frames == enc.reconstruction.frames, "hazard misread silently");
    }
    let again = encode(&enc.reconstruction, &settings);
    let again = match again {
        Ok(a) => a,
        Err(e) => panic!("the encoder refuses its own reconstruction: {e}"),
    };
    assert_eq!(again.reconstruction.frames, enc.reconstruction.frames, "quantisation is not idempotent");
}

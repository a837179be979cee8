//! `fba encode IN.fap --max-error E | --bitrate B`: argument conversion for rate control;
//! the work is [`crate::bitstream::rate`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::encode::EncodeArgs;
use crate::bap::BapSequence;
use crate::bitstream::rate::{self, BitrateRequest, ErrorLimits, RateRequest, SearchSpace};
use crate::bitstream::{EncoderSettings, RangeChoice};
use crate::fap::FapSequence;

/// Rate-control switches of `fba encode`.
#[derive(Debug, Args)]
pub struct RateArgs {
    /// Every input value decodes within E of the input on held values (FAPU, 1e-5 rad for
    /// angles, BAP units for --bap input; FAPs 1-2 stay exact unless --error-file says).
    #[arg(long, value_name = "E")]
    pub max_error: Option<i64>,
    /// Per-group / per-FAP / per-BAP limits (lines `default E`, `group G E`, `fap N E`,
    /// `viseme E`, `expression E`, `bap N E`, `bapgroup G E`); unlisted ones take --max-error (or 0).
    #[arg(long, value_name = "FILE")]
    pub error_file: Option<PathBuf>,
    /// Fit this rate in kbit/s: the smallest uniform max error that does.
    #[arg(long, value_name = "KBIT_S")]
    pub bitrate: Option<f64>,
    /// With --bitrate: window in seconds; the buffer holds bitrate × window kbit.
    #[arg(long, default_value_t = 1.0, value_name = "SECONDS")]
    pub window: f64,
    /// At most this many frames between I frames (random access).
    #[arg(long, value_name = "FRAMES")]
    pub seek_interval: Option<usize>,
    /// Write what rate control chose as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

impl RateArgs {
    /// Rate control was asked for.
    pub fn active(&self) -> bool {
        self.max_error.is_some() || self.bitrate.is_some() || self.error_file.is_some()
    }
}

/// Run rate control.
pub fn run(
    a: &EncodeArgs,
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let r = &a.rate;
    let plain = super::encode::settings(a)?;
    let settings = EncoderSettings {
        ranges: if a.ranges.is_some() { plain.ranges } else { RangeChoice::Tightest },
        ..plain.clone()
    };
    let e = r.max_error.unwrap_or(0);
    if e < 0 || e > i64::from(rate::limits::MAX_LIMIT as i32) {
        return Err(format!("--max-error {e}: the limit must be in 0..={}", rate::limits::MAX_LIMIT).into());
    }
    let e = e as i32;
    if r.bitrate.is_some() && (r.max_error.is_some() || r.error_file.is_some()) {
        return Err("--bitrate chooses the max error: give it without --max-error / --error-file".into());
    }
    let limits = match &r.error_file {
        Some(p) => ErrorLimits::read(p, e)?,
        None => ErrorLimits::uniform(e),
    };
    let mut fixed = Vec::new();
    if face.is_some() {
        fixed.push(a.quant);
    }
    if body.is_some() {
        fixed.push(a.bap_quant);
    }
    let space = SearchSpace {
        seek_interval: r.seek_interval.filter(|&s| s > 0),
        fixed_quant: fixed,
        segment_lengths: if a.intra_period > 0 { vec![a.intra_period] } else { Vec::new() },
        ..SearchSpace::default()
    };
    let mut req = RateRequest { limits, space, ..RateRequest::uniform(e, &plain) };
    let mut bitrate_note = None;
    let out = match r.bitrate {
        Some(b) => {
            req.baselines.clear();
            let res = rate::encode_bitrate(
                face,
                body,
                &settings,
                &BitrateRequest { kbit_per_s: b, window_s: r.window, base: req },
            )?;
            bitrate_note = Some(format!(
                "bitrate {b} kbit/s, window {} s, buffer {} bits: smallest max error that fits {} ({} probes); \
                 fullest window {} bits",
                r.window,
                res.buffer_bits,
                res.max_error_limit,
                res.probes.len(),
                res.peak_window_bits
            ));
            res.stream
        }
        None => rate::encode_max_error(face, body, &settings, &req)?,
    };
    for w in &out.report.warnings {
        eprintln!("fba: warning: {w}");
    }
    // The stream and the JSON report are written together: both or neither.
    let mut outputs = crate::io::OutputSet::new();
    if let Some(p) = &a.output {
        outputs.add(p, &out.encoded.bytes)?;
    }
    let mut stdout_report = None;
    if let Some(j) = &r.json {
        let mut v = serde_json::to_value(&out.report)?;
        if let (Some(n), Some(obj)) = (&bitrate_note, v.as_object_mut()) {
            obj.insert("bitrate".into(), serde_json::Value::String(n.clone()));
        }
        stdout_report = crate::cli::json::add(&mut outputs, j, &serde_json::to_string_pretty(&v)?)?;
    }
    outputs.commit()?;
    if let Some(text) = stdout_report {
        crate::cli::stdout::write_or_exit(&text);
    } else if crate::cli::json::text_wanted(r.json.as_deref()) {
        if let Some(n) = &bitrate_note {
            sayln!("{n}");
        }
        if a.stats {
            crate::cli::stdout::write_or_exit(&out.report.text());
        } else {
            sayln!(
                "{} bits ({} bytes), {:.3} kbit/s, {} of {} frames sent, max error {}",
                out.report.bits,
                out.report.bytes,
                out.report.kbit_per_s,
                out.report.sent_frames,
                out.report.input_frames,
                out.report.max_error
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

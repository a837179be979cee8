//! `fba encode [IN.fap] [--bap IN.bap] [--epf RUN.epf] -o OUT.fba`: argument conversion only;
//! the work is [`crate::bitstream::encode()`] (or [`crate::bitstream::epf`] with `--epf`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::bitstream::{self, EncoderSettings, HazardPolicy, MaskTypeChoice, RangeChoice};

/// Arguments of `fba encode`.
#[derive(Debug, Args)]
pub struct EncodeArgs {
    /// Input `.fap` file (face part; optional with --bap).
    pub input: Option<PathBuf>,
    /// Input `.bap` file (body part).
    #[arg(long)]
    pub bap: Option<PathBuf>,
    /// bap_quant 0–31 (index into bap_pred_scale; 0 = no quantisation).
    /// (Default 1; chosen per segment by --max-error.)
    #[arg(long)]
    pub bap_quant: Option<u8>,
    /// Output `.fba` stream (optional with --max-error / --bitrate: then only measured).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// fap_quant 0–31 (0 = no quantisation; default 1, chosen per segment by --max-error).
    #[arg(long)]
    pub quant: Option<u8>,
    /// I frame every P frames (0 = only at frame 0 and on mask changes).
    #[arg(long, default_value_t = 0)]
    pub intra_period: usize,
    /// Frame rate to signal (default: the .fap header's).
    #[arg(long)]
    pub frame_rate: Option<f64>,
    /// Range code 0–31 for every masked FAP, or "tight" for the smallest codes that fit.
    /// (Default 31; "tight" with --max-error / --bitrate.)
    #[arg(long)]
    pub ranges: Option<String>,
    /// Widen a range code when a value needs it instead of failing.
    #[arg(long)]
    pub auto_widen: bool,
    /// Refuse a P-frame difference that even range code 31 cannot carry, instead of coding
    /// that frame as an I frame.
    #[arg(long)]
    pub no_intra_fallback: bool,
    /// Group mask types.
    #[arg(long, value_enum, default_value_t = MaskTypesArg::Compact)]
    pub mask_types: MaskTypesArg,
    /// Plane start code before every frame (VQ-1).
    #[arg(long)]
    pub plane_start_codes: bool,
    /// What to do about streams a visage decoder would misread (VQ-14, VQ-28).
    #[arg(long, value_enum, default_value_t = HazardsArg::Avoid)]
    pub hazards: HazardsArg,
    /// Encoder parameter file: frame selection, I/P, masks, quantisers, ranges and timing per
    /// frame (§8.2). It overrides --quant, --bap-quant, --intra-period, --frame-rate and
    /// --ranges.
    #[arg(long)]
    pub epf: Option<PathBuf>,
    /// Print statistics.
    #[arg(long)]
    pub stats: bool,
    /// Rate control options (--max-error, --bitrate, ...).
    #[command(flatten)]
    pub rate: super::encode_rate::RateArgs,
}

/// `--mask-types`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MaskTypesArg {
    /// 3 for full groups, 0 for empty, else 1.
    Compact,
    /// 1 with explicit bits for every non-empty group.
    Explicit,
}

/// `--hazards`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum HazardsArg {
    /// Insert plane start codes or I frames where needed.
    Avoid,
    /// Only report.
    Report,
    /// Fail.
    Refuse,
}

/// Run `fba encode`.
pub fn run(a: EncodeArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let face = match &a.input {
        Some(p) => {
            let file = crate::fap::file::read_fap_file_with(p, &limits.read_options())?;
            for w in &file.warnings {
                eprintln!("fba: warning: {}: {w}", p.display());
            }
            Some(file.sequence)
        }
        None => None,
    };
    let body = match &a.bap {
        Some(p) => {
            let file = crate::bap::file::read_bap_file_with(p, &limits.read_options())?;
            for w in &file.warnings {
                eprintln!("fba: warning: {}: {w}", p.display());
            }
            Some(file.sequence)
        }
        None => None,
    };
    if face.is_none() && body.is_none() {
        return Err("give a .fap input, a --bap input, or both".into());
    }
    if a.rate.active() && a.epf.is_none() {
        return super::encode_rate::run(&a, face.as_ref(), body.as_ref());
    }
    if a.rate.active() {
        eprintln!("fba: warning: --epf overrides --max-error / --bitrate: encoding as the EPF file says");
    }
    let Some(output) = &a.output else {
        return Err("give the output stream with -o OUT.fba".into());
    };
    let settings = settings(&a)?;
    let enc = match &a.epf {
        Some(p) => {
            let epf = crate::stream::epf::read_epf_file_with(p, &limits.epf_options())?;
            for w in &epf.warnings {
                eprintln!("fba: warning: {}: {w}", p.display());
            }
            bitstream::encode_epf(&epf, face.as_ref(), body.as_ref(), &settings)
                .map_err(|e| format!("{}: {e}", p.display()))?
        }
        None => bitstream::encode_fba(face.as_ref(), body.as_ref(), &settings)?,
    };
    for w in &enc.stats.warnings {
        eprintln!("fba: warning: {w}");
    }
    crate::io::write_atomic(output, &enc.bytes)?;
    if a.stats {
        let s = &enc.stats;
        sayln!(
            "{} frames ({} I), {} bytes, {:.1} bits/frame, {} stuffing bits, start codes inserted {:?}, forced I {:?}",
            s.frames,
            s.intra_frames,
            enc.bytes.len(),
            s.bits as f64 / s.frames.max(1) as f64,
            s.stuffing_bits,
            s.start_codes_inserted,
            s.forced_intra
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The encoder settings of the switches (`--quant` 1 when not given).
pub fn settings(a: &EncodeArgs) -> Result<EncoderSettings, Box<dyn std::error::Error>> {
    let ranges = match a.ranges.as_deref().unwrap_or("31") {
        "tight" => RangeChoice::Tightest,
        c => RangeChoice::Fixed(c.parse().map_err(|_| format!("--ranges: '{c}' is neither 0..=31 nor 'tight'"))?),
    };
    Ok(EncoderSettings {
        fap_quant: a.quant.unwrap_or(1),
        bap_quant: a.bap_quant.unwrap_or(1),
        intra_period: a.intra_period,
        frame_rate: a.frame_rate,
        ranges,
        auto_widen: a.auto_widen,
        intra_fallback: !a.no_intra_fallback,
        mask_types: match a.mask_types {
            MaskTypesArg::Compact => MaskTypeChoice::Compact,
            MaskTypesArg::Explicit => MaskTypeChoice::Explicit,
        },
        plane_start_codes: a.plane_start_codes,
        hazards: match a.hazards {
            HazardsArg::Avoid => HazardPolicy::Avoid,
            HazardsArg::Report => HazardPolicy::Report,
            HazardsArg::Refuse => HazardPolicy::Refuse,
        },
        ..EncoderSettings::default()
    })
}

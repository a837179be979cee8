//! `fba demo`: the whole pipeline on the bundled samples, as a newcomer's first run.
//!
//! photo (`samples/photos/astronaut.png`) --estimate--> one FAP frame (the expression)
//! --blend--> neutral -> expression -> neutral animation (the seed's intermediate
//! expressions) --encode--> `.fba` --decode--> FAPs (checked against the encoder's
//! reconstruction, bit for bit) --animate + render--> GIF and PNG frames on the sample human
//! (`samples/human.wrl`), and a GIF on the second sample, the mask (`samples/avatar.wrl`)
//! --export--> glTF binary and VRML97 animation (the human).
//!
//! Every step reports what it wrote and how long it took; the CLI prints the report.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::animate::Interpolation;
use crate::bap::BapSequence;
use crate::bitstream::{self, DecoderOptions, EncoderSettings};
use crate::body::{body_from_scene, Body, Conventions};
use crate::estimate::faps::{FapOptions, LipContours};
use crate::estimate::sequence::{build_sequence, locate_file, SequenceOptions};
use crate::estimate::{Estimator, EstimatorOptions};
use crate::export::gltf::GltfOptions;
use crate::export::gltf_skin::skinned_glb_bytes;
use crate::export::vrml_anim::{write_vrml_animation, VrmlAnimOptions};
use crate::face::load::{avatar_from_scene, LoadError};
use crate::face::Avatar;
use crate::fap::file::write_fap_file;
use crate::fap::ops::{blend, BlendMissing};
use crate::fap::{FapFrame, FapSequence};
use crate::render::output::OutputKind;
use crate::render::play::{play, PlayOptions, Progress};
use crate::render::play_body::{body_frames, play_body, BodyStream};

/// Where the demo reads its inputs and writes its outputs.
#[derive(Clone, Debug)]
pub struct DemoOptions {
    /// Folder with `photos/astronaut.png`, `human.wrl` and `avatar.wrl`.
    pub samples: PathBuf,
    /// Output folder (created if missing).
    pub out_dir: PathBuf,
    /// Picture size.
    pub width: u32,
    /// Picture height.
    pub height: u32,
    /// Frames of each ramp (neutral -> expression, expression -> neutral).
    pub ramp_frames: u32,
    /// Frames the full expression is held.
    pub hold_frames: u32,
    /// Animation frame rate.
    pub fps: f64,
    /// Bounds of the VRML97 parser for the sample avatars.
    pub vrml_limits: crate::vrml::ParseLimits,
}

impl Default for DemoOptions {
    fn default() -> Self {
        DemoOptions {
            samples: PathBuf::from("samples"),
            out_dir: PathBuf::from("out/demo"),
            width: 480,
            height: 480,
            ramp_frames: 12,
            hold_frames: 10,
            fps: 25.0,
            vrml_limits: crate::vrml::ParseLimits::BUILT_IN,
        }
    }
}

/// One file the demo wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct WrittenFile {
    /// Path.
    pub path: PathBuf,
    /// Size in bytes (for a folder: the sum of its files).
    pub bytes: u64,
}

/// One step of the pipeline.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoStep {
    /// What was done.
    pub name: &'static str,
    /// Details for the user (one line each).
    pub notes: Vec<String>,
    /// Files written.
    pub files: Vec<WrittenFile>,
    /// Wall time in milliseconds.
    pub millis: f64,
}

/// What the demo did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DemoReport {
    /// Steps in order.
    pub steps: Vec<DemoStep>,
}

/// Why the demo stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// A bundled sample is missing (run from the repository root or pass `--samples`).
    #[error("sample file {0} not found (run from the repository root, or pass --samples DIR)")]
    MissingSample(PathBuf),
    /// Creating the output folder.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    /// Estimation.
    #[error("estimate: {0}")]
    Estimate(#[from] crate::estimate::EstimateError),
    /// No FAP frame came out of the photo.
    #[error("estimate: {photo}: {reason}")]
    NoFrame {
        /// Photo.
        photo: PathBuf,
        /// What the estimator said.
        reason: String,
    },
    /// `.fap` writing.
    #[error("fap file: {0}")]
    FapFile(#[from] crate::fap::file::FapFileError),
    /// Encoding.
    #[error("encode: {0}")]
    Encode(#[from] crate::bitstream::EncodeError),
    /// Decoding failed or disagreed with the encoder.
    #[error("round trip: {0}")]
    RoundTrip(String),
    /// Loading the avatar.
    #[error("avatar: {0}")]
    Avatar(#[from] crate::face::load::LoadError),
    /// The sample human's H-Anim body is missing or invalid.
    #[error("{}: body: {reason}", path.display())]
    Body {
        /// Avatar file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Playing.
    #[error("play: {0}")]
    Play(#[from] crate::render::play::PlayError),
    /// Exporting.
    #[error("export: {0}")]
    Export(#[from] crate::export::ExportError),
    /// Output kind.
    #[error("output: {0}")]
    Output(#[from] crate::render::output::OutputError),
}

/// Run the demo. `progress` is called with (done, total) while frames are rendered.
pub fn run(opts: &DemoOptions, progress: Progress<'_>) -> Result<DemoReport, DemoError> {
    let photo = opts.samples.join("photos").join("astronaut.png");
    let human_path = opts.samples.join("human.wrl");
    let avatar_path = opts.samples.join("avatar.wrl");
    for p in [&photo, &human_path, &avatar_path] {
        if !p.is_file() {
            return Err(DemoError::MissingSample(p.clone()));
        }
    }
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|e| crate::io::IoError::new(&opts.out_dir, "cannot create folder", e))?;
    let out = |name: &str| opts.out_dir.join(name);
    let mut report = DemoReport::default();

    // 1. Photo -> feature points -> FAPs.
    let t = Instant::now();
    let estimator = Estimator::new(EstimatorOptions::default())?;
    let (located, loc, img) = locate_file(&estimator, &photo)?;
    let overlay = crate::estimate::overlay::draw(&img, &loc);
    crate::estimate::overlay::write_png(&overlay, &out("astronaut_overlay.png"))?;
    // Both lip contours: the human's inner-lip tables (4-13) and their outer twins (51-60)
    // carry half of each face unit (docs/human.md). The mask moves the same vertices at full
    // weight for both, so it gets the outer contour only (step 4).
    let fap_opts = FapOptions { lips: LipContours::Both, ..FapOptions::default() };
    let seq_opts = SequenceOptions {
        name: "astronaut".into(),
        frame_rate: opts.fps,
        faps: fap_opts,
        ..SequenceOptions::default()
    };
    let (estimated, points_report, failed) =
        build_sequence(None, vec![(photo.display().to_string(), Ok(located))], &seq_opts);
    let Some(expression) = estimated.frames.first().cloned().filter(|_| failed == 0) else {
        let reason = points_report.frames.first().map(|f| f.messages.join("; ")).unwrap_or_else(|| "no frame".into());
        return Err(DemoError::NoFrame { photo, reason });
    };
    crate::io::write_atomic(&out("astronaut_points.json"), points_report.to_json().as_bytes())?;
    write_fap_file(out("astronaut.fap"), &estimated)?;
    let mut notes = vec![format!(
        "{} feature points located, {} FAPs estimated (neutral face: canonical fit, no neutral photo)",
        points_report.frames.first().map(|f| f.points.len()).unwrap_or(0),
        expression.masked_count()
    )];
    notes.extend(strongest_faps(&expression, 6));
    report.steps.push(step(
        "estimate FAPs from samples/photos/astronaut.png",
        notes,
        &[out("astronaut.fap"), out("astronaut_points.json"), out("astronaut_overlay.png")],
        t,
    ));

    // 2. Intermediate expressions: neutral -> expression -> neutral, each FAP within the
    // human's tables (beyond their outer borders the engine extrapolates the face units).
    let t = Instant::now();
    let (avatar, body) = load_human(&human_path, &opts.vrml_limits)?;
    let (expression, limited) = clamp_to_tables(&expression, &avatar);
    let animation = expression_animation(&expression, opts);
    write_fap_file(out("expression.fap"), &animation)?;
    report.steps.push(step(
        "interpolate intermediate expressions (neutral -> expression -> neutral)",
        vec![
            format!("{} frames at {} fps", animation.frames.len(), opts.fps),
            format!("{limited} FAPs limited to the range of samples/human.wrl's tables"),
        ],
        &[out("expression.fap")],
        t,
    ));

    // 3. Encode, decode, check.
    let t = Instant::now();
    let settings = EncoderSettings { auto_widen: true, ..EncoderSettings::default() };
    let encoded = bitstream::encode(&animation, &settings)?;
    crate::io::write_atomic(&out("expression.fba"), &encoded.bytes)?;
    let decoded = bitstream::decode(&encoded.bytes, &DecoderOptions::default());
    if let Some(e) = &decoded.error {
        return Err(DemoError::RoundTrip(format!("decoder error: {e}")));
    }
    let same = decoded.sequence.frames.len() == encoded.reconstruction.frames.len()
        && decoded.sequence.frames.iter().zip(&encoded.reconstruction.frames).all(|(a, b)| {
            a.mask == b.mask && a.values == b.values && a.viseme == b.viseme && a.expression == b.expression
        });
    if !same {
        return Err(DemoError::RoundTrip("decoded FAPs differ from the encoder's reconstruction".into()));
    }
    let mut decoded_seq = decoded.sequence;
    decoded_seq.name = "expression (decoded)".into();
    write_fap_file(out("expression_decoded.fap"), &decoded_seq)?;
    let seconds = animation.frames.len() as f64 / opts.fps;
    let max_err = max_abs_error(&animation, &decoded_seq);
    report.steps.push(step(
        "encode to MPEG-4 FBA, decode, check the round trip",
        vec![
            format!(
                "{} bytes for {} frames: {:.0} bit/s at {} fps",
                encoded.bytes.len(),
                animation.frames.len(),
                encoded.bytes.len() as f64 * 8.0 / seconds,
                opts.fps
            ),
            format!(
                "decoded = encoder reconstruction for every frame; max |decoded - input| = {max_err} FAPU (fap_quant {})",
                settings.fap_quant
            ),
        ],
        &[out("expression.fba"), out("expression_decoded.fap")],
        t,
    ));

    // 4. Play on the sample human (through the body engine, so that the head FAPs turn the
    // head on the neck: the face tables' HEAD Transform holds the whole skin), then on the mask.
    let t = Instant::now();
    let mut play_opts = PlayOptions::default();
    play_opts.render.width = opts.width;
    play_opts.render.height = opts.height;
    let no_baps = BapSequence::new(decoded_seq.name.clone(), decoded_seq.frame_rate);
    let stream = BodyStream::face_only(&body, &decoded_seq, &no_baps, Conventions::default());
    play_body(&avatar, &stream, &OutputKind::from_path(&out("expression.gif"))?, &play_opts, progress)?;
    let mut peak = play_opts.clone();
    peak.png_frame = opts.ramp_frames as usize;
    play_body(&avatar, &stream, &OutputKind::from_path(&out("expression_peak.png"))?, &peak, &mut |_, _| {})?;
    let frames_dir = out("frames/");
    play_body(&avatar, &stream, &OutputKind::from_path(&frames_dir)?, &play_opts, &mut |_, _| {})?;
    report.steps.push(step(
        "play on samples/human.wrl (body engine, software renderer)",
        vec![format!("{}x{} pixels, {} frames", opts.width, opts.height, decoded_seq.frames.len())],
        &[out("expression.gif"), out("expression_peak.png"), frames_dir],
        t,
    ));
    let t = Instant::now();
    let mask = Avatar::load_with(&avatar_path, &opts.vrml_limits)?;
    let outer = outer_lips_only(&decoded_seq);
    play(&mask, &outer, &OutputKind::from_path(&out("mask_expression.gif"))?, &play_opts, &mut |_, _| {})?;
    play(&mask, &outer, &OutputKind::from_path(&out("mask_expression_peak.png"))?, &peak, &mut |_, _| {})?;
    report.steps.push(step(
        "play on the second sample, the mask samples/avatar.wrl (outer lip contour only)",
        vec![format!("{}x{} pixels, {} frames", opts.width, opts.height, outer.frames.len())],
        &[out("mask_expression.gif"), out("mask_expression_peak.png")],
        t,
    ));

    // 5. Exports.
    let t = Instant::now();
    let neutral_pose = crate::render::neutral_pose(&avatar);
    let frames = body_frames(&avatar, &stream, None, Interpolation::Linear, &mut |_, _| {})?;
    let gltf_opts = GltfOptions { animation_name: "fba".into(), ..GltfOptions::default() };
    let glb =
        skinned_glb_bytes(&avatar, &body, &frames.skin, &neutral_pose, &frames.faces, &frames.skeletons, &gltf_opts)?;
    crate::io::write_atomic(&out("expression.glb"), &glb)?;
    let poses = frames.into_skinned_poses();
    write_vrml_animation(&out("expression.wrl"), &avatar, &neutral_pose, &poses, &VrmlAnimOptions::default())?;
    report.steps.push(step(
        "export glTF 2.0 (skin, skeleton and face morph targets) and VRML97 (CoordinateInterpolator)",
        Vec::new(),
        &[out("expression.glb"), out("expression.wrl")],
        t,
    ));
    Ok(report)
}

/// The sample human and its H-Anim body, from one parse.
fn load_human(path: &Path, limits: &crate::vrml::ParseLimits) -> Result<(Avatar, Body), DemoError> {
    let bytes = crate::io::read_file(path)?;
    let name = path.display().to_string();
    let scene = crate::vrml::parse_with_limits(&bytes, &name, *limits).map_err(LoadError::from)?;
    let avatar = avatar_from_scene(&scene).map_err(|e| e.in_file(&name, &bytes))?;
    match body_from_scene(&scene) {
        Ok(Some(body)) => Ok((avatar, body)),
        Ok(None) => Err(DemoError::Body { path: path.to_path_buf(), reason: "no H-Anim Humanoid".into() }),
        Err(e) => Err(DemoError::Body { path: path.to_path_buf(), reason: e.to_string() }),
    }
}

/// The animation: `ramp` frames from neutral to the expression, `hold` frames of it, `ramp`
/// frames back. Neutral is the face with every FAP 0, so a blend keeps the expression's mask
/// and scales its values (the seed's intermediate expressions, linear in the weight).
pub fn expression_animation(expression: &FapFrame, opts: &DemoOptions) -> FapSequence {
    let neutral = FapFrame::new(0);
    let ramp = opts.ramp_frames.max(1);
    let mut weights = Vec::new();
    weights.extend((0..ramp).map(|i| f64::from(i) / f64::from(ramp)));
    weights.extend(std::iter::repeat_n(1.0, opts.hold_frames as usize + 1));
    weights.extend((0..ramp).rev().map(|i| f64::from(i) / f64::from(ramp)));
    let mut seq = FapSequence::new("fba demo: neutral -> astronaut -> neutral", opts.fps);
    for (n, w) in weights.into_iter().enumerate() {
        let mut f = blend(&neutral, expression, w, BlendMissing::Neutral);
        f.number = n as u32;
        seq.frames.push(f);
    }
    seq
}

/// `frame` with each FAP that has a mesh table on `avatar` limited to that table's outer
/// interval borders; also how many values changed.
pub fn clamp_to_tables(frame: &FapFrame, avatar: &Avatar) -> (FapFrame, usize) {
    let mut out = frame.clone();
    let mut changed = 0;
    for n in frame.masked() {
        let borders = avatar.tables.iter().filter(|t| t.fap_id == n).flat_map(|t| t.meshes.iter());
        let (lo, hi) = borders
            .filter_map(|m| Some((*m.interval_borders.first()?, *m.interval_borders.last()?)))
            .fold((i32::MAX, i32::MIN), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)));
        if let Some(v) = frame.get(n).filter(|_| lo <= hi) {
            let c = v.clamp(lo, hi);
            if c != v {
                out.set(n, c);
                changed += 1;
            }
        }
    }
    (out, changed)
}

/// The sequence without the inner-lip FAPs (4-13), for the mask (see step 1).
pub fn outer_lips_only(seq: &FapSequence) -> FapSequence {
    let mut out = seq.clone();
    for f in &mut out.frames {
        for n in 1..=crate::fap::NUM_FAPS as u8 {
            if !LipContours::Outer.keeps(n) {
                f.clear(n);
            }
        }
    }
    out
}

fn strongest_faps(frame: &FapFrame, count: usize) -> Vec<String> {
    let mut v: Vec<(u8, i32)> = frame.masked().filter_map(|n| Some((n, frame.get(n)?))).collect();
    v.sort_by_key(|&(_, x)| std::cmp::Reverse(x.unsigned_abs()));
    v.into_iter().take(count).map(|(n, x)| format!("  {} = {x}", crate::fap::frame::fap_label(n))).collect()
}

fn max_abs_error(a: &FapSequence, b: &FapSequence) -> i64 {
    a.frames
        .iter()
        .zip(&b.frames)
        .flat_map(|(x, y)| x.masked().filter_map(move |n| Some((i64::from(x.get(n)?) - i64::from(y.get(n)?)).abs())))
        .max()
        .unwrap_or(0)
}

fn step(name: &'static str, notes: Vec<String>, paths: &[PathBuf], t: Instant) -> DemoStep {
    DemoStep {
        name,
        notes,
        files: paths.iter().map(|p| WrittenFile { path: p.clone(), bytes: size_of(p) }).collect(),
        millis: t.elapsed().as_secs_f64() * 1000.0,
    }
}

fn size_of(path: &Path) -> u64 {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => std::fs::read_dir(path)
            .map(|rd| rd.flatten().filter_map(|e| e.metadata().ok()).map(|m| m.len()).sum())
            .unwrap_or(0),
        Ok(m) => m.len(),
        Err(_) => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn animation_ramps_up_holds_and_returns() {
        let mut e = FapFrame::new(0);
        e.set(3, 200);
        e.set(31, -100);
        let opts = DemoOptions { ramp_frames: 4, hold_frames: 2, ..DemoOptions::default() };
        let seq = expression_animation(&e, &opts);
        let jaw: Vec<i32> = seq.frames.iter().map(|f| f.get(3).unwrap_or(i32::MIN)).collect();
        assert_eq!(jaw, vec![0, 50, 100, 150, 200, 200, 200, 150, 100, 50, 0]);
        assert_eq!(seq.frames.last().and_then(|f| f.get(31)), Some(0));
        assert!(seq.frames.iter().enumerate().all(|(i, f)| f.number == i as u32));
    }
}

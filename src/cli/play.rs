//! `fba play`: render a FAP stream on an avatar to GIF / PNG / PNG folder / MP4, or two
//! streams side by side (`--compare`). Also the input loading and progress bar shared by
//! `fba render` and `fba export`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::Args;

use crate::bap::BapSequence;
use crate::body::{Body, Conventions};
use crate::face::Avatar;
use crate::fap::FapSequence;
use crate::render::camera::Framing;
use crate::render::output::OutputKind;
use crate::render::play::{self, PlayOptions};
use crate::render::play_body::{self, BodyStream};
use crate::render::{parse_size, texture, RenderOptions, View};
use crate::vrml::ParseLimits;

use super::limits::InputLimits;

/// Picture options shared by `play` and `render`.
#[derive(Debug, Args, Clone)]
pub struct PictureArgs {
    /// Picture size, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// Viewpoint: front or three-quarter.
    #[arg(long, default_value = "front")]
    pub view: View,
    /// Samples per pixel along each axis (1 = no anti-aliasing, up to 4).
    #[arg(long, default_value_t = 2)]
    pub supersample: u32,
}

impl PictureArgs {
    /// The renderer options.
    pub fn options(&self) -> Result<RenderOptions, Box<dyn std::error::Error>> {
        let (width, height) = parse_size(&self.size)?;
        Ok(RenderOptions { width, height, supersample: self.supersample, view: self.view, ..RenderOptions::default() })
    }
}

/// Arguments of `fba play`.
#[derive(Debug, Args)]
pub struct PlayArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// FAP stream: `.fba` bitstream or `.fap` text file.
    #[arg(required_unless_present = "compare")]
    pub input: Option<PathBuf>,
    /// Render two streams side by side (A left, B right) with the frame number.
    #[arg(long, num_args = 2, value_names = ["A", "B"], conflicts_with = "input")]
    pub compare: Option<Vec<PathBuf>>,
    /// Output: OUT.gif, OUT.png (one frame, see --frame), OUT.mp4 (needs ffmpeg) or DIR/.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output frame rate (default: the stream's).
    #[arg(long)]
    pub fps: Option<f64>,
    /// For PNG output: the output frame to write (0-based).
    #[arg(long, default_value_t = 0)]
    pub frame: usize,
    /// Picture options.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// What the camera frames: face or body (default: body when the stream has BAPs and the
    /// avatar a Humanoid, else face).
    #[arg(long)]
    pub framing: Option<Framing>,
    /// BAP conventions.
    #[command(flatten)]
    pub body: BodyArgs,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A progress bar on stderr that appears only when the work takes more than a second, and
/// never when stderr is not a terminal or `--quiet` is given.
pub struct Bar {
    bar: Option<indicatif::ProgressBar>,
    enabled: bool,
    start: Instant,
    label: &'static str,
}

impl Bar {
    /// A bar for `label` ("rendering", "posing" ...).
    pub fn new(label: &'static str, quiet: bool) -> Bar {
        Bar { bar: None, enabled: !quiet && std::io::stderr().is_terminal(), start: Instant::now(), label }
    }

    /// Report progress.
    pub fn update(&mut self, done: usize, total: usize) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.start.elapsed() > Duration::from_secs(1) && done < total {
            let bar = indicatif::ProgressBar::new(total as u64);
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} frames, {per_sec}, eta {eta}")
            {
                bar.set_style(style);
            }
            bar.set_message(self.label);
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
        }
    }

    /// Remove the bar.
    pub fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}

/// Load an avatar, warning about skipped shapes.
pub fn load_avatar(path: &Path, limits: &ParseLimits) -> Result<Avatar, Box<dyn std::error::Error>> {
    load_avatar_and_body(path, limits).map(|(a, _)| a)
}

/// Load an avatar and its H-Anim body (None when the file has no Humanoid), warning about
/// skipped shapes.
pub fn load_avatar_and_body(
    path: &Path,
    limits: &ParseLimits,
) -> Result<(Avatar, Option<Body>), Box<dyn std::error::Error>> {
    let bytes = crate::io::read_file(path)?;
    let name = path.display().to_string();
    let scene = crate::vrml::parse_with_limits(&bytes, &name, *limits)?;
    let (avatar, report) =
        crate::face::load::avatar_from_scene_with_report(&scene).map_err(|e| e.in_file(&name, &bytes))?;
    let body = crate::body::body_from_scene(&scene).map_err(|e| format!("{name}: {e}"))?;
    if !report.skipped_shapes.is_empty() {
        eprintln!(
            "fba: warning: {}: skipped non-IndexedFaceSet shapes: {}",
            path.display(),
            report.skipped_shapes.join(", ")
        );
    }
    for c in &report.lenient {
        eprintln!("fba: warning: {}: {c} (accepted; `fba vrml` writes the standard form)", path.display());
    }
    Ok((avatar, body))
}

/// Textures of the avatar (warnings for those that do not load).
pub fn load_textures(avatar: &Avatar, avatar_path: &Path) -> Vec<Option<std::sync::Arc<crate::render::Texture>>> {
    let base = avatar_path.parent().unwrap_or(Path::new("."));
    let (textures, errors) = texture::load_textures(avatar, base);
    for e in errors {
        eprintln!("fba: warning: {e}; drawing that mesh untextured");
    }
    textures
}

/// Load a FAP stream by extension: `.fba` (bitstream) or `.fap` (text).
pub fn load_sequence(path: &Path, limits: &InputLimits) -> Result<FapSequence, Box<dyn std::error::Error>> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("fap") => {
            let file = crate::fap::file::read_fap_file_with(path, &limits.read_options())?;
            for w in &file.warnings {
                eprintln!("fba: warning: {}: {w}", path.display());
            }
            Ok(file.sequence)
        }
        Some("fba") => load_fba(path),
        _ => Err(format!("{}: unknown stream type: expected .fba or .fap", path.display()).into()),
    }
}

/// Load a stream with its body part: `.fba` (face and body), `.fap` (face only) or `.bap`
/// (body only). The BAP sequence is None when the stream has no body frames.
pub fn load_streams(
    path: &Path,
    limits: &InputLimits,
) -> Result<(FapSequence, Option<BapSequence>), Box<dyn std::error::Error>> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("bap") => {
            let file = crate::bap::file::read_bap_file_with(path, &limits.read_options())?;
            let baps = file.sequence;
            let faps = FapSequence::new(baps.name.clone(), baps.frame_rate);
            Ok((faps, Some(baps)))
        }
        Some("fba") => {
            let (faps, baps) = load_fba_both(path)?;
            Ok((faps, Some(baps).filter(|b| !b.frames.is_empty())))
        }
        _ => Ok((load_sequence(path, limits)?, None)),
    }
}

/// Decode an `.fba` stream. A stream that breaks off after some frames plays what decoded,
/// with a warning; one with no decodable frame is an error.
fn load_fba(path: &Path) -> Result<FapSequence, Box<dyn std::error::Error>> {
    load_fba_both(path).map(|(f, _)| f)
}

/// [`load_fba`] with the body part.
fn load_fba_both(path: &Path) -> Result<(FapSequence, BapSequence), Box<dyn std::error::Error>> {
    let bytes = crate::io::read_file(path)?;
    let out = crate::bitstream::decode(&bytes, &crate::bitstream::DecoderOptions::default());
    for w in &out.warnings {
        eprintln!("fba: warning: {}: {w}", path.display());
    }
    let mut seq = out.sequence;
    let mut body = out.body;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if seq.name.is_empty() {
        seq.name = stem.clone();
    }
    if body.name.is_empty() {
        body.name = stem;
    }
    let frames = seq.frames.len().max(body.frames.len());
    match out.error {
        Some(e) if frames == 0 => Err(format!("{}: {e}", path.display()).into()),
        Some(e) => {
            eprintln!("fba: warning: {}: decoding stopped after {frames} frames: {e}", path.display());
            Ok((seq, body))
        }
        None => Ok((seq, body)),
    }
}

/// BAP conventions and camera framing of `fba play` / `render` / `export`.
#[derive(Debug, Args, Clone)]
pub struct BodyArgs {
    /// BAP rotation axes: visage (signed axes of visage|SDK, default) or greta (+X/+Y/+Z).
    #[arg(long, default_value = "visage", value_parser = parse_axes)]
    pub bap_axes: crate::body::pose::AxisConvention,
    /// Order of one joint's BAP rotations: number (lowest BAP first, default) or xyz.
    #[arg(long, default_value = "number", value_parser = parse_order)]
    pub bap_order: crate::body::pose::Order,
}

impl BodyArgs {
    /// The conventions.
    pub fn conventions(&self) -> Conventions {
        Conventions { axes: self.bap_axes, order: self.bap_order }
    }
}

fn parse_axes(s: &str) -> Result<crate::body::pose::AxisConvention, String> {
    match s {
        "visage" => Ok(crate::body::pose::AxisConvention::Visage),
        "greta" => Ok(crate::body::pose::AxisConvention::Greta),
        _ => Err(format!("unknown BAP axes {s:?}: expected visage or greta")),
    }
}

fn parse_order(s: &str) -> Result<crate::body::pose::Order, String> {
    match s {
        "number" => Ok(crate::body::pose::Order::BapNumber),
        "xyz" => Ok(crate::body::pose::Order::XThenYThenZ),
        _ => Err(format!("unknown BAP order {s:?}: expected number or xyz")),
    }
}

/// Run `fba play`.
pub fn run(args: &PlayArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let (avatar, body) = load_avatar_and_body(&args.avatar, &limits.vrml)?;
    let output = OutputKind::from_path(&args.output)?;
    let opts = PlayOptions {
        render: args.picture.options()?,
        fps: args.fps,
        png_frame: args.frame,
        textures: load_textures(&avatar, &args.avatar),
        ..PlayOptions::default()
    };
    let mut bar = Bar::new("rendering", args.quiet);
    let summary = match (args.compare.as_deref(), &args.input) {
        (Some([a, b]), _) => {
            let a = load_sequence(a, limits)?;
            let b = load_sequence(b, limits)?;
            play::play_compare(&avatar, &a, &b, &output, &opts, &mut |d, t| bar.update(d, t))?
        }
        (_, Some(input)) => {
            let (seq, baps) = load_streams(input, limits)?;
            // A face stream on an avatar with a body plays through the body engine too, so
            // that the head FAPs turn the head on the neck (not the whole body).
            let baps = match (&body, baps) {
                (Some(_), None) => Some(BapSequence::new(seq.name.clone(), seq.frame_rate)),
                (_, baps) => baps,
            };
            let face_only = baps.as_ref().is_some_and(|b| b.frames.is_empty());
            match (&body, baps) {
                (Some(body), Some(baps)) => {
                    let stream = BodyStream {
                        body,
                        faps: Some(&seq),
                        baps: &baps,
                        conventions: args.body.conventions(),
                        framing: args.framing.unwrap_or(if face_only { Framing::Face } else { Framing::Body }),
                    };
                    play_body::play_body(&avatar, &stream, &output, &opts, &mut |d, t| bar.update(d, t))?
                }
                (None, Some(_)) if seq.frames.is_empty() => {
                    return Err(format!(
                        "{}: the stream has only BAPs but {} has no H-Anim Humanoid to play them on",
                        input.display(),
                        args.avatar.display()
                    )
                    .into())
                }
                (None, Some(_)) => {
                    eprintln!("fba: warning: {} has no H-Anim Humanoid: playing the face only", args.avatar.display());
                    play::play(&avatar, &seq, &output, &opts, &mut |d, t| bar.update(d, t))?
                }
                (_, None) => play::play(&avatar, &seq, &output, &opts, &mut |d, t| bar.update(d, t))?,
            }
        }
        _ => return Err("give a stream to play or --compare A B".into()),
    };
    bar.finish();
    if !args.quiet {
        eprintln!("fba: wrote {} ({} frames at {} fps)", args.output.display(), summary.frames, summary.fps);
    }
    Ok(())
}

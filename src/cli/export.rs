//! `fba export`: an avatar and a FAP stream to glTF binary or animated VRML97.

use std::path::PathBuf;

use clap::Args;

use super::play::{load_avatar_and_body, load_streams, Bar, BodyArgs};
use crate::animate::Interpolation;
use crate::export::gltf::{write_glb, EmbeddedImage, GltfOptions};
use crate::export::gltf_skin::skinned_glb_bytes;
use crate::export::vrml_anim::{write_vrml_animation, VrmlAnimOptions};
use crate::export::ExportError;
use crate::render::neutral_pose;
use crate::render::play::timed_poses;
use crate::render::play_body::{body_frames, BodyStream};

/// Arguments of `fba export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// FAP stream: `.fba` bitstream or `.fap` text file.
    pub input: PathBuf,
    /// Output: OUT.glb (glTF 2.0 binary) or OUT.wrl (VRML97).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Sample the animation at this rate (default: the stream's).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Most keyframes kept (glTF morph targets / VRML interpolator keys).
    #[arg(long)]
    pub max_keys: Option<usize>,
    /// VRML: play once per click instead of looping.
    #[arg(long)]
    pub no_loop: bool,
    /// BAP conventions.
    #[command(flatten)]
    pub body: BodyArgs,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A face + body stream on an avatar with a Humanoid: a skinned glTF or, for `.wrl`, the
/// Humanoid with rigid segments and OrientationInterpolators on its Joints.
fn export_body(
    args: &ExportArgs,
    avatar: &crate::face::Avatar,
    body: &crate::body::Body,
    faps: &crate::fap::FapSequence,
    baps: &crate::bap::BapSequence,
    glb: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let stream = BodyStream {
        body,
        faps: Some(faps),
        baps,
        conventions: args.body.conventions(),
        framing: crate::render::camera::Framing::Body,
    };
    let mut bar = Bar::new("posing", args.quiet);
    let frames = body_frames(avatar, &stream, args.fps, Interpolation::Linear, &mut |d, t| bar.update(d, t))?;
    bar.finish();
    let neutral = neutral_pose(avatar);
    if glb {
        let mut opts = GltfOptions { animation_name: "fba".into(), ..GltfOptions::default() };
        if let Some(k) = args.max_keys {
            opts.max_targets = k;
        }
        let bytes = skinned_glb_bytes(avatar, body, &frames.skin, &neutral, &frames.faces, &frames.skeletons, &opts)?;
        crate::io::write_atomic(&args.output, &bytes)?;
    } else {
        let opts = crate::export::vrml_body::BodyVrmlOptions { looping: !args.no_loop, title: baps.name.clone() };
        crate::export::vrml_body::write_body_vrml(
            &args.output,
            avatar,
            body,
            &frames.skin,
            &neutral,
            &frames.faces,
            &frames.skeletons,
            &opts,
        )?;
    }
    if !args.quiet {
        eprintln!("fba: wrote {} ({} frames sampled, skinned)", args.output.display(), frames.faces.len());
    }
    Ok(())
}

/// Run `fba export`.
pub fn run(args: &ExportArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let ext = args.output.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("glb") | Some("wrl")) {
        return Err(ExportError::UnknownFormat(args.output.clone()).into());
    }
    let (avatar, body) = load_avatar_and_body(&args.avatar, &limits.vrml)?;
    let (seq, baps) = load_streams(&args.input, limits)?;
    let glb = ext.as_deref() == Some("glb");
    match (&body, baps) {
        (Some(body), Some(baps)) => return export_body(args, &avatar, body, &seq, &baps, glb),
        // A face stream on an avatar with a body: the skinned glTF (face morph weights and
        // the skeleton), so that the head FAPs turn the head on the neck.
        (Some(body), None) if glb => {
            let baps = crate::bap::BapSequence::new(seq.name.clone(), seq.frame_rate);
            return export_body(args, &avatar, body, &seq, &baps, glb);
        }
        _ => {}
    }
    let mut bar = Bar::new("posing", args.quiet);
    // The VRML export bakes vertex positions; on an avatar with a body they come from the
    // body engine (skinned), so the head FAPs turn the head on the neck there too.
    let frames = match &body {
        Some(body) => {
            let baps = crate::bap::BapSequence::new(seq.name.clone(), seq.frame_rate);
            let stream = BodyStream::face_only(body, &seq, &baps, args.body.conventions());
            body_frames(&avatar, &stream, args.fps, Interpolation::Linear, &mut |d, t| bar.update(d, t))?
                .into_skinned_poses()
        }
        None => timed_poses(&avatar, &seq, args.fps, Interpolation::Linear, &mut |d, t| bar.update(d, t))?,
    };
    bar.finish();
    let neutral = neutral_pose(&avatar);
    if ext.as_deref() == Some("glb") {
        let base = args.avatar.parent().unwrap_or(std::path::Path::new("."));
        let images: Vec<Option<EmbeddedImage>> = avatar
            .geometries
            .iter()
            .map(|g| match (&g.material.texture_url, &g.corner_uvs) {
                (Some(url), Some(_)) => match EmbeddedImage::from_file(&base.join(url)) {
                    Ok(Some(img)) => Some(img),
                    Ok(None) => {
                        eprintln!("fba: warning: texture {url}: not PNG or JPEG, not embedded");
                        None
                    }
                    Err(e) => {
                        eprintln!("fba: warning: {e}; texture not embedded");
                        None
                    }
                },
                _ => None,
            })
            .collect();
        let mut opts = GltfOptions::default();
        if let Some(k) = args.max_keys {
            opts.max_targets = k;
        }
        write_glb(&args.output, &avatar, &neutral, &frames, &images, &opts)?;
    } else {
        let mut opts =
            VrmlAnimOptions { looping: !args.no_loop, title: seq.name.clone(), ..VrmlAnimOptions::default() };
        if let Some(k) = args.max_keys {
            opts.max_keys = k;
        }
        write_vrml_animation(&args.output, &avatar, &neutral, &frames, &opts)?;
    }
    if !args.quiet {
        eprintln!("fba: wrote {} ({} frames sampled)", args.output.display(), frames.len());
    }
    Ok(())
}

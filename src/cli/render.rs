//! `fba render`: one pose, one picture.

use std::path::PathBuf;

use clap::Args;

use super::play::{load_avatar_and_body, load_textures, BodyArgs, PictureArgs};
use crate::bap::BapFrame;
use crate::fap::{tables, FapFrame};
use crate::render::camera::Framing;
use crate::render::output::write_png;
use crate::render::play::{render_frame, PlayOptions};
use crate::render::play_body::render_body_frame;

/// Arguments of `fba render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// A FAP value, NUMBER=VALUE or NAME=VALUE in FAP units (e.g. 3=400 or open_jaw=400);
    /// repeat for more.
    #[arg(long = "fap", value_name = "N=V")]
    pub faps: Vec<String>,
    /// A BAP value, NUMBER=VALUE or NAME=VALUE in BAP units (1e-5 rad, mm for 181-183;
    /// e.g. 32=157080 or l_shoulder_flexion=157080); repeat for more. Needs an avatar with an
    /// H-Anim Humanoid.
    #[arg(long = "bap", value_name = "N=V")]
    pub baps: Vec<String>,
    /// What the camera frames: face or body (default: body when BAPs are given). The same
    /// flag as `fba play --framing` (`--frame` always picks a frame of a stream).
    #[arg(long)]
    pub framing: Option<Framing>,
    /// BAP conventions.
    #[command(flatten)]
    pub body: BodyArgs,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Picture options.
    #[command(flatten)]
    pub picture: PictureArgs,
}

/// Parse `N=V` / `NAME=V` into the BAP frame.
pub fn parse_bap_setting(text: &str, frame: &mut BapFrame) -> Result<(), String> {
    let (key, value) = text.split_once('=').ok_or_else(|| format!("--bap {text:?}: expected N=VALUE"))?;
    let number = match key.trim().parse::<u16>() {
        Ok(n) => n,
        Err(_) => crate::bap::tables::bap_by_name(key.trim())
            .map(|b| b.number)
            .ok_or_else(|| format!("--bap {text:?}: unknown BAP {key:?}"))?,
    };
    let value: i32 =
        value.trim().parse().map_err(|_| format!("--bap {text:?}: the value must be a whole number of BAP units"))?;
    if !frame.set(number, value) {
        return Err(format!("--bap {text:?}: BAPs are numbered 1..=296"));
    }
    Ok(())
}

/// Parse `N=V` / `NAME=V` into the frame.
pub fn parse_fap_setting(text: &str, frame: &mut FapFrame) -> Result<(), String> {
    let (key, value) = text.split_once('=').ok_or_else(|| format!("--fap {text:?}: expected N=VALUE"))?;
    let number = match key.trim().parse::<u8>() {
        Ok(n) => n,
        Err(_) => tables::fap_by_name(key.trim())
            .map(|f| f.number)
            .ok_or_else(|| format!("--fap {text:?}: unknown FAP {key:?}"))?,
    };
    let value: i32 =
        value.trim().parse().map_err(|_| format!("--fap {text:?}: the value must be a whole number of FAP units"))?;
    if !frame.set(number, value) {
        return Err(format!("--fap {text:?}: only low-level FAPs 3..=68 can be set this way"));
    }
    Ok(())
}

/// Run `fba render`.
pub fn run(args: &RenderArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let mut frame = FapFrame::new(0);
    for f in &args.faps {
        parse_fap_setting(f, &mut frame)?;
    }
    let mut baps = BapFrame::new(0);
    for b in &args.baps {
        parse_bap_setting(b, &mut baps)?;
    }
    let (avatar, body) = load_avatar_and_body(&args.avatar, &limits.vrml)?;
    let opts = PlayOptions {
        render: args.picture.options()?,
        textures: load_textures(&avatar, &args.avatar),
        ..PlayOptions::default()
    };
    let framing = args.framing.unwrap_or(if args.baps.is_empty() { Framing::Face } else { Framing::Body });
    let img = match &body {
        // The body engine whenever there is a body: the head FAPs turn the head on the neck.
        Some(body) => render_body_frame(&avatar, body, &frame, &baps, args.body.conventions(), framing, &opts)?,
        None if !args.baps.is_empty() => {
            return Err(format!("{}: no H-Anim Humanoid to pose with --bap", args.avatar.display()).into())
        }
        _ => render_frame(&avatar, &frame, &opts)?,
    };
    write_png(&args.output, &img)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fap_settings_parse() {
        let mut f = FapFrame::new(0);
        parse_fap_setting("3=400", &mut f).unwrap();
        parse_fap_setting("open_jaw = 500", &mut f).unwrap();
        assert_eq!(f.get(3), Some(500));
        assert!(parse_fap_setting("1=3", &mut f).is_err());
        assert!(parse_fap_setting("99=3", &mut f).is_err());
        assert!(parse_fap_setting("3=x", &mut f).is_err());
        assert!(parse_fap_setting("nonsense=1", &mut f).is_err());
    }

    #[test]
    fn bap_settings_parse() {
        let mut f = BapFrame::new(0);
        parse_bap_setting("32=157080", &mut f).unwrap();
        parse_bap_setting("l_elbow_flexion = -500", &mut f).unwrap();
        assert_eq!((f.get(32), f.get(38)), (Some(157080), Some(-500)));
        assert!(parse_bap_setting("0=3", &mut f).is_err());
        assert!(parse_bap_setting("297=3", &mut f).is_err());
        assert!(parse_bap_setting("32=1.5", &mut f).is_err());
        assert!(parse_bap_setting("elbow=1", &mut f).is_err());
    }
}

//! `fba deform AVATAR.wrl (--fap N=V ... | --frame FILE.fap:K) -o OUT.(wrl|obj)`: pose an
//! avatar for one frame and write it. VRML output is the deformed avatar with its face nodes
//! and DEF names (it loads back; the deformed Coordinates keep their names); OBJ output is
//! the posed world-space meshes with normals.

use std::path::{Path, PathBuf};

use clap::Args;

use crate::animate::{self, Engine, FapState, Options};
use crate::face::obj::{write_obj, ObjMesh};
use crate::face::Avatar;
use crate::fap::tables::{fap, fap_by_name};
use crate::fap::FapFrame;

/// Arguments of `fba deform`.
#[derive(Debug, Args)]
pub struct DeformArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// One FAP as `N=V` (number 3..68 or name, value in FAPU); repeat to combine.
    #[arg(long = "fap", value_name = "N=V", required_unless_present = "frame")]
    pub faps: Vec<String>,
    /// A frame of a `.fap` file as `FILE.fap:K` (K = frame number as written in the file).
    #[arg(long, value_name = "FILE.fap:K", conflicts_with = "faps")]
    pub frame: Option<String>,
    /// Output `.wrl` (deformed avatar) or `.obj` (posed meshes), written atomically.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Parse `N=V`.
fn parse_fap(arg: &str) -> Result<(u8, i32), String> {
    let (n, v) = arg.split_once('=').ok_or_else(|| format!("--fap {arg:?}: expected N=V"))?;
    let number = match n.trim().parse::<u8>() {
        Ok(x) => x,
        Err(_) => fap_by_name(n.trim()).map(|f| f.number).ok_or_else(|| format!("--fap {arg:?}: unknown FAP {n:?}"))?,
    };
    if !(3..=68).contains(&number) || fap(number).is_none() {
        return Err(format!("--fap {arg:?}: FAP {number} is not a low-level FAP (3..68)"));
    }
    let value = v.trim().parse::<i32>().map_err(|_| format!("--fap {arg:?}: value {v:?} is not an integer"))?;
    Ok((number, value))
}

fn frame_of(args: &DeformArgs, limits: &super::limits::InputLimits) -> Result<FapFrame, Box<dyn std::error::Error>> {
    if let Some(spec) = &args.frame {
        let (file, k) = spec.rsplit_once(':').ok_or_else(|| format!("--frame {spec:?}: expected FILE.fap:K"))?;
        let k: u32 = k.parse().map_err(|_| format!("--frame {spec:?}: frame number {k:?} is not an integer"))?;
        let fapfile = crate::fap::file::read_fap_file_with(file, &limits.read_options())?;
        let frames = &fapfile.sequence.frames;
        return frames.iter().find(|f| f.number == k).cloned().ok_or_else(|| {
            let range = match (frames.first(), frames.last()) {
                (Some(a), Some(b)) => format!("frames {}..={}", a.number, b.number),
                _ => "no frames".into(),
            };
            format!("{file}: no frame number {k} ({range})").into()
        });
    }
    let mut frame = FapFrame::new(0);
    for a in &args.faps {
        let (n, v) = parse_fap(a)?;
        frame.set(n, v);
    }
    Ok(frame)
}

fn is_ext(p: &Path, ext: &str) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Run the command.
pub fn run(args: &DeformArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let frame = frame_of(args, limits)?;
    let avatar = Avatar::load_with(&args.avatar, &limits.vrml)?;
    if is_ext(&args.output, "wrl") {
        let deformed = animate::deform_avatar(&avatar, &frame, Options::default())?;
        crate::io::write_atomic(&args.output, crate::face::write::avatar_to_vrml(&deformed).as_bytes())?;
    } else if is_ext(&args.output, "obj") {
        let mut engine = Engine::new(&avatar)?;
        let mut state = FapState::from(&frame);
        engine.complete(&mut state);
        let pose = engine.update(&state);
        // The engine poses instances of this avatar, so every geometry index is in range; a
        // missing one is reported rather than indexed.
        // Positions are in world space, so the triangles are wound as they face there.
        let named: Vec<NamedMesh<'_>> = pose
            .meshes
            .iter()
            .map(|m| {
                let g = avatar
                    .geometries
                    .get(m.geometry)
                    .ok_or_else(|| format!("posed mesh {} has no geometry {}", m.instance, m.geometry))?;
                let shared = avatar.instances.iter().filter(|i| i.geometry == m.geometry).count() > 1;
                let name = if shared { format!("{}_{}", g.name, m.instance) } else { g.name.clone() };
                let triangles = avatar
                    .world_triangles(m.instance)
                    .ok_or_else(|| format!("posed mesh {} has no instance in the avatar", m.instance))?;
                Ok((g, name, triangles))
            })
            .collect::<Result<_, String>>()?;
        let meshes: Vec<ObjMesh<'_>> = pose
            .meshes
            .iter()
            .zip(named.iter())
            .map(|(m, (g, name, triangles))| ObjMesh {
                name,
                positions: &m.positions,
                triangles,
                corner_uvs: g.corner_uvs.as_deref(),
                normals: Some(&m.normals),
            })
            .collect();
        write_obj(&args.output, &meshes)?;
    } else {
        return Err(format!("{}: output must end in .wrl or .obj", args.output.display()).into());
    }
    Ok(())
}

/// A posed mesh's geometry, its OBJ object name and its world-space triangles.
type NamedMesh<'a> = (&'a crate::face::Geometry, String, std::borrow::Cow<'a, [[u32; 3]]>);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fap_arguments() {
        assert_eq!(parse_fap("3=250"), Ok((3, 250)));
        assert_eq!(parse_fap("open_jaw=-5"), Ok((3, -5)));
        assert!(parse_fap("2=1").unwrap_err().contains("low-level"));
        assert!(parse_fap("jaw=1").unwrap_err().contains("unknown"));
        assert!(parse_fap("3").unwrap_err().contains("N=V"));
        assert!(parse_fap("3=x").unwrap_err().contains("integer"));
    }
}

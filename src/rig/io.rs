//! Reading heads and writing rigged avatars.

use std::path::Path;

use crate::face::obj::read_obj;
use crate::face::{Avatar, Geometry};
use crate::vrml::ParseLimits;

use super::{RigError, RigOutput};

/// Read a neutral head: `.obj` (see [`crate::face::obj`]) or `.wrl` (VRML97; every mesh
/// instance is baked into the face frame with its Transforms, existing face tables are ignored;
/// a geometry drawn more than once gets `_2`, `_3`... copies).
pub fn load_head(path: &Path) -> Result<Vec<Geometry>, RigError> {
    load_head_with(path, &ParseLimits::default())
}

/// [`load_head`], a `.wrl` head parsed within `limits`.
pub fn load_head_with(path: &Path, limits: &ParseLimits) -> Result<Vec<Geometry>, RigError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "obj" => Ok(read_obj(path)?),
        "wrl" | "vrml" | "bt" => {
            let avatar = Avatar::load_with(path, limits)?;
            Ok(bake(&avatar))
        }
        _ => Err(RigError::Setup(format!("{}: unknown head format (use .obj or .wrl)", path.display()))),
    }
}

/// The avatar's instances as geometries in the face frame.
pub fn bake(avatar: &Avatar) -> Vec<Geometry> {
    let mut uses = vec![0usize; avatar.geometries.len()];
    let mut out = Vec::new();
    for inst in &avatar.instances {
        let Some(g) = avatar.geometries.get(inst.geometry) else { continue };
        let Some(n) = uses.get_mut(inst.geometry) else { continue };
        *n += 1;
        let m = avatar.world_matrix(inst.parent);
        let mut g = g.clone();
        if *n > 1 {
            g.name = format!("{}_{}", g.name, n);
        }
        for p in &mut g.positions {
            *p = m.transform_point3(*p);
        }
        if let Some(ns) = &mut g.normals {
            let nm = m.inverse().transpose();
            for v in ns.iter_mut() {
                *v = nm.transform_vector3(*v).normalize_or_zero();
            }
        }
        out.push(g);
    }
    out
}

/// First comment lines of the sample avatar (after the VRML header).
pub const SAMPLE_NOTICE: &str = "# fba sample avatar: derived from the MediaPipe canonical face model (Google, Apache License 2.0),\n# see samples/avatar/ATTRIBUTION.md. Rebuild: fba sample-avatar samples/avatar/sample.json -o samples/avatar.wrl\n";

/// VRML text of a rigged avatar, with optional comment lines after the header.
pub fn avatar_text(avatar: &Avatar, notice: Option<&str>) -> String {
    let text = crate::face::write::avatar_to_vrml(avatar);
    match (notice, text.split_once('\n')) {
        (Some(n), Some((header, rest))) => format!("{header}\n{n}{rest}"),
        _ => text,
    }
}

/// Write the avatar (and the report as pretty JSON) atomically.
pub fn write_outputs(out: &RigOutput, wrl: &Path, report: Option<&Path>, notice: Option<&str>) -> Result<(), RigError> {
    crate::io::write_atomic(wrl, avatar_text(&out.avatar, notice).as_bytes())?;
    if let Some(r) = report {
        let json = serde_json::to_string_pretty(&out.report)
            .map_err(|e| RigError::Setup(format!("cannot serialise the report: {e}")))?;
        crate::io::write_atomic(r, format!("{json}\n").as_bytes())?;
    }
    Ok(())
}

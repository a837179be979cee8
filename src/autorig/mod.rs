//! `fba rig HEAD -o OUT.wrl` without `--points`: the feature points located on the mesh itself.
//!
//! ```text
//! meshes --split into connected pieces--> render from the front (framed on the whole head)
//!   --estimate (BlazeFace, Face Mesh, iris)--> 2D points --cast onto the meshes--> 3D points
//!   --turn the head upright (eye line = +x, eyes above mouth = +y)--> render again, framed on the
//!   face --> 3D points --roles from geometry (eyeballs, teeth, tongue)--> rig::rig
//! ```
//!
//! The head may be at any scale, position and vertex order, one mesh or many, named or not,
//! turned up to about [`MAX_TURN_DEG`] from the MPEG-4 frame (+y up, +z forward). The output is
//! the head turned into that frame (the rotation is in the report), scale and position kept.
//! `corrections` (a `--points` file) override the located points and roles entry by entry.
//! Needs the ONNX landmark models (default cargo feature `onnx`).

pub mod cast;
pub mod locate;
pub mod roles;

use std::collections::BTreeMap;

use glam::{Mat3, Quat, Vec3};

use crate::estimate::{Estimator, EstimatorOptions};
use crate::face::Geometry;
use crate::fap::tables::fp;
use crate::fap::FeaturePointId;
use crate::rig::points::{OneOrMany, PointRef};
use crate::rig::{PartRole, PointsFile, RigOutput};

/// Largest accepted turn of the head from the MPEG-4 frame (degrees).
pub const MAX_TURN_DEG: f32 = 30.0;
/// Side of the square renders (pixels).
pub const RENDER_SIDE: u32 = 640;

/// Why a head could not be rigged automatically.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AutorigError {
    /// The input is not (recognisably) a head.
    #[error("not a head: {0}")]
    NotAHead(String),
    /// The landmark models could not run.
    #[error(
        "locating the feature points needs the photo landmark models: {0} (or give the points with --points, docs/rig.md)"
    )]
    Landmarks(String),
    /// Rendering the head.
    #[error("rendering the head: {0}")]
    Render(String),
    /// Rigging.
    #[error(transparent)]
    Rig(#[from] crate::rig::RigError),
}

/// The located points and roles, as the rig consumed them.
#[derive(Clone, Debug)]
pub struct Located {
    /// The points file built (coordinates in the output frame); write it, fix it, pass it
    /// back with `--points`.
    pub points: PointsFile,
    /// The rotation applied to the input (input frame to the output's MPEG-4 frame).
    pub rotation: Quat,
    /// Its centre.
    pub centre: Vec3,
    /// The turn found, degrees.
    pub turn_deg: f32,
    /// The meshes after splitting into pieces (names as in the points file).
    pub mesh_names: Vec<String>,
    /// Notes for the user.
    pub messages: Vec<String>,
}

/// The result: the rig output and what was located.
pub struct AutoRig {
    /// Avatar and report of the rig.
    pub rig: RigOutput,
    /// Points and roles.
    pub located: Located,
}

fn bounds(geos: &[Geometry]) -> Option<(Vec3, Vec3)> {
    let mut it = geos.iter().flat_map(|g| g.positions.iter().copied());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

fn rotate(geos: &mut [Geometry], q: Quat, c: Vec3) {
    for g in geos {
        for p in &mut g.positions {
            *p = c + q * (*p - c);
        }
        if let Some(ns) = &mut g.normals {
            for n in ns {
                *n = q * *n;
            }
        }
    }
}

/// The rotation taking the located face upright: eye line to +x, eyes-over-mouth to +y.
fn upright(points: &BTreeMap<FeaturePointId, Vec3>) -> Result<Quat, AutorigError> {
    let get = |g, i| {
        points
            .get(&fp(g, i))
            .copied()
            .ok_or_else(|| AutorigError::NotAHead(format!("feature point {g}.{i} was not found on the front render")))
    };
    let left = (get(3, 7)? + get(3, 11)?) * 0.5;
    let right = (get(3, 8)? + get(3, 12)?) * 0.5;
    let mouth = (get(2, 4)? + get(2, 5)?) * 0.5;
    let x = (left - right).try_normalize().ok_or_else(|| AutorigError::NotAHead("the eyes coincide".into()))?;
    let up = (left + right) * 0.5 - mouth;
    let y = (up - x * x.dot(up))
        .try_normalize()
        .ok_or_else(|| AutorigError::NotAHead("the mouth is on the eye line".into()))?;
    let z = x.cross(y);
    // Columns = the face axes in the input frame; the inverse takes the face to the frame.
    Ok(Quat::from_mat3(&Mat3::from_cols(x, y, z)).inverse())
}

/// The points [`roles::find_roles`] reads.
fn role_points(pts: &BTreeMap<FeaturePointId, Vec3>) -> Result<roles::RolePoints, AutorigError> {
    let need = |g, i| {
        pts.get(&fp(g, i)).copied().ok_or_else(|| {
            AutorigError::NotAHead(format!("feature point {g}.{i} has no surface under it on the front render"))
        })
    };
    Ok(roles::RolePoints {
        pupils: [need(3, 5)?, need(3, 6)?],
        corners: [need(2, 4)?, need(2, 5)?],
        lips: [need(2, 2)?, need(2, 3)?],
        nose: need(9, 15)?,
        chin: need(2, 1)?,
    })
}

fn positions(pass: &locate::Pass) -> BTreeMap<FeaturePointId, Vec3> {
    pass.points.iter().map(|(id, c)| (*id, c.position)).collect()
}

/// Locate the feature points and roles of a head and rig it.
pub fn auto_rig(
    geometries: Vec<Geometry>,
    corrections: Option<&PointsFile>,
    options: &EstimatorOptions,
) -> Result<AutoRig, AutorigError> {
    let mut geos = roles::split_components(geometries);
    let skin = roles::largest(&geos).ok_or_else(|| AutorigError::NotAHead("the file has no mesh".into()))?;
    let scene = bounds(&geos).ok_or_else(|| AutorigError::NotAHead("the meshes have no vertices".into()))?;
    if (scene.1 - scene.0).min_element() <= 0.0 {
        return Err(AutorigError::NotAHead("the meshes are flat".into()));
    }
    let estimator = Estimator::new(options.clone()).map_err(|e| AutorigError::Landmarks(e.to_string()))?;
    let mut messages = Vec::new();

    // Pass 1: the whole model, as given.
    let avatar = locate::render_avatar(&geos, &[]);
    let cam = locate::front_camera(scene.0, scene.1, scene);
    let first = locate::pass(&estimator, &avatar, &geos, cam, RENDER_SIDE, None)?;
    let q = upright(&positions(&first))?;
    let turn_deg = q.angle_between(Quat::IDENTITY).to_degrees();
    if turn_deg > MAX_TURN_DEG {
        return Err(AutorigError::NotAHead(format!(
            "the face is turned {turn_deg:.0} degrees from the MPEG-4 frame (+y up, +z forward); at most \
             {MAX_TURN_DEG:.0} are accepted: turn the head first"
        )));
    }
    let centre = (scene.0 + scene.1) * 0.5;
    rotate(&mut geos, q, centre);
    messages.push(format!("head turned by {turn_deg:.1} degrees into the MPEG-4 frame"));

    // Pass 2: upright, framed on the face found (the cast points, with a margin), the eyeballs
    // found from the first pass drawn white with a dark iris (the lids' contour shows).
    let turned: BTreeMap<FeaturePointId, Vec3> =
        first.points.iter().map(|(id, c)| (*id, centre + q * (c.position - centre))).collect();
    let (lo, hi) =
        turned.values().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), p| (l.min(*p), h.max(*p)));
    let pad = (hi - lo) * 0.15;
    let scene = bounds(&geos).unwrap_or(scene);
    let early = roles::find_roles(&geos, skin, &role_points(&turned)?);
    let painted: Vec<locate::PaintedEye> = [PartRole::LeftEye, PartRole::RightEye]
        .iter()
        .filter_map(|role| {
            let pieces = early.get(role)?.clone();
            let (c, r) = roles::ball(geos.get(*pieces.first()?)?)?;
            Some(locate::PaintedEye { pieces, centre: c, radius: r })
        })
        .collect();
    let ball_of =
        |role: PartRole| early.get(&role).and_then(|v| v.first()).and_then(|&g| geos.get(g)).and_then(roles::ball);
    let lids = locate::LidCast { skin, eyes: [ball_of(PartRole::LeftEye), ball_of(PartRole::RightEye)] };
    let avatar = locate::render_avatar(&geos, &painted);
    let second = locate::pass(
        &estimator,
        &avatar,
        &geos,
        locate::front_camera(lo - pad, hi + pad, scene),
        RENDER_SIDE,
        Some(&lids),
    )?;
    messages.extend(second.messages.iter().cloned());
    if !second.missed.is_empty() {
        let names: Vec<String> = second.missed.iter().map(|id| id.to_string()).collect();
        messages.push(format!("no surface under points {}", names.join(", ")));
    }
    let mut pts = positions(&second);
    let rp = role_points(&pts)?;
    if !(rp.pupils[0].y > rp.lips[0].y && rp.lips[0].y > rp.chin.y && rp.pupils[0].x > rp.pupils[1].x) {
        return Err(AutorigError::NotAHead("the located eyes, mouth and chin are not in a face's order".into()));
    }
    let found = roles::find_roles(&geos, skin, &rp);
    // Generated points: the head centre 7.1 (midline, nose-bottom height, over the jaw corners)
    // and the tongue tip 6.1 (its front-most vertex).
    let jaw_z = match (pts.get(&fp(2, 13)), pts.get(&fp(2, 14))) {
        (Some(a), Some(b)) => 0.5 * (a.z + b.z),
        _ => rp.chin.z - (rp.pupils[0].x - rp.pupils[1].x) * 1.2,
    };
    pts.insert(fp(7, 1), Vec3::new(0.5 * (rp.corners[0].x + rp.corners[1].x), rp.nose.y, jaw_z));
    if let Some(tip) = found
        .get(&PartRole::Tongue)
        .and_then(|v| v.first())
        .and_then(|&g| geos.get(g))
        .and_then(|g| g.positions.iter().copied().max_by(|a, b| a.z.total_cmp(&b.z)))
    {
        pts.insert(fp(6, 1), tip);
    }
    // A pupil whose ray hit no eyeball lies on the skin over the eye: keep it, say so.
    for (role, id) in [(PartRole::LeftEye, fp(3, 5)), (PartRole::RightEye, fp(3, 6))] {
        if !found.contains_key(&role) {
            messages.push(format!("no eyeball mesh found behind {id}: the eyelids close over the skin only"));
        }
    }
    let name = |g: usize| geos.get(g).map(|x| x.name.clone()).unwrap_or_default();
    let mut file = PointsFile {
        skin: Some(name(skin)),
        parts: found.iter().map(|(r, v)| (*r, OneOrMany::Many(v.iter().map(|&g| name(g)).collect()))).collect(),
        points: pts.iter().map(|(id, p)| (id.to_string(), Some(PointRef::Coords(p.to_array())))).collect(),
        _comment: None,
    };
    if let Some(c) = corrections {
        if c.skin.is_some() {
            file.skin.clone_from(&c.skin);
        }
        for (role, names) in &c.parts {
            file.parts.insert(*role, names.clone());
        }
        for (label, p) in &c.points {
            file.points.insert(label.clone(), p.clone());
        }
        messages.push(format!("{} points and {} roles taken from --points", c.points.len(), c.parts.len()));
    }
    let mesh_names = geos.iter().map(|g| g.name.clone()).collect();
    let rig = crate::rig::rig(geos, &file)?;
    Ok(AutoRig { rig, located: Located { points: file, rotation: q, centre, turn_deg, mesh_names, messages } })
}

/// The located points and roles as a `--points` JSON document (plus `located` notes).
pub fn points_json(located: &Located) -> serde_json::Value {
    use serde_json::{json, Map, Value};
    let mut points = Map::new();
    for (label, p) in &located.points.points {
        let v = match p {
            Some(PointRef::Coords(c)) => json!(c),
            Some(PointRef::SkinVertex(v)) => json!(v),
            Some(PointRef::MeshVertex { mesh, vertex }) => json!({"mesh": mesh, "vertex": vertex}),
            None => Value::Null,
        };
        points.insert(label.clone(), v);
    }
    let parts: Map<String, Value> = located
        .points
        .parts
        .iter()
        .map(|(role, names)| {
            let key = serde_json::to_value(role).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
            let list = match names {
                OneOrMany::One(s) => json!([s]),
                OneOrMany::Many(v) => json!(v),
            };
            (key, list)
        })
        .collect();
    let (axis, angle) = located.rotation.to_axis_angle();
    json!({
        "comment": {
            "about": "feature points located by `fba rig` on the front render; coordinates are in the output's frame (the input turned by `rotation`); fix and pass back with --points",
            "rotation": {"axis": axis.to_array(), "angle_deg": angle.to_degrees(), "centre": located.centre.to_array()},
            "meshes": located.mesh_names,
            "messages": located.messages,
        },
        "skin": located.points.skin,
        "parts": parts,
        "points": points,
    })
}

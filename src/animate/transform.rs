//! FaceDefTransform: Transform fields driven by a FAP (vrml-face-nodes.md §1.5), and the
//! world matrices of the Transform hierarchy.
//!
//! For F the FAP value and u its FAPU size (AU = 1e-5 rad for the angle FAPs 23-26, 47-50):
//! rotation = (axis, a·F·u); translation = translationDef·F·u; scale from scaleDef·F·u read
//! per [`ScaleReading`]. Several FAPs driving the same field of one Transform (head pitch,
//! yaw and roll on the head) combine first: rotations multiply in table order
//! (R = R_first · R_second · …, so the first table's rotation is the outermost), translations
//! and scale offsets add, scale factors multiply. The combined value then replaces or
//! composes with the authored field per [`TransformMode`]. The VRML97 Transform order
//! T·C·R·SR·S·-SR·-C is kept (`TransformNode::local_matrix`), so a rotation turns about the
//! authored `center` (an eyeball about its centre).

use glam::{Mat4, Quat, Vec3};

use crate::face::{TransformDef, TransformNode};

/// Replace-vs-compose of a driven Transform field (§1.5, §8.2: not settled by the sources).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TransformMode {
    /// Combine the driven value with the authored one: rotation = R_fap · R_authored (the
    /// axis is in the parent frame, like the rotation field itself), translation =
    /// authored + driven, scale = authored × driven. F = 0 then always gives the authored
    /// neutral pose, which is what FAP 0 means ("neutral"), and a Transform authored with a
    /// tilt keeps it. Default.
    #[default]
    Compose,
    /// The driven value replaces the field (the literal "new rotation = …" reading). Only
    /// fields driven by a FAP that has a value are replaced.
    Replace,
}

/// Reading of scaleDef (§1.5: "new scale = scaleDef·F·FAPU", uncertain).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ScaleReading {
    /// scale = 1 + scaleDef·F·u per axis: F = 0 is the identity. Default (the literal reading
    /// collapses the node to a point at the neutral value F = 0).
    #[default]
    Offset,
    /// scale = scaleDef·F·u, literally.
    Factor,
}

/// One FaceDefTransform evaluated at a FAP value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrivenField {
    /// Transform driven.
    pub transform: usize,
    /// Field and definition.
    pub def: TransformDef,
    /// F·u (FAP value times its FAPU size).
    pub amount: f64,
}

/// Accumulated driven values of one Transform.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Accum {
    rotation: Option<Quat>,
    translation: Option<Vec3>,
    scale: Option<Vec3>,
}

/// The rotation of one rotation definition at F·u = `amount`.
fn rotation(axis: Vec3, angle_factor: f32, amount: f64) -> Quat {
    let axis = axis.try_normalize().unwrap_or(Vec3::Z);
    Quat::from_axis_angle(axis, (f64::from(angle_factor) * amount) as f32)
}

/// The combined rotation of every rotation drive in `drives` (whatever Transform it names),
/// multiplied in order as the engine combines the drives of one Transform (the first
/// outermost); None when no drive is a rotation.
pub fn combined_rotation(drives: &[DrivenField]) -> Option<Quat> {
    drives.iter().fold(None, |acc, d| match d.def {
        TransformDef::Rotation { axis, angle_factor } => {
            let q = rotation(axis, angle_factor, d.amount);
            Some(acc.map_or(q, |r: Quat| r * q))
        }
        _ => acc,
    })
}

/// Accumulate `drives` per Transform into `acc` (resized to `len`, reset).
fn accumulate(len: usize, drives: &[DrivenField], scale: ScaleReading, acc: &mut Vec<Accum>) {
    acc.clear();
    acc.resize(len, Accum::default());
    for d in drives {
        let Some(a) = acc.get_mut(d.transform) else { continue };
        match d.def {
            TransformDef::Rotation { axis, angle_factor } => {
                let q = rotation(axis, angle_factor, d.amount);
                a.rotation = Some(a.rotation.map_or(q, |r| r * q));
            }
            TransformDef::Translation(t) => {
                let v = (t.as_dvec3() * d.amount).as_vec3();
                a.translation = Some(a.translation.unwrap_or(Vec3::ZERO) + v);
            }
            TransformDef::Scale(s) => {
                let v = (s.as_dvec3() * d.amount).as_vec3();
                a.scale = Some(match (scale, a.scale) {
                    (ScaleReading::Offset, prev) => prev.unwrap_or(Vec3::ONE) + v,
                    (ScaleReading::Factor, None) => v,
                    (ScaleReading::Factor, Some(p)) => p * v,
                });
            }
        }
    }
}

/// `node`'s (rotation, translation, scale) fields with the accumulated drives applied.
fn driven_fields(node: &TransformNode, a: &Accum, mode: TransformMode) -> (Quat, Vec3, Vec3) {
    let (mut r, mut t, mut s) = (node.rotation, node.translation, node.scale);
    match mode {
        TransformMode::Compose => {
            if let Some(q) = a.rotation {
                r = (q * r).normalize();
            }
            if let Some(v) = a.translation {
                t += v;
            }
            if let Some(v) = a.scale {
                s *= v;
            }
        }
        TransformMode::Replace => {
            r = a.rotation.unwrap_or(r);
            t = a.translation.unwrap_or(t);
            s = a.scale.unwrap_or(s);
        }
    }
    (r, t, s)
}

/// Every Transform with the driven fields applied (the VRML field values a deformed avatar
/// is written with). `drives` must name transforms that exist (the engine validates);
/// others are ignored.
pub fn driven_nodes(
    nodes: &[TransformNode],
    drives: &[DrivenField],
    mode: TransformMode,
    scale: ScaleReading,
) -> Vec<TransformNode> {
    let mut acc = Vec::new();
    accumulate(nodes.len(), drives, scale, &mut acc);
    nodes
        .iter()
        .zip(acc.iter())
        .map(|(node, a)| {
            let (rotation, translation, scale) = driven_fields(node, a, mode);
            TransformNode { rotation, translation, scale, ..node.clone() }
        })
        .collect()
}

/// The local matrix of every Transform with the driven fields applied.
pub fn driven_local_matrices(
    nodes: &[TransformNode],
    drives: &[DrivenField],
    mode: TransformMode,
    scale: ScaleReading,
) -> Vec<Mat4> {
    let mut out = Vec::new();
    driven_local_matrices_into(nodes, drives, mode, scale, &mut TransformScratch::default(), &mut out);
    out
}

/// Reusable buffers of [`driven_local_matrices_into`].
#[derive(Clone, Debug, Default)]
pub struct TransformScratch {
    acc: Vec<Accum>,
}

/// [`driven_local_matrices`] into `out` (cleared first), allocation-free once the buffers
/// have grown: the engine's per-frame path.
pub fn driven_local_matrices_into(
    nodes: &[TransformNode],
    drives: &[DrivenField],
    mode: TransformMode,
    scale: ScaleReading,
    scratch: &mut TransformScratch,
    out: &mut Vec<Mat4>,
) {
    accumulate(nodes.len(), drives, scale, &mut scratch.acc);
    out.clear();
    out.extend(nodes.iter().zip(scratch.acc.iter()).map(|(node, a)| driven_local(node, a, mode)));
}

/// The local matrix of `node` with the accumulated drives `a` applied.
fn driven_local(node: &TransformNode, a: &Accum, mode: TransformMode) -> Mat4 {
    let (rotation, translation, scale) = driven_fields(node, a, mode);
    TransformNode {
        name: None,
        parent: None,
        translation,
        rotation,
        scale,
        scale_orientation: node.scale_orientation,
        center: node.center,
    }
    .local_matrix()
}

/// The authored local matrix of every Transform (no drive applied): the cache that
/// [`driven_local_matrices_from`] starts from.
pub fn authored_local_matrices(nodes: &[TransformNode]) -> Vec<Mat4> {
    nodes.iter().map(TransformNode::local_matrix).collect()
}

/// [`driven_local_matrices_into`], computing only the matrices of the Transforms that a drive
/// names: the others are copied from `authored` ([`authored_local_matrices`] of the same
/// `nodes`), which are the same bits, since a Transform no drive names keeps its authored
/// fields in either [`TransformMode`]. A face frame drives a few Transforms (the eyes, the
/// head) of a hierarchy that can hold a whole body.
pub fn driven_local_matrices_from(
    authored: &[Mat4],
    nodes: &[TransformNode],
    drives: &[DrivenField],
    mode: TransformMode,
    scale: ScaleReading,
    scratch: &mut TransformScratch,
    out: &mut Vec<Mat4>,
) {
    if authored.len() != nodes.len() {
        driven_local_matrices_into(nodes, drives, mode, scale, scratch, out);
        return;
    }
    accumulate(nodes.len(), drives, scale, &mut scratch.acc);
    out.clear();
    out.extend_from_slice(authored);
    for ((o, node), a) in out.iter_mut().zip(nodes).zip(scratch.acc.iter()) {
        if *a != Accum::default() {
            *o = driven_local(node, a, mode);
        }
    }
}

/// Parents-first order of a Transform forest, or the index of a transform whose parent
/// chain is broken (dangling parent or cycle) with the rule.
pub fn topological_order(nodes: &[TransformNode]) -> Result<Vec<usize>, (usize, String)> {
    // 0 = unvisited, 1 = on the current chain, 2 = done.
    let mut state = vec![0u8; nodes.len()];
    let mut order = Vec::with_capacity(nodes.len());
    for start in 0..nodes.len() {
        let mut chain = Vec::new();
        let mut cur = Some(start);
        while let Some(t) = cur {
            // `state` and `nodes` have the same length.
            let (Some(s), Some(node)) = (state.get_mut(t), nodes.get(t)) else {
                let child = chain.last().copied().unwrap_or(start);
                return Err((child, format!("parent #{t} does not exist")));
            };
            match *s {
                2 => break,
                1 => return Err((t, "the parent chain is a cycle".into())),
                _ => {}
            }
            *s = 1;
            chain.push(t);
            cur = node.parent;
        }
        for &t in chain.iter().rev() {
            // Every `t` on the chain was found in `state` above.
            if let Some(s) = state.get_mut(t) {
                *s = 2;
            }
            order.push(t);
        }
    }
    Ok(order)
}

/// World matrices from local matrices, given a parents-first order.
pub fn world_matrices(nodes: &[TransformNode], locals: &[Mat4], order: &[usize]) -> Vec<Mat4> {
    let mut world = Vec::new();
    world_matrices_into(nodes, locals, order, &mut world);
    world
}

/// [`world_matrices`] into `world` (resized to `nodes.len()`).
pub fn world_matrices_into(nodes: &[TransformNode], locals: &[Mat4], order: &[usize], world: &mut Vec<Mat4>) {
    world.clear();
    world.resize(nodes.len(), Mat4::IDENTITY);
    for &t in order {
        let local = locals.get(t).copied().unwrap_or(Mat4::IDENTITY);
        let parent = nodes.get(t).and_then(|n| n.parent).and_then(|p| world.get(p).copied());
        if let Some(w) = world.get_mut(t) {
            *w = parent.map_or(local, |p| p * local);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    fn head_and_eye() -> Vec<TransformNode> {
        let head = TransformNode { translation: Vec3::new(0.0, 1.0, 0.0), ..Default::default() };
        let eye = TransformNode { parent: Some(0), center: Vec3::new(0.3, 0.2, 0.5), ..Default::default() };
        vec![head, eye]
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    /// The cached path gives every local matrix bit for bit as the full recomputation, in
    /// both modes, with drives on some Transforms, on none, and at amount 0.
    #[test]
    fn cached_locals_equal_full_recomputation() {
        let mut nodes = head_and_eye();
        nodes.push(TransformNode {
            parent: Some(0),
            rotation: Quat::from_rotation_x(0.3),
            scale: Vec3::new(1.0, 2.0, 0.5),
            center: Vec3::new(-0.3, 0.2, 0.5),
            ..Default::default()
        });
        let authored = authored_local_matrices(&nodes);
        let rot = TransformDef::Rotation { axis: Vec3::new(0.0, 1.0, 0.2), angle_factor: 1.5 };
        let cases: Vec<Vec<DrivenField>> = vec![
            vec![],
            vec![DrivenField { transform: 1, def: rot, amount: 0.25 }],
            vec![
                DrivenField { transform: 2, def: rot, amount: -0.5 },
                DrivenField { transform: 2, def: TransformDef::Translation(Vec3::X), amount: 0.0 },
                DrivenField { transform: 0, def: TransformDef::Scale(Vec3::new(0.1, 0.0, 0.2)), amount: 3.0 },
            ],
        ];
        let bits = |m: &[Mat4]| m.iter().flat_map(|m| m.to_cols_array().map(f32::to_bits)).collect::<Vec<_>>();
        let mut out = Vec::new();
        for drives in &cases {
            for mode in [TransformMode::Compose, TransformMode::Replace] {
                for scale in [ScaleReading::Offset, ScaleReading::Factor] {
                    let want = driven_local_matrices(&nodes, drives, mode, scale);
                    let mut scratch = TransformScratch::default();
                    driven_local_matrices_from(&authored, &nodes, drives, mode, scale, &mut scratch, &mut out);
                    assert_eq!(bits(&out), bits(&want), "{drives:?} {mode:?} {scale:?}");
                }
            }
        }
        // A cache of the wrong length falls back to the full computation.
        let mut scratch = TransformScratch::default();
        driven_local_matrices_from(
            &[],
            &nodes,
            &cases[1],
            TransformMode::Compose,
            ScaleReading::Offset,
            &mut scratch,
            &mut out,
        );
        let want = driven_local_matrices(&nodes, &cases[1], TransformMode::Compose, ScaleReading::Offset);
        assert_eq!(bits(&out), bits(&want));
    }

    #[test]
    fn eye_yaw_turns_about_its_centre_inside_the_head() {
        let nodes = head_and_eye();
        // Eye yaw of 90 degrees: F·u = pi/2 with angle factor 1 about +y.
        let drive = DrivenField {
            transform: 1,
            def: TransformDef::Rotation { axis: Vec3::Y, angle_factor: 1.0 },
            amount: f64::from(FRAC_PI_2),
        };
        let locals = driven_local_matrices(&nodes, &[drive], TransformMode::Compose, ScaleReading::Offset);
        let order = topological_order(&nodes).unwrap();
        let world = world_matrices(&nodes, &locals, &order);
        // A point 0.1 in front of the eye centre (+z) turns to +x about the centre, then the
        // head lifts everything by 1 in y.
        let p = world[1].transform_point3(Vec3::new(0.3, 0.2, 0.6));
        assert!(close(p, Vec3::new(0.4, 1.2, 0.5)), "{p}");
        // The centre itself does not move.
        assert!(close(world[1].transform_point3(Vec3::new(0.3, 0.2, 0.5)), Vec3::new(0.3, 1.2, 0.5)));
    }

    #[test]
    fn compose_keeps_authored_rotation_replace_drops_it() {
        let tilt = Quat::from_rotation_z(0.3);
        let nodes = vec![TransformNode { rotation: tilt, ..Default::default() }];
        let zero =
            DrivenField { transform: 0, def: TransformDef::Rotation { axis: Vec3::X, angle_factor: 1.0 }, amount: 0.0 };
        let c = driven_local_matrices(&nodes, &[zero], TransformMode::Compose, ScaleReading::Offset);
        assert!(c[0].abs_diff_eq(Mat4::from_quat(tilt), 1e-6));
        let r = driven_local_matrices(&nodes, &[zero], TransformMode::Replace, ScaleReading::Offset);
        assert!(r[0].abs_diff_eq(Mat4::IDENTITY, 1e-6));
        let pitch = DrivenField { amount: 0.2, ..zero };
        let c = driven_local_matrices(&nodes, &[pitch], TransformMode::Compose, ScaleReading::Offset);
        assert!(c[0].abs_diff_eq(Mat4::from_quat(Quat::from_rotation_x(0.2) * tilt), 1e-6));
    }

    #[test]
    fn several_drivers_of_one_field_combine() {
        let nodes = vec![TransformNode { translation: Vec3::new(1.0, 0.0, 0.0), ..Default::default() }];
        let a = DrivenField { transform: 0, def: TransformDef::Translation(Vec3::Z), amount: 2.0 };
        let b = DrivenField { transform: 0, def: TransformDef::Translation(Vec3::Y), amount: -1.0 };
        let s = DrivenField { transform: 0, def: TransformDef::Scale(Vec3::ONE), amount: 0.5 };
        let m = driven_local_matrices(&nodes, &[a, b, s], TransformMode::Compose, ScaleReading::Offset);
        assert!(close(m[0].transform_point3(Vec3::ZERO), Vec3::new(1.0, -1.0, 2.0)));
        assert!(close(m[0].transform_vector3(Vec3::X), Vec3::new(1.5, 0.0, 0.0)));
        let m = driven_local_matrices(&nodes, &[a, b, s], TransformMode::Replace, ScaleReading::Factor);
        assert!(close(m[0].transform_point3(Vec3::ZERO), Vec3::new(0.0, -1.0, 2.0)));
        assert!(close(m[0].transform_vector3(Vec3::X), Vec3::new(0.5, 0.0, 0.0)));
        let y =
            DrivenField { transform: 0, def: TransformDef::Rotation { axis: Vec3::Y, angle_factor: 1.0 }, amount: 0.4 };
        let x = DrivenField { def: TransformDef::Rotation { axis: Vec3::X, angle_factor: 2.0 }, amount: 0.1, ..y };
        let m =
            driven_local_matrices(&[TransformNode::default()], &[y, x], TransformMode::Compose, ScaleReading::Offset);
        let want = Mat4::from_quat(Quat::from_rotation_y(0.4) * Quat::from_rotation_x(0.2));
        assert!(m[0].abs_diff_eq(want, 1e-6));
    }

    #[test]
    fn broken_hierarchies_are_reported() {
        let mut nodes = head_and_eye();
        nodes[0].parent = Some(1);
        assert!(topological_order(&nodes).unwrap_err().1.contains("cycle"));
        nodes[0].parent = Some(7);
        assert!(topological_order(&nodes).unwrap_err().1.contains("#7"));
        let ok = topological_order(&head_and_eye()).unwrap();
        assert_eq!(ok, vec![0, 1]);
    }
}

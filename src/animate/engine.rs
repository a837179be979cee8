//! [`Engine`]: an avatar prepared once, posed many times.
//!
//! Preparation validates every table against the avatar (typed [`AnimateError`]s naming the
//! table), compiles each FaceDefMesh into per-border integrals already scaled by the FAP's
//! FAPU ([`CompiledMesh`]), builds vertex -> triangle adjacency for the normals, and orders
//! the Transform hierarchy. A frame sums the rows of the active FAPs into one accumulator per
//! *movable* vertex (a vertex some table can move), then sets every movable vertex of a
//! geometry that a table moves in this or the previous frame to neutral + sum (so vertices
//! no longer moved return to neutral), recomputes normals only around the vertices whose
//! position changed, and re-transforms to world space only what changed unless the mesh's
//! world matrix changed (then the whole instance, four vertices at a time).

use std::sync::Arc;

use glam::{Mat3A, Mat4, Vec3, Vec3A, Vec4};

use crate::face::{Avatar, Pose, PosedMesh, TransformDef};
use crate::fap::frame::fap_label;
use crate::fap::tables::{self, FapUnit, NUM_EXPRESSIONS, NUM_FAPS, NUM_VISEMES};
use crate::fap::{FapFrame, FapSequence};

use super::clock::{Interpolation, Timeline};
use super::deform::{self, CompiledMesh};
use super::fit::{self, Fit};
use super::highlevel::HighLevelMix;
use super::normals::{CreaseScratch, CreaseTable, NormalCache, Recomputed};
use super::state::{FapState, Origin, StreamMemory};
use super::transform::{self, DrivenField};
use super::{AnimateError, FitScope, LrCopy, Options};

/// What drives a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    LowLevel(u8),
    Viseme(usize),
    Expression(usize),
}

impl Source {
    fn value(self, s: &FapState) -> f64 {
        match self {
            Source::LowLevel(f) => s.value(f),
            Source::Viseme(v) => s.visemes.get(v).copied().unwrap_or(0.0),
            Source::Expression(e) => s.expressions.get(e).copied().unwrap_or(0.0),
        }
    }

    /// Amplitude in the `init_face` base face (expressions only).
    fn base_value(self, s: &FapState) -> f64 {
        match self {
            Source::Expression(e) => s.base_expressions.get(e).copied().unwrap_or(0.0),
            _ => 0.0,
        }
    }

    fn is_high_level(self) -> bool {
        !matches!(self, Source::LowLevel(_))
    }

    /// A sent, non-zero low-level FAP: the ones that take priority over FAPs 1 / 2.
    fn has_priority(self, s: &FapState) -> bool {
        match self {
            Source::LowLevel(f) => s.origin(f) == Origin::Sent && s.value(f) != 0.0,
            _ => false,
        }
    }
}

#[derive(Clone, Debug)]
struct MeshDriver {
    source: Source,
    mesh: CompiledMesh,
    /// Each row's vertex as an index into its geometry's `movable` list.
    local: Vec<u32>,
}

#[derive(Clone, Debug)]
struct TransformDriver {
    source: Source,
    transform: usize,
    def: TransformDef,
    unit: f64,
}

#[derive(Clone, Debug)]
struct Rig {
    options: Options,
    meshes: Vec<MeshDriver>,
    transforms: Vec<TransformDriver>,
    fit: Option<Fit>,
    neutral: Vec<Vec<Vec3A>>,
    /// Per geometry: the vertices some table can move (ascending) and their neutral
    /// positions, parallel.
    movable: Vec<Vec<u32>>,
    movable_neutral: Vec<Vec<Vec3A>>,
    /// Whether the priority rule can make a row yield (some FAP 1 / 2 table deforms): only
    /// then do low-level rows mark their vertices.
    marks: bool,
    deformable: Vec<bool>,
    authored: Vec<Option<Vec<Vec3A>>>,
    /// Triangles and creaseAngle of each geometry (for [`Engine::corner_normals`]).
    triangles: Vec<Vec<[u32; 3]>>,
    crease_angles: Vec<f32>,
    instances: Vec<(usize, Option<usize>)>,
    nodes: Vec<crate::face::TransformNode>,
    /// Each Transform's authored local matrix (the undriven ones are copied each frame).
    authored_locals: Vec<Mat4>,
    order: Vec<usize>,
    /// Per Transform: handed off (see [`Engine::with_handed_off`]): left at its authored
    /// fields, its drives reported instead.
    handed_off: Vec<bool>,
}

#[derive(Clone, Debug)]
struct GeomState {
    /// Current local positions.
    pos: Vec<Vec3A>,
    /// Summed FaceDefMesh displacement of this frame per movable vertex (parallel to the
    /// rig's `movable`, padded with zeros to [`acc_len`]), zero outside a frame.
    acc: Vec<Vec3A>,
    /// Stamp of the frame in which a sent low-level FAP moved the movable vertex.
    priority: Vec<u32>,
    /// Whether a table moved the geometry this frame / the previous frame.
    active: bool,
    was_active: bool,
    /// Vertices whose position changed this frame: the first `dirty_len` of `dirty`, which
    /// has one slot per movable vertex (filled without a branch per vertex).
    dirty: Vec<u32>,
    dirty_len: usize,
    /// Vertices whose normal was recomputed this frame: `changed`, or every vertex of the
    /// normal cache's region when `changed_region` (not copied into `changed`).
    changed: Vec<u32>,
    changed_region: bool,
    normals: NormalCache,
}

/// Per-frame buffers of an [`Engine`].
#[derive(Clone, Debug)]
struct Scratch {
    geoms: Vec<GeomState>,
    stamp: u32,
    /// World matrix each instance was last written with, and its normal transform.
    worlds: Vec<Option<(Mat4, NormalXf)>>,
    drives: Vec<DrivenField>,
    /// This frame's drives of the handed-off Transforms.
    handed: Vec<DrivenField>,
    xf: transform::TransformScratch,
    locals: Vec<Mat4>,
    world: Vec<Mat4>,
    memory: StreamMemory,
    /// Crease tables per geometry, built on the first [`Engine::corner_normals`] call.
    crease: Vec<Option<CreaseTable>>,
    crease_scratch: CreaseScratch,
    /// Per geometry, the instance its changes are written into directly this frame.
    direct: Vec<Option<usize>>,
    pose: Pose,
}

/// The animation engine of one avatar (see the module doc). Cloning is cheap (the prepared
/// tables are shared); each clone has its own frame buffers, so clones can pose in parallel.
#[derive(Clone, Debug)]
pub struct Engine {
    rig: Arc<Rig>,
    scratch: Scratch,
}

fn bad(table: usize, fap_id: u8, part: String, rule: impl Into<String>) -> AnimateError {
    AnimateError::BadTable { table, fap_id, part, rule: rule.into() }
}

impl Engine {
    /// Prepare `avatar` with the default [`Options`].
    pub fn new(avatar: &Avatar) -> Result<Engine, AnimateError> {
        Engine::with_options(avatar, Options::default())
    }

    /// Prepare `avatar` with explicit options.
    pub fn with_options(avatar: &Avatar, options: Options) -> Result<Engine, AnimateError> {
        Engine::with_handed_off(avatar, options, &[])
    }

    /// [`Engine::with_options`], with the Transforms `handed_off` (indices into
    /// `avatar.transforms`) left at their authored fields: their FaceDefTransforms are
    /// evaluated each frame but not applied, and [`Engine::handed_off_drives`] gives them to
    /// a caller that moves those parts by other means (the body engine turns the skullbase
    /// joint by the head FAPs instead of the Transform that holds the whole body). An index
    /// past the Transforms is an error.
    pub fn with_handed_off(avatar: &Avatar, options: Options, handed_off: &[usize]) -> Result<Engine, AnimateError> {
        let mut handed = vec![false; avatar.transforms.len()];
        for &t in handed_off {
            match handed.get_mut(t) {
                Some(h) => *h = true,
                None => {
                    return Err(AnimateError::BadTransform {
                        transform: t,
                        rule: "handed off but does not exist".into(),
                    })
                }
            }
        }
        let order = transform::topological_order(&avatar.transforms)
            .map_err(|(transform, rule)| AnimateError::BadTransform { transform, rule })?;
        for (gi, g) in avatar.geometries.iter().enumerate() {
            if let Some((ti, t)) =
                g.triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&c| c as usize >= g.positions.len()))
            {
                return Err(AnimateError::BadGeometry {
                    geometry: gi,
                    rule: format!("triangle {ti} {t:?} indexes past the {} points", g.positions.len()),
                });
            }
        }
        let mut instances = Vec::with_capacity(avatar.instances.len());
        for (i, inst) in avatar.instances.iter().enumerate() {
            if inst.geometry >= avatar.geometries.len() {
                return Err(AnimateError::BadInstance {
                    instance: i,
                    rule: format!("geometry #{} does not exist", inst.geometry),
                });
            }
            if let Some(p) = inst.parent.filter(|&p| p >= avatar.transforms.len()) {
                return Err(AnimateError::BadInstance {
                    instance: i,
                    rule: format!("parent Transform #{p} does not exist"),
                });
            }
            instances.push((inst.geometry, inst.parent));
        }
        let mut meshes: Vec<MeshDriver> = Vec::new();
        let mut transforms = Vec::new();
        let mut deformable = vec![false; avatar.geometries.len()];
        for (ti, table) in avatar.tables.iter().enumerate() {
            let id = table.fap_id;
            let sel = usize::from(table.high_level_select);
            let source = match id {
                1 if (1..NUM_VISEMES).contains(&sel) => Source::Viseme(sel),
                2 if (1..NUM_EXPRESSIONS).contains(&sel) => Source::Expression(sel),
                1 | 2 => {
                    let max = if id == 1 { NUM_VISEMES - 1 } else { NUM_EXPRESSIONS - 1 };
                    return Err(bad(ti, id, String::new(), format!("highLevelSelect {sel} outside 1..={max}")));
                }
                3..=68 => Source::LowLevel(id),
                _ => return Err(bad(ti, id, String::new(), "fapID outside 1..=68")),
            };
            let unit = unit_size(avatar, ti, id)?;
            for (mi, m) in table.meshes.iter().enumerate() {
                let part = format!(" faceDefMesh #{mi}");
                let Some(g) = avatar.geometries.get(m.geometry) else {
                    return Err(bad(ti, id, part, format!("geometry #{} does not exist", m.geometry)));
                };
                deform::validate(m, g.positions.len()).map_err(|rule| bad(ti, id, part, rule))?;
                if let Some(d) = deformable.get_mut(m.geometry) {
                    *d = true;
                }
                meshes.push(MeshDriver {
                    source,
                    mesh: CompiledMesh::new(m, unit, options.sign, options.out_of_range),
                    local: Vec::new(),
                });
            }
            for (xi, x) in table.transforms.iter().enumerate() {
                let part = format!(" faceDefTransform #{xi}");
                if x.transform >= avatar.transforms.len() {
                    return Err(bad(ti, id, part, format!("Transform #{} does not exist", x.transform)));
                }
                let finite = match x.def {
                    TransformDef::Rotation { axis, angle_factor } => {
                        if axis.length_squared() == 0.0 {
                            return Err(bad(ti, id, part, "rotationDef axis is zero"));
                        }
                        axis.is_finite() && angle_factor.is_finite()
                    }
                    TransformDef::Scale(v) | TransformDef::Translation(v) => v.is_finite(),
                };
                if !finite {
                    return Err(bad(ti, id, part, "definition is not finite"));
                }
                transforms.push(TransformDriver { source, transform: x.transform, def: x.def, unit });
            }
        }
        // Low-level drivers first: the priority rule needs their vertices marked first.
        meshes.sort_by_key(|m| m.source.is_high_level());
        let fit = match (&avatar.fit, options.fit_scope) {
            (Some(t), FitScope::AllUnsent | FitScope::MaskType2Only) => Some(Fit::new(t)?),
            _ => None,
        };
        let neutral: Vec<Vec<Vec3A>> =
            avatar.geometries.iter().map(|g| g.positions.iter().map(|&p| Vec3A::from(p)).collect()).collect();
        // Authored normals are used for geometries no table deforms; deformed ones get
        // computed normals throughout so that moving and resting parts match.
        let authored: Vec<Option<Vec<Vec3A>>> = avatar
            .geometries
            .iter()
            .zip(deformable.iter())
            .map(|(g, &d)| {
                g.normals
                    .as_ref()
                    .filter(|n| !d && n.len() == g.positions.len())
                    .map(|n| n.iter().map(|&v| Vec3A::from(v)).collect())
            })
            .collect();
        // The vertices each geometry's tables can move: the normal cache's region.
        let mut movable: Vec<Vec<u32>> = vec![Vec::new(); avatar.geometries.len()];
        for d in &meshes {
            if let Some(m) = movable.get_mut(d.mesh.geometry) {
                m.extend_from_slice(&d.mesh.coord_index);
            }
        }
        for m in &mut movable {
            m.sort_unstable();
            m.dedup();
        }
        // Vertex -> index in its geometry's movable list.
        let local_of: Vec<Vec<u32>> = movable
            .iter()
            .zip(avatar.geometries.iter())
            .map(|(m, g)| {
                let mut map = vec![0u32; g.positions.len()];
                for (k, &v) in m.iter().enumerate() {
                    if let Some(x) = map.get_mut(v as usize) {
                        *x = k as u32;
                    }
                }
                map
            })
            .collect();
        for d in &mut meshes {
            let map = local_of.get(d.mesh.geometry).map_or(&[][..], |m| &m[..]);
            d.local = d.mesh.coord_index.iter().map(|&v| map.get(v as usize).copied().unwrap_or(0)).collect();
        }
        let movable_neutral: Vec<Vec<Vec3A>> = movable
            .iter()
            .zip(neutral.iter())
            .map(|(m, n)| m.iter().map(|&v| n.get(v as usize).copied().unwrap_or(Vec3A::ZERO)).collect())
            .collect();
        let marks = options.high_level == HighLevelMix::LowLevelPriority
            && meshes.iter().any(|d| d.source.is_high_level() && !d.mesh.is_empty());
        let geoms = avatar
            .geometries
            .iter()
            .zip(neutral.iter())
            .zip(movable.iter())
            .map(|((g, pos), m)| GeomState {
                pos: pos.clone(),
                acc: vec![Vec3A::ZERO; acc_len(m.len())],
                priority: vec![0; m.len()],
                active: false,
                was_active: false,
                dirty: vec![0; m.len()],
                dirty_len: 0,
                changed: Vec::new(),
                changed_region: false,
                normals: NormalCache::with_region(pos, &g.triangles, m),
            })
            .collect::<Vec<_>>();
        let pose = Pose {
            meshes: instances
                .iter()
                .enumerate()
                .map(|(i, &(g, _))| PosedMesh { instance: i, geometry: g, positions: Vec::new(), normals: Vec::new() })
                .collect(),
        };
        let worlds = vec![None; instances.len()];
        let rig = Rig {
            options,
            meshes,
            transforms,
            fit,
            neutral,
            movable,
            movable_neutral,
            marks,
            deformable,
            authored,
            triangles: avatar.geometries.iter().map(|g| g.triangles.clone()).collect(),
            crease_angles: avatar.geometries.iter().map(|g| g.crease_angle).collect(),
            instances,
            nodes: avatar.transforms.clone(),
            authored_locals: transform::authored_local_matrices(&avatar.transforms),
            order,
            handed_off: handed,
        };
        let scratch = Scratch {
            geoms,
            stamp: 0,
            worlds,
            drives: Vec::new(),
            handed: Vec::new(),
            xf: transform::TransformScratch::default(),
            locals: Vec::new(),
            world: Vec::new(),
            memory: StreamMemory::new(options.high_level, options.init_face),
            crease: vec![None; avatar.geometries.len()],
            crease_scratch: CreaseScratch::default(),
            direct: Vec::new(),
            pose,
        };
        Ok(Engine { rig: Arc::new(rig), scratch })
    }

    /// Start a new stream: forget the viseme / expression definitions and the base face
    /// that [`Engine::pose`] accumulated.
    pub fn reset_stream(&mut self) {
        self.scratch.memory.reset();
    }

    /// The high-level memory of the stream [`Engine::pose`] is playing.
    pub fn stream_memory(&self) -> &StreamMemory {
        &self.scratch.memory
    }

    /// The options the engine was prepared with.
    pub fn options(&self) -> &Options {
        &self.rig.options
    }

    /// Complete a state in place: FIT for unsent FAPs (per [`FitScope`]), then the
    /// left/right copy fallback (per [`LrCopy`]) for what the FIT did not compute.
    pub fn complete(&self, state: &mut FapState) {
        let scope = self.rig.options.fit_scope;
        if let Some(fit) = &self.rig.fit {
            let s = state.clone();
            fit.complete(state, |f| match scope {
                FitScope::AllUnsent => true,
                FitScope::MaskType2Only => fit::in_mask_type_2_group(&s, f),
                FitScope::Off => false,
            });
        }
        let s = state.clone();
        match self.rig.options.lr_copy {
            LrCopy::Off => 0,
            LrCopy::MaskType2 => fit::copy_left_right(state, |f| fit::in_mask_type_2_group(&s, f)),
            LrCopy::Always => fit::copy_left_right(state, |_| true),
        };
    }

    /// Pose the next decoded frame of a stream: its state with the stream's high-level
    /// definitions and base face ([`StreamMemory`], kept by the engine across calls), then
    /// completion ([`Engine::complete`]), then [`Engine::update`].
    pub fn pose(&mut self, frame: &FapFrame) -> Pose {
        let mut s = self.scratch.memory.state(frame);
        self.complete(&mut s);
        self.update(&s).clone()
    }

    /// Pose a state as given (no completion) and return the engine's own buffers: the
    /// allocation-free path for players.
    ///
    /// Work follows what changed: the FaceDefMesh rows of the FAPs that are not 0, one check
    /// per movable vertex of the geometries those FAPs (or the previous frame's) move, the
    /// triangles and normals around the vertices whose position differs from the previous
    /// frame, and the world transform of those vertices unless the mesh's world matrix
    /// changed (then the whole instance).
    pub fn update(&mut self, state: &FapState) -> &Pose {
        let rig = &*self.rig;
        let sc = &mut self.scratch;
        sc.stamp = sc.stamp.wrapping_add(1);
        if sc.stamp == 0 {
            for g in &mut sc.geoms {
                g.priority.fill(0);
            }
            sc.stamp = 1;
        }
        let stamp = sc.stamp;
        let priority = rig.options.high_level == HighLevelMix::LowLevelPriority;
        // Low-level rows mark their vertices only if a FAP 1 / 2 row of this frame may yield.
        let marks = rig.marks
            && rig
                .meshes
                .iter()
                .any(|d| d.source.is_high_level() && !d.mesh.is_empty() && d.source.value(state) != 0.0);
        for d in &rig.meshes {
            let f = d.source.value(state);
            let base = d.source.base_value(state);
            if (f == 0.0 && base == 0.0) || d.mesh.is_empty() {
                continue;
            }
            let Some(g) = sc.geoms.get_mut(d.mesh.geometry) else { continue };
            g.active = true;
            if base != 0.0 {
                // The init_face base face: under everything, never yielding.
                let seg = d.mesh.segment(base);
                let (_, cum, slope) = d.mesh.interval(seg.interval);
                accumulate(&mut g.acc, &mut g.priority, (&d.local, cum, slope), seg.offset, stamp, Accumulate::Plain);
                if f == 0.0 {
                    continue;
                }
            }
            let seg = d.mesh.segment(f);
            let (_, cum, slope) = d.mesh.interval(seg.interval);
            let mode = if marks && d.source.has_priority(state) {
                Accumulate::Mark
            } else if priority && d.source.is_high_level() {
                Accumulate::Yield
            } else {
                Accumulate::Plain
            };
            if let (Accumulate::Plain, Some(t)) = (mode, d.mesh.from_zero(seg)) {
                // disp = slope x F: the integrals are not read (half the memory traffic).
                accumulate_slope(&mut g.acc, &d.local, slope, t);
                continue;
            }
            accumulate(&mut g.acc, &mut g.priority, (&d.local, cum, slope), seg.offset, stamp, mode);
        }
        drives_into(rig, state, &mut sc.drives);
        hand_off(rig, &mut sc.drives, &mut sc.handed);
        if !rig.nodes.is_empty() {
            transform::driven_local_matrices_from(
                &rig.authored_locals,
                &rig.nodes,
                &sc.drives,
                rig.options.transform_mode,
                rig.options.scale_reading,
                &mut sc.xf,
                &mut sc.locals,
            );
            transform::world_matrices_into(&rig.nodes, &sc.locals, &rig.order, &mut sc.world);
        }
        // A geometry whose instance stays in its parent's frame (world matrix the identity, now
        // and when last written) writes its moved vertices and normals into that instance's
        // pose as it computes them; the instance loop below skips it.
        sc.direct.clear();
        sc.direct.resize(sc.geoms.len(), None);
        for (i, &(gi, parent)) in rig.instances.iter().enumerate() {
            let m = parent.and_then(|p| sc.world.get(p).copied()).unwrap_or(Mat4::IDENTITY);
            let (Some(g), Some(out), Some(Some((w, _))), Some(slot)) =
                (sc.geoms.get(gi), sc.pose.meshes.get(i), sc.worlds.get(i), sc.direct.get_mut(gi))
            else {
                continue;
            };
            if slot.is_none()
                && m == Mat4::IDENTITY
                && *w == m
                && out.positions.len() == g.pos.len()
                && out.normals.len() == g.pos.len()
            {
                *slot = Some(i);
            }
        }
        for (gi, g) in sc.geoms.iter_mut().enumerate() {
            g.dirty_len = 0;
            g.changed.clear();
            g.changed_region = false;
            let direct = sc.direct.get(gi).copied().flatten().and_then(|i| sc.pose.meshes.get_mut(i));
            let (out_pos, out_normals): (&mut [Vec3], &mut [Vec3]) = match direct {
                Some(o) => (&mut o.positions, &mut o.normals),
                None => (&mut [], &mut []),
            };
            let (Some(true), Some(movable), Some(neutral)) =
                (rig.deformable.get(gi), rig.movable.get(gi), rig.movable_neutral.get(gi))
            else {
                continue;
            };
            let GeomState { pos, acc, dirty, dirty_len, changed, changed_region, normals, active, was_active, .. } = g;
            // A geometry no table moved in this frame nor in the previous one is at rest.
            if *active || *was_active {
                // Every movable vertex: neutral + this frame's sum (zero if no row reached
                // it, which returns it to neutral); the sums are reset for the next frame.
                let (pos, dirty): (&mut [Vec3A], &mut [u32]) = (pos, dirty);
                let mut len = 0;
                for ((&v, &n), a) in movable.iter().zip(neutral.iter()).zip(acc.iter_mut()) {
                    let q = n + *a;
                    *a = Vec3A::ZERO;
                    if let Some(p) = pos.get_mut(v as usize) {
                        let moved = q != *p;
                        if moved {
                            *p = q;
                        }
                        if let Some(o) = out_pos.get_mut(v as usize) {
                            *o = (*p).into();
                        }
                        if let Some(d) = dirty.get_mut(len) {
                            *d = v;
                        }
                        len += usize::from(moved);
                    }
                }
                *dirty_len = len;
            }
            *was_active = std::mem::take(active);
            let recomputed = normals.update_lazy(pos, dirty.get(..*dirty_len).unwrap_or(&[]), changed, |v, n| {
                if let Some(o) = out_normals.get_mut(v as usize) {
                    *o = n.into();
                }
            });
            *changed_region = recomputed == Recomputed::Region;
        }
        for (i, &(gi, parent)) in rig.instances.iter().enumerate() {
            if sc.direct.get(gi) == Some(&Some(i)) {
                continue;
            }
            let m = parent.and_then(|p| sc.world.get(p).copied()).unwrap_or(Mat4::IDENTITY);
            let (Some(g), Some(out), Some(last)) = (sc.geoms.get(gi), sc.pose.meshes.get_mut(i), sc.worlds.get_mut(i))
            else {
                continue;
            };
            let normal_src: &[Vec3A] = match rig.authored.get(gi) {
                Some(Some(n)) => n,
                _ => g.normals.normals(),
            };
            match *last {
                Some((w, nm)) if w == m && out.positions.len() == g.pos.len() => {
                    let dirty = g.dirty.get(..g.dirty_len).unwrap_or(&[]);
                    let changed = if g.changed_region { g.normals.region_vertices() } else { &g.changed[..] };
                    if m == Mat4::IDENTITY {
                        // A mesh in its parent's frame (the usual case): the product by the
                        // identity is the vector itself (up to the sign of a zero).
                        copy_at(dirty, &g.pos, &mut out.positions);
                        copy_at(changed, normal_src, &mut out.normals);
                        continue;
                    }
                    for &v in dirty {
                        if let (Some(o), Some(&p)) = (out.positions.get_mut(v as usize), g.pos.get(v as usize)) {
                            *o = m.transform_point3a(p).into();
                        }
                    }
                    for &v in changed {
                        if let (Some(o), Some(&n)) = (out.normals.get_mut(v as usize), normal_src.get(v as usize)) {
                            *o = nm.apply(n);
                        }
                    }
                }
                _ => {
                    let nm = normal_matrix(m);
                    out.positions.resize(g.pos.len(), Vec3::ZERO);
                    transform_points(&m, &g.pos, &mut out.positions);
                    out.normals.resize(normal_src.len(), Vec3::ZERO);
                    if nm.renormalise {
                        for (o, &n) in out.normals.iter_mut().zip(normal_src.iter()) {
                            *o = (nm.mat * n).try_normalize().unwrap_or(Vec3A::Z).into();
                        }
                    } else {
                        transform_vectors(&nm.mat, normal_src, &mut out.normals);
                    }
                    *last = Some((m, nm));
                }
            }
        }
        &sc.pose
    }

    /// The pose of the last [`Engine::update`] (empty meshes before the first).
    pub fn last_pose(&self) -> &Pose {
        &self.scratch.pose
    }

    /// The drives of the handed-off Transforms ([`Engine::with_handed_off`]) in the last
    /// [`Engine::update`], in table order.
    pub fn handed_off_drives(&self) -> &[DrivenField] {
        &self.scratch.handed
    }

    /// World-space normals of every triangle corner of mesh instance `instance` in the
    /// current pose (the last [`Engine::update`] / [`Engine::pose`]), with the geometry's
    /// VRML `creaseAngle` applied ([`CreaseTable`]): `out[t][k]` is the normal of corner `k`
    /// of triangle `t`, parallel to the geometry's `triangles`. [`Pose`] normals are one per
    /// vertex and therefore smooth everywhere; a renderer that honours creases reads these
    /// instead. Authored normals (geometries no table deforms) are used as given, per
    /// vertex, as VRML97 ignores creaseAngle when normals are supplied. The first call per
    /// geometry classifies its corners (O(corners x valence)); later calls cost one pass
    /// over the triangles and corners.
    pub fn corner_normals(&mut self, instance: usize, out: &mut Vec<[Vec3; 3]>) -> Result<(), AnimateError> {
        let rig = &*self.rig;
        let sc = &mut self.scratch;
        let Some(&(gi, _)) = rig.instances.get(instance) else {
            return Err(AnimateError::Mismatch(format!("mesh instance #{instance} does not exist")));
        };
        let (Some(g), Some(tris), Some(slot)) = (sc.geoms.get(gi), rig.triangles.get(gi), sc.crease.get_mut(gi)) else {
            return Err(AnimateError::Mismatch(format!("geometry #{gi} does not exist")));
        };
        let nm = match sc.worlds.get(instance).copied().flatten() {
            Some((_, nm)) => nm,
            None => NormalXf { mat: Mat3A::IDENTITY, renormalise: false },
        };
        if let Some(Some(authored)) = rig.authored.get(gi) {
            out.clear();
            out.extend(tris.iter().map(|t| t.map(|c| authored.get(c as usize).map_or(Vec3::Z, |&n| nm.apply(n)))));
            return Ok(());
        }
        let neutral = rig.neutral.get(gi).map_or(&[][..], |n| &n[..]);
        let angle = rig.crease_angles.get(gi).copied().unwrap_or(0.0);
        let table = slot.get_or_insert_with(|| CreaseTable::new(neutral, tris, angle));
        table.corner_normals(&g.pos, tris, &mut sc.crease_scratch, |n| nm.apply(n), out);
        Ok(())
    }

    /// The avatar deformed by `state` (posed as given, no completion): each geometry's points
    /// become its deformed local positions (computed normals replace authored ones on
    /// deformed geometries), and the driven Transform fields are written into the
    /// Transforms. Tables, FIT, names and the *neutral* feature points are kept (so the FAPU,
    /// measured on the neutral face, stay those of the original), so the result loads back as
    /// an avatar in this pose. `avatar` must be the one the engine was prepared from.
    pub fn deformed_avatar(&mut self, avatar: &Avatar, state: &FapState) -> Result<Avatar, AnimateError> {
        let same = avatar.geometries.len() == self.rig.neutral.len()
            && avatar.transforms.len() == self.rig.nodes.len()
            && avatar.geometries.iter().zip(self.rig.neutral.iter()).all(|(g, n)| g.positions.len() == n.len());
        if !same {
            return Err(AnimateError::Mismatch("the avatar is not the one the engine was prepared from".into()));
        }
        self.update(state);
        let mut out = avatar.clone();
        for (gi, (g, st)) in out.geometries.iter_mut().zip(self.scratch.geoms.iter()).enumerate() {
            if self.rig.deformable.get(gi) != Some(&true) {
                continue;
            }
            g.positions = st.pos.iter().map(|&p| Vec3::from(p)).collect();
            if g.normals.is_some() {
                g.normals = Some(st.normals.normals().iter().map(|&n| Vec3::from(n)).collect());
            }
        }
        let rig = &*self.rig;
        let mut applied = drives(rig, state);
        hand_off(rig, &mut applied, &mut Vec::new());
        out.transforms =
            transform::driven_nodes(&rig.nodes, &applied, rig.options.transform_mode, rig.options.scale_reading);
        Ok(out)
    }

    /// A [`Timeline`] of `sequence` completed by this engine's FIT / left-right rules.
    pub fn timeline(&self, sequence: &FapSequence) -> Result<Timeline, AnimateError> {
        let memory = StreamMemory::new(self.rig.options.high_level, self.rig.options.init_face);
        Timeline::with_memory(sequence, super::clock::Hold::Previous, memory, |s| self.complete(s))
    }

    /// Poses of `sequence` at `fps` output frames per second, interpolated between decoded
    /// frames (see [`Timeline`]).
    pub fn poses<'a>(
        &'a mut self,
        sequence: &FapSequence,
        fps: f64,
        interpolation: Interpolation,
    ) -> Result<impl Iterator<Item = Pose> + 'a, AnimateError> {
        let timeline = self.timeline(sequence)?;
        let times = timeline.sample_times(fps)?;
        Ok(times.map(move |t| {
            let s = timeline.sample(t, interpolation);
            self.update(&s).clone()
        }))
    }
}

/// The Transform fields driven by `state` (priority rule of [`HighLevelMix`] applied).
fn drives(rig: &Rig, state: &FapState) -> Vec<DrivenField> {
    let mut out = Vec::with_capacity(rig.transforms.len());
    drives_into(rig, state, &mut out);
    out
}

/// [`drives`] into a reused buffer (cleared first).
fn drives_into(rig: &Rig, state: &FapState, drives: &mut Vec<DrivenField>) {
    drives.clear();
    let priority = rig.options.high_level == HighLevelMix::LowLevelPriority;
    let replace = rig.options.transform_mode == transform::TransformMode::Replace;
    for d in &rig.transforms {
        let base = d.source.base_value(state);
        if base != 0.0 {
            drives.push(DrivenField { transform: d.transform, def: d.def, amount: base * d.unit });
        }
        let set = match d.source {
            Source::LowLevel(f) => state.get(f).is_some(),
            _ => d.source.value(state) != 0.0,
        };
        let f = d.source.value(state);
        if !set || (f == 0.0 && !replace) {
            continue;
        }
        if priority
            && d.source.is_high_level()
            && rig.transforms.iter().any(|o| {
                o.transform == d.transform
                    && std::mem::discriminant(&o.def) == std::mem::discriminant(&d.def)
                    && o.source.has_priority(state)
            })
        {
            continue;
        }
        drives.push(DrivenField { transform: d.transform, def: d.def, amount: f * d.unit });
    }
}

/// Move the drives of handed-off Transforms from `drives` into `handed` (cleared first).
fn hand_off(rig: &Rig, drives: &mut Vec<DrivenField>, handed: &mut Vec<DrivenField>) {
    handed.clear();
    if !rig.handed_off.contains(&true) {
        return;
    }
    drives.retain(|d| {
        let off = rig.handed_off.get(d.transform) == Some(&true);
        if off {
            handed.push(*d);
        }
        !off
    });
}

/// Length of a geometry's accumulator for `movable` vertices: the next power of two (at least
/// [`MIN_ACC`]), so that [`accumulate_slope`] can mask its row indices into a fixed-size array
/// instead of checking each against the length. The padding stays zero (no row names it).
fn acc_len(movable: usize) -> usize {
    movable.max(MIN_ACC).checked_next_power_of_two().unwrap_or(movable)
}

/// Smallest accumulator length ([`acc_len`]).
const MIN_ACC: usize = 16;

/// Add `slope * f` of every row to its movable vertex's sum: [`accumulate`]'s plain mode for
/// an interval with a border at 0 ([`CompiledMesh::from_zero`]). An accumulator of a power-of-
/// two length up to 2^24 ([`acc_len`]) takes [`slope_rows`], whose indices need no bounds
/// check (an index past `acc` would wrap there; the engine builds none), others the checked
/// loop (which skips such indices).
#[inline]
fn accumulate_slope(acc: &mut [Vec3A], index: &[u32], slope: &[Vec3A], f: f32) {
    macro_rules! sized {
        ($($n:literal)*) => {
            match acc.len() {
                $($n => {
                    if let Ok(a) = <&mut [Vec3A; $n]>::try_from(&mut *acc) {
                        return slope_rows(a, index, slope, f);
                    }
                })*
                _ => {}
            }
        };
    }
    sized!(16 32 64 128 256 512 1024 2048 4096 8192 16384 32768 65536 131072 262144 524288 1048576
        2097152 4194304 8388608 16777216);
    let (i2, d2) = (index.chunks_exact(2), slope.chunks_exact(2));
    let pairs = i2.len().min(d2.len());
    for (i, d) in i2.zip(d2) {
        let (&[i0, i1], &[d0, d1]) = (i, d) else { continue };
        if let Some(a) = acc.get_mut(i0 as usize) {
            *a += d0 * f;
        }
        if let Some(a) = acc.get_mut(i1 as usize) {
            *a += d1 * f;
        }
    }
    for (&v, &d) in index.iter().zip(slope).skip(2 * pairs) {
        if let Some(a) = acc.get_mut(v as usize) {
            *a += d * f;
        }
    }
}

/// [`accumulate_slope`] into an accumulator of `N` (a power of two) slots: each index is
/// masked by `N - 1`, which the compiler sees is in bounds, so the loop has no length check
/// per row (the human's face rows: 10.7 -> 8.7 instructions a row). The engine's indices are below the
/// geometry's movable count, itself at most `N`, so the mask never changes one; the same
/// products and sums in row order as the checked loop, so the same bits.
#[inline(never)]
fn slope_rows<const N: usize>(acc: &mut [Vec3A; N], index: &[u32], slope: &[Vec3A], f: f32) {
    let mask = N.wrapping_sub(1);
    let (i2, d2) = (index.chunks_exact(2), slope.chunks_exact(2));
    let pairs = i2.len().min(d2.len());
    for (i, d) in i2.zip(d2) {
        let (&[i0, i1], &[d0, d1]) = (i, d) else { continue };
        if let Some(a) = acc.get_mut(i0 as usize & mask) {
            *a += d0 * f;
        }
        if let Some(a) = acc.get_mut(i1 as usize & mask) {
            *a += d1 * f;
        }
    }
    for (&v, &d) in index.iter().zip(slope).skip(2 * pairs) {
        if let Some(a) = acc.get_mut(v as usize & mask) {
            *a += d * f;
        }
    }
}

/// How one table's rows enter the accumulators ([`HighLevelMix::LowLevelPriority`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Accumulate {
    /// Add.
    Plain,
    /// Add and mark the vertex as moved by a sent low-level FAP.
    Mark,
    /// Add unless a sent low-level FAP moved the vertex (FAPs 1 / 2).
    Yield,
}

/// Add `cum + slope * t` of every row to its movable vertex's sum (rows name indices into
/// the geometry's movable list). One loop per mode, so the per-row work has no mode branch.
#[inline]
fn accumulate(
    acc: &mut [Vec3A],
    priority: &mut [u32],
    (index, cum, slope): (&[u32], &[Vec3A], &[Vec3A]),
    t: f32,
    stamp: u32,
    mode: Accumulate,
) {
    let rows = index.iter().zip(cum.iter().zip(slope.iter()));
    match mode {
        Accumulate::Plain => {
            // Two rows per step (in row order), for the loop overhead.
            let (i2, c2, d2) = (index.chunks_exact(2), cum.chunks_exact(2), slope.chunks_exact(2));
            let pairs = i2.len().min(c2.len()).min(d2.len());
            for ((i, c), d) in i2.zip(c2).zip(d2) {
                let (&[i0, i1], &[c0, c1], &[d0, d1]) = (i, c, d) else { continue };
                if let Some(a) = acc.get_mut(i0 as usize) {
                    *a += c0 + d0 * t;
                }
                if let Some(a) = acc.get_mut(i1 as usize) {
                    *a += c1 + d1 * t;
                }
            }
            for (&v, (&c, &d)) in rows.skip(2 * pairs) {
                if let Some(a) = acc.get_mut(v as usize) {
                    *a += c + d * t;
                }
            }
        }
        Accumulate::Mark => {
            for (&v, (&c, &d)) in rows {
                if let (Some(a), Some(p)) = (acc.get_mut(v as usize), priority.get_mut(v as usize)) {
                    *p = stamp;
                    *a += c + d * t;
                }
            }
        }
        Accumulate::Yield => {
            for (&v, (&c, &d)) in rows {
                if let (Some(a), Some(&p)) = (acc.get_mut(v as usize), priority.get(v as usize)) {
                    if p != stamp {
                        *a += c + d * t;
                    }
                }
            }
        }
    }
}

/// [`Engine::deformed_avatar`] for one decoded frame, with completion (FIT, left/right copy).
pub fn deform_avatar(avatar: &Avatar, frame: &FapFrame, options: Options) -> Result<Avatar, AnimateError> {
    let mut engine = Engine::with_options(avatar, options)?;
    let mut state = engine.scratch.memory.state(frame);
    engine.complete(&mut state);
    engine.deformed_avatar(avatar, &state)
}

/// Size of the unit of FAP `id` for table `table` (1 for FAPs 1 / 2).
fn unit_size(avatar: &Avatar, table: usize, id: u8) -> Result<f64, AnimateError> {
    let unit = tables::fap(id).map_or(FapUnit::None, |f| f.unit);
    let size = match (unit, avatar.fapu) {
        (FapUnit::None, _) => 1.0,
        (FapUnit::Au, None) => tables::ANGLE_UNIT_RAD,
        (u, Some(fapu)) => fapu.size(u),
        (u, None) => {
            return Err(AnimateError::MissingFapu { table, fap: fap_label(id), unit: u.name() });
        }
    };
    if !(size.is_finite() && size > 0.0) {
        return Err(bad(table, id, String::new(), format!("FAPU {} = {size} is not positive", unit.name())));
    }
    debug_assert!(usize::from(id) <= NUM_FAPS);
    Ok(size)
}

/// How normals go to world space: the inverse-transpose of the upper 3x3, renormalised
/// unless it is a rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
struct NormalXf {
    mat: Mat3A,
    renormalise: bool,
}

impl NormalXf {
    #[inline]
    fn apply(self, n: Vec3A) -> Vec3 {
        let r = self.mat * n;
        if self.renormalise {
            r.try_normalize().unwrap_or(Vec3A::Z).into()
        } else {
            r.into()
        }
    }
}

/// `out[v] = src[v]` for each listed vertex `v` (indices past either slice are skipped).
#[inline]
fn copy_at(vertices: &[u32], src: &[Vec3A], out: &mut [Vec3]) {
    for &v in vertices {
        if let (Some(o), Some(&p)) = (out.get_mut(v as usize), src.get(v as usize)) {
            *o = p.into();
        }
    }
}

/// Four lanes of `x`, `y`, `z` of four vectors (structure of arrays).
#[inline(always)]
fn lanes(a: Vec3A, b: Vec3A, c: Vec3A, d: Vec3A) -> [Vec4; 3] {
    [Vec4::new(a.x, b.x, c.x, d.x), Vec4::new(a.y, b.y, c.y, d.y), Vec4::new(a.z, b.z, c.z, d.z)]
}

/// Lane-wise `(x * a[k] + y * b[k]) + z * c[k]` for k = 0, 1, 2 (the rows of a 3x3 product
/// of four vectors at a time, with splatted matrix entries).
#[inline(always)]
fn combine(x: Vec4, y: Vec4, z: Vec4, a: [Vec4; 3], b: [Vec4; 3], c: [Vec4; 3]) -> [Vec4; 3] {
    let ([a0, a1, a2], [b0, b1, b2], [c0, c1, c2]) = (a, b, c);
    [(x * a0 + y * b0) + z * c0, (x * a1 + y * b1) + z * c1, (x * a2 + y * b2) + z * c2]
}

/// `out[i] = m.transform_point3a(src[i])`, four points at a time in structure-of-arrays
/// form (the same products and sums per lane, so the same bits).
fn transform_points(m: &Mat4, src: &[Vec3A], out: &mut [Vec3]) {
    let col = |c: Vec4| [Vec4::splat(c.x), Vec4::splat(c.y), Vec4::splat(c.z)];
    let (m0, m1, m2, m3) = (col(m.x_axis), col(m.y_axis), col(m.z_axis), col(m.w_axis));
    let mut s4 = src.chunks_exact(4);
    let mut o4 = out.chunks_exact_mut(4);
    for (s, o) in (&mut s4).zip(&mut o4) {
        let (&[a, b, c, d], [oa, ob, oc, od]) = (s, o) else { continue };
        let [x, y, z] = lanes(a, b, c, d);
        let ([c0, c1, c2], [t0, t1, t2]) = (combine(x, y, z, m0, m1, m2), m3);
        let (r0, r1, r2) = (c0 + t0, c1 + t1, c2 + t2);
        *oa = Vec3::new(r0.x, r1.x, r2.x);
        *ob = Vec3::new(r0.y, r1.y, r2.y);
        *oc = Vec3::new(r0.z, r1.z, r2.z);
        *od = Vec3::new(r0.w, r1.w, r2.w);
    }
    for (o, &p) in o4.into_remainder().iter_mut().zip(s4.remainder()) {
        *o = m.transform_point3a(p).into();
    }
}

/// `out[i] = (mat * src[i]).into()`, four vectors at a time (as [`transform_points`]).
fn transform_vectors(mat: &Mat3A, src: &[Vec3A], out: &mut [Vec3]) {
    let col = |c: Vec3A| [Vec4::splat(c.x), Vec4::splat(c.y), Vec4::splat(c.z)];
    let (m0, m1, m2) = (col(mat.x_axis), col(mat.y_axis), col(mat.z_axis));
    let mut s4 = src.chunks_exact(4);
    let mut o4 = out.chunks_exact_mut(4);
    for (s, o) in (&mut s4).zip(&mut o4) {
        let (&[a, b, c, d], [oa, ob, oc, od]) = (s, o) else { continue };
        let [x, y, z] = lanes(a, b, c, d);
        let [r0, r1, r2] = combine(x, y, z, m0, m1, m2);
        *oa = Vec3::new(r0.x, r1.x, r2.x);
        *ob = Vec3::new(r0.y, r1.y, r2.y);
        *oc = Vec3::new(r0.z, r1.z, r2.z);
        *od = Vec3::new(r0.w, r1.w, r2.w);
    }
    for (o, &n) in o4.into_remainder().iter_mut().zip(s4.remainder()) {
        *o = (*mat * n).into();
    }
}

fn normal_matrix(m: Mat4) -> NormalXf {
    let a = Mat3A::from_mat4(m);
    if (a.transpose() * a).abs_diff_eq(Mat3A::IDENTITY, 1e-5) {
        NormalXf { mat: a, renormalise: false }
    } else {
        NormalXf { mat: a.inverse().transpose(), renormalise: true }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    /// The chunked transforms give the per-vertex glam results bit for bit, remainders included.
    #[test]
    fn chunked_transforms_equal_per_vertex_glam() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(1.5, 0.75, 2.0),
            Quat::from_euler(glam::EulerRot::YXZ, 0.3, -1.1, 0.7),
            Vec3::new(-3.0, 0.25, 9.0),
        );
        let r = Mat3A::from_quat(Quat::from_rotation_y(0.9) * Quat::from_rotation_x(-0.4));
        for n in [0usize, 1, 3, 4, 5, 8, 11] {
            let src: Vec<Vec3A> = (0..n)
                .map(|i| {
                    let f = i as f32;
                    Vec3A::new(f * 0.37 - 1.0, (f * 1.3).sin() * 4.0, -0.0 + f * f * 0.01)
                })
                .collect();
            let mut out = vec![Vec3::ZERO; n];
            transform_points(&m, &src, &mut out);
            for (o, &p) in out.iter().zip(&src) {
                assert_eq!(
                    o.to_array().map(f32::to_bits),
                    Vec3::from(m.transform_point3a(p)).to_array().map(f32::to_bits)
                );
            }
            transform_vectors(&r, &src, &mut out);
            for (o, &p) in out.iter().zip(&src) {
                assert_eq!(o.to_array().map(f32::to_bits), Vec3::from(r * p).to_array().map(f32::to_bits));
            }
        }
    }
}

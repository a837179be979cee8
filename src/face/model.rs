//! The typed avatar: what the VRML loader produces, the rig generator writes, the animation
//! engine deforms and the renderer draws. Plain data, no VRML syntax.
//!
//! Coordinates follow the MPEG-4 neutral-face frame: right-handed, +x is the face's left,
//! +y up, +z toward the viewer (gaze direction).

use glam::{Mat4, Quat, Vec2, Vec3};

use crate::fap::{Fapu, NUM_FEATURE_POINTS};

/// Index into `Avatar::geometries`.
pub type GeometryId = usize;
/// Index into `Avatar::transforms`.
pub type TransformId = usize;

/// Surface appearance (VRML `Material` + `ImageTexture`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Diffuse colour, linear 0..1.
    pub diffuse: Vec3,
    /// Specular colour.
    pub specular: Vec3,
    /// Emissive colour.
    pub emissive: Vec3,
    /// Ambient intensity 0..1.
    pub ambient_intensity: f32,
    /// Shininess 0..1 (VRML convention; exponent = 128 x shininess).
    pub shininess: f32,
    /// Transparency 0..1.
    pub transparency: f32,
    /// Texture image URL as written in the file (resolved against the file's folder).
    pub texture_url: Option<String>,
}

impl Default for Material {
    /// VRML97 Material defaults.
    fn default() -> Self {
        Material {
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            emissive: Vec3::ZERO,
            ambient_intensity: 0.2,
            shininess: 0.2,
            transparency: 0.0,
            texture_url: None,
        }
    }
}

/// A triangulated IndexedFaceSet in its local coordinates. `positions` is the
/// `Coordinate.point` list unchanged, so FaceDefMesh `coordIndex` values index it directly.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Geometry {
    /// DEF name of the Shape (or of the IndexedFaceSet when the Shape has none).
    pub name: String,
    /// DEF name of the Coordinate node, if any (kept so writers can name the deformed one).
    pub coord_def: Option<String>,
    /// Neutral vertex positions (local frame of the Shape).
    pub positions: Vec<Vec3>,
    /// Triangles (indices into `positions`), counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates per triangle corner, parallel to `triangles`, when present.
    pub corner_uvs: Option<Vec<[Vec2; 3]>>,
    /// Authored per-vertex normals, if the file gave them per vertex.
    pub normals: Option<Vec<Vec3>>,
    /// VRML creaseAngle (radians).
    pub crease_angle: f32,
    /// VRML `solid` (back faces may be culled).
    pub solid: bool,
    /// Appearance.
    pub material: Material,
}

/// A Transform node of the face scene graph (VRML97 Transform fields).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TransformNode {
    /// DEF name, if any.
    pub name: Option<String>,
    /// Enclosing Transform.
    pub parent: Option<TransformId>,
    /// translation field.
    pub translation: Vec3,
    /// rotation field (as a quaternion).
    pub rotation: Quat,
    /// scale field.
    pub scale: Vec3,
    /// scaleOrientation field.
    pub scale_orientation: Quat,
    /// center field.
    pub center: Vec3,
}

impl Default for TransformNode {
    fn default() -> Self {
        TransformNode {
            name: None,
            parent: None,
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
            scale_orientation: Quat::IDENTITY,
            center: Vec3::ZERO,
        }
    }
}

impl TransformNode {
    /// The local matrix: T x C x R x SR x S x -SR x -C (VRML97 6.52).
    pub fn local_matrix(&self) -> Mat4 {
        Mat4::from_translation(self.translation)
            * Mat4::from_translation(self.center)
            * Mat4::from_quat(self.rotation)
            * Mat4::from_quat(self.scale_orientation)
            * Mat4::from_scale(self.scale)
            * Mat4::from_quat(self.scale_orientation.inverse())
            * Mat4::from_translation(-self.center)
    }
}

/// One rendered occurrence of a geometry (a Shape USEd twice gives two instances).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshInstance {
    /// The geometry drawn.
    pub geometry: GeometryId,
    /// Innermost enclosing Transform (None = world root).
    pub parent: Option<TransformId>,
}

/// How a FaceDefTransform drives its Transform (vrml-face-nodes.md §1.5).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TransformDef {
    /// fieldId 1: rotation about `axis` by `angle_factor` x F x FAPU.
    Rotation {
        /// Axis (need not be normalised in files; normalised here).
        axis: Vec3,
        /// Angle factor a.
        angle_factor: f32,
    },
    /// fieldId 2: scale = scaleDef x F x FAPU (uncertain reading, see the spec).
    Scale(Vec3),
    /// fieldId 3: translation = translationDef x F x FAPU.
    Translation(Vec3),
}

/// FaceDefMesh: piecewise-linear displacements of some vertices of one geometry.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaceDefMesh {
    /// Geometry deformed.
    pub geometry: GeometryId,
    /// Strictly increasing borders in FAP units whose span holds 0, on a border or inside an
    /// interval (the seed's eq. 8-10; [`check_interval_borders`]).
    pub interval_borders: Vec<i32>,
    /// Vertex indices into the geometry's positions.
    pub coord_index: Vec<u32>,
    /// Vertex-major: for `coord_index[v]`, intervals 0..k-1 at `v * k + j`.
    pub displacements: Vec<Vec3>,
}

/// The rule for `intervalBorders` (vrml-face-nodes.md §1.4, the seed's §4.G): at least two
/// borders, strictly increasing, and 0 within their span, as a border or inside an interval.
/// Outside that span the seed's formula is undefined, so such a table is refused. The
/// message names the rule broken.
pub fn check_interval_borders(b: &[i32]) -> Result<(), String> {
    let &[first, .., last] = b else {
        return Err(format!("intervalBorders needs at least 2 values, has {}", b.len()));
    };
    if let Some((x, y)) = b.iter().zip(b.iter().skip(1)).find(|(x, y)| x >= y) {
        return Err(format!("intervalBorders must increase strictly ({x} then {y})"));
    }
    if first > 0 || last < 0 {
        return Err(format!(
            "intervalBorders [{first} .. {last}] do not span 0 (the seed's eq. 8-10 need 0 on a border or inside an interval)"
        ));
    }
    Ok(())
}

/// FaceDefTransform: one Transform field driven by the FAP.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaceDefTransform {
    /// Transform driven.
    pub transform: TransformId,
    /// Field and definition.
    pub def: TransformDef,
}

/// FaceDefTables for one FAP (or one viseme / expression for FAPs 1 and 2).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaceDefTable {
    /// FAP 1..=68.
    pub fap_id: u8,
    /// Viseme or expression number when fap_id is 1 or 2; 1 (the field's default, not
    /// written) for a low-level table.
    pub high_level_select: u8,
    /// Mesh deformations.
    pub meshes: Vec<FaceDefMesh>,
    /// Transform deformations.
    pub transforms: Vec<FaceDefTransform>,
}

/// FIT: FAP interpolation table, as the node carries it (flattened MF fields; §1.6).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitTable {
    /// FAP sets separated by -1.
    pub faps: Vec<i32>,
    /// (parent set, child set) index pairs.
    pub graph: Vec<i32>,
    /// numeratorExp.
    pub numerator_exp: Vec<i32>,
    /// denominatorExp.
    pub denominator_exp: Vec<i32>,
    /// numeratorImpulse.
    pub numerator_impulse: Vec<i32>,
    /// numeratorTerms.
    pub numerator_terms: Vec<i32>,
    /// denominatorTerms.
    pub denominator_terms: Vec<i32>,
    /// numeratorCoefs.
    pub numerator_coefs: Vec<f32>,
    /// denominatorCoefs.
    pub denominator_coefs: Vec<f32>,
}

/// An animatable face: meshes, transforms, feature points, tables and units.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Avatar {
    /// Distinct geometries.
    pub geometries: Vec<Geometry>,
    /// Transform hierarchy of the face scene graph.
    pub transforms: Vec<TransformNode>,
    /// What is drawn.
    pub instances: Vec<MeshInstance>,
    /// FDP featurePointsCoord (84 slots; None = absent / "+I").
    pub feature_points: Vec<Option<Vec3>>,
    /// FaceDefTables.
    pub tables: Vec<FaceDefTable>,
    /// FIT, if the Face node has one.
    pub fit: Option<FitTable>,
    /// Units measured from the feature points (None when they cannot be measured).
    pub fapu: Option<Fapu>,
}

impl Avatar {
    /// World matrix of a transform (product of its ancestors' local matrices).
    pub fn world_matrix(&self, transform: Option<TransformId>) -> Mat4 {
        let mut m = Mat4::IDENTITY;
        let mut cur = transform;
        let mut guard = 0;
        while let Some(t) = cur {
            let Some(node) = self.transforms.get(t) else { break };
            m = node.local_matrix() * m;
            cur = node.parent;
            guard += 1;
            if guard > self.transforms.len() {
                break; // a cycle cannot come from a tree; stop rather than loop
            }
        }
        m
    }

    /// Whether mesh instance `instance` sits under a mirroring transform at rest (negative
    /// determinant of its world matrix). Its triangles, counter-clockwise in the geometry,
    /// are then clockwise in world space, so whoever writes world-space meshes (glTF, OBJ,
    /// the baked VRML animation) turns them back.
    pub fn instance_is_mirrored(&self, instance: usize) -> bool {
        self.instances.get(instance).is_some_and(|i| self.world_matrix(i.parent).determinant() < 0.0)
    }

    /// The triangles of instance `instance`'s geometry wound counter-clockwise in world
    /// space: as stored, or with corners 1 and 2 swapped under a mirroring transform
    /// ([`Avatar::instance_is_mirrored`]). None when the instance or its geometry is missing.
    pub fn world_triangles(&self, instance: usize) -> Option<std::borrow::Cow<'_, [[u32; 3]]>> {
        let g = self.geometries.get(self.instances.get(instance)?.geometry)?;
        Some(if self.instance_is_mirrored(instance) {
            std::borrow::Cow::Owned(g.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect())
        } else {
            std::borrow::Cow::Borrowed(&g.triangles)
        })
    }

    /// Feature points as the fixed array FAPU measurement takes.
    pub fn feature_point_array(&self) -> [Option<[f32; 3]>; NUM_FEATURE_POINTS] {
        let mut out = [None; NUM_FEATURE_POINTS];
        for (slot, p) in out.iter_mut().zip(&self.feature_points) {
            *slot = p.map(|v| v.to_array());
        }
        out
    }
}

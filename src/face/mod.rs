//! The typed face model: an `Avatar` (meshes, transforms, FDP feature points,
//! FaceDefTables, FIT, FAPU) and a `Pose`.

pub mod canonical;
pub mod load;
pub mod model;
pub mod obj;
pub mod pose;
pub mod write;

pub use model::{
    check_interval_borders, Avatar, FaceDefMesh, FaceDefTable, FaceDefTransform, FitTable, Geometry, GeometryId,
    Material, MeshInstance, TransformDef, TransformId, TransformNode,
};
pub use pose::{vertex_normals, Pose, PosedMesh, TimedPose};

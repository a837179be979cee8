// Shared by `fuzz_targets/animate.rs` and `tests/fuzz_replay_animate.rs` (via `include!`).
//
// Bytes become a FIT node, a one-mesh avatar with a FaceDefMesh and a FaceDefTransform, and a
// frame; the engine must reject or pose them without panicking. Only the public API is used.
use glam::Vec3;

use fba::face::{
    Avatar, FaceDefMesh, FaceDefTable, FaceDefTransform, FitTable, Geometry, Material, MeshInstance, TransformDef,
    TransformNode,
};
use fba::fap::{FapFrame, Fapu, NUM_FAPS};

use fba::animate::{Engine, Options};

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn small(&mut self) -> i32 {
        i32::from(self.u8() as i8)
    }
    fn f32(&mut self) -> f32 {
        f32::from_bits(self.i32() as u32)
    }
    fn list<T>(&mut self, mut f: impl FnMut(&mut Self) -> T) -> Vec<T> {
        let n = usize::from(self.u8() % 16);
        (0..n).map(|_| f(self)).collect()
    }
}

/// Build and pose whatever `data` describes. Returns whether the engine accepted it.
pub fn check(data: &[u8]) -> bool {
    let mut b = Bytes(data);
    let fit = FitTable {
        faps: b.list(|b| b.small()),
        graph: b.list(|b| b.small()),
        numerator_exp: b.list(|b| b.small()),
        denominator_exp: b.list(|b| b.small()),
        numerator_impulse: b.list(|b| b.small()),
        numerator_terms: b.list(|b| b.small()),
        denominator_terms: b.list(|b| b.small()),
        numerator_coefs: b.list(|b| b.f32()),
        denominator_coefs: b.list(|b| b.f32()),
    };
    let borders = b.list(|b| b.i32() >> 16);
    let coord_index = b.list(|b| u32::from(b.u8() % 5));
    let displacements = b.list(|b| Vec3::new(b.f32(), b.f32(), b.f32()));
    let fap_id = b.u8() % 70;
    let select = b.u8() % 16;
    let def = match b.u8() % 3 {
        0 => TransformDef::Rotation { axis: Vec3::new(b.f32(), b.f32(), b.f32()), angle_factor: b.f32() },
        1 => TransformDef::Scale(Vec3::new(b.f32(), b.f32(), b.f32())),
        _ => TransformDef::Translation(Vec3::new(b.f32(), b.f32(), b.f32())),
    };
    let geometry = Geometry {
        name: "F".into(),
        coord_def: None,
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE, Vec3::Z],
        triangles: vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]],
        corner_uvs: None,
        normals: None,
        crease_angle: 0.0,
        solid: false,
        material: Material::default(),
    };
    let avatar = Avatar {
        geometries: vec![geometry],
        transforms: vec![TransformNode { parent: if b.u8() % 4 == 0 { Some(0) } else { None }, ..Default::default() }],
        instances: vec![MeshInstance { geometry: 0, parent: Some(0) }],
        feature_points: vec![None; 84],
        tables: vec![FaceDefTable {
            fap_id,
            high_level_select: select,
            meshes: vec![FaceDefMesh { geometry: 0, interval_borders: borders, coord_index, displacements }],
            transforms: vec![FaceDefTransform { transform: 0, def }],
        }],
        fit: Some(fit),
        fapu: Some(Fapu { irisd: 0.01, es: 0.06, ens: 0.05, mns: 0.03, mw: 0.05, au: 1e-5 }),
    };
    let options = Options {
        sign: if b.u8() % 2 == 0 { fba::animate::SignConvention::Integral } else { fba::animate::SignConvention::Magnitude },
        ..Options::default()
    };
    let Ok(mut engine) = Engine::with_options(&avatar, options) else { return false };
    for _ in 0..2 {
        let mut frame = FapFrame::new(0);
        for _ in 0..b.u8() % 8 {
            let n = b.u8() % (NUM_FAPS as u8 + 2);
            frame.set(n, b.i32());
        }
        frame.mask[0] = b.u8() % 2 == 0;
        frame.viseme.select1 = b.u8();
        frame.viseme.blend = b.u8();
        frame.interpolate_groups = u16::from(b.u8()) << 2;
        let pose = engine.pose(&frame);
        if pose.meshes.len() != 1 {
            return false;
        }
    }
    true
}

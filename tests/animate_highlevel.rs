//! High-level FAP flags carried across frames: `viseme_def`, `expression_def` and
//! `init_face` ([`fba::animate::StreamMemory`]), through `Engine::pose` and the timeline.

use fba::animate::state::Origin;
use fba::animate::{Engine, FapState, HighLevelMix, InitFace, Options, StreamMemory};
use fba::face::{Avatar, FaceDefMesh, FaceDefTable, Geometry, Material, MeshInstance};
use fba::fap::{ExpressionParams, FapFrame, FapSequence, Fapu, VisemeParams};
use glam::Vec3;

/// One triangle. FAP 3 (open_jaw, MNS = 0.5) moves vertex 1 by -y per unit; viseme 5 moves
/// vertex 2 by +x per amplitude unit; expression 1 (joy) moves vertex 1 by +z per unit.
fn avatar() -> Avatar {
    let g = Geometry {
        name: "T".into(),
        coord_def: None,
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        triangles: vec![[0, 1, 2]],
        corner_uvs: None,
        normals: None,
        crease_angle: 0.0,
        solid: true,
        material: Material::default(),
    };
    let table = |fap_id, sel, borders: Vec<i32>, v: u32, d: Vec3| FaceDefTable {
        fap_id,
        high_level_select: sel,
        meshes: vec![FaceDefMesh {
            geometry: 0,
            interval_borders: borders.clone(),
            coord_index: vec![v],
            displacements: vec![d; borders.len() - 1],
        }],
        transforms: vec![],
    };
    Avatar {
        geometries: vec![g],
        transforms: vec![],
        instances: vec![MeshInstance { geometry: 0, parent: None }],
        feature_points: vec![None; 84],
        tables: vec![
            table(3, 0, vec![0, 1000], 1, Vec3::NEG_Y),
            table(1, 5, vec![0, 63], 2, Vec3::new(0.01, 0.0, 0.0)),
            table(2, 1, vec![0, 63], 1, Vec3::new(0.0, 0.0, 0.01)),
        ],
        fit: None,
        fapu: Some(Fapu { irisd: 0.01, es: 0.02, ens: 0.03, mns: 0.5, mw: 0.25, au: 1e-5 }),
    }
}

fn viseme(select1: u8, blend: u8, def: bool) -> VisemeParams {
    VisemeParams { select1, select2: 0, blend, def }
}

fn frame(n: u32, faps: &[(u8, i32)]) -> FapFrame {
    let mut f = FapFrame::new(n);
    for &(k, v) in faps {
        f.set(k, v);
    }
    f
}

fn with_viseme(mut f: FapFrame, v: VisemeParams) -> FapFrame {
    f.mask[0] = true;
    f.viseme = v;
    f
}

fn with_expression(mut f: FapFrame, e: ExpressionParams) -> FapFrame {
    f.mask[1] = true;
    f.expression = e;
    f
}

fn joy(intensity: u8) -> ExpressionParams {
    ExpressionParams { select1: 1, intensity1: intensity, ..Default::default() }
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn viseme_def_records_mouth_faps_and_later_frames_reuse_them() {
    let mut m = StreamMemory::default();
    // FAP 3 (group 2, mouth) and FAP 19 (group 3, eyelid) sent while defining viseme 5.
    let def = with_viseme(frame(0, &[(3, 300), (19, 100)]), viseme(5, 0, true));
    let s = m.state(&def);
    assert_eq!(s.get(3), Some(300.0), "the defining frame shows its own FAPs");
    assert_eq!(s.visemes.iter().sum::<f64>(), 0.0, "and does not apply FAP 1 on top");
    assert_eq!(m.viseme(5).map(|d| d.faps.clone()), Some(vec![(3, 300.0)]), "mouth FAPs only");
    // Full amplitude: the recorded values, as high-level values, in place of the table.
    let s = m.state(&with_viseme(frame(1, &[]), viseme(5, 63, false)));
    assert_eq!(s.get(3), Some(300.0));
    assert_eq!(s.origin(3), Origin::HighLevel);
    assert_eq!(s.visemes[5], 0.0, "the stream's definition replaces the avatar's table");
    // A third of the amplitude scales the values.
    let s = m.state(&with_viseme(frame(2, &[]), viseme(5, 21, false)));
    assert!((s.value(3) - 100.0).abs() < 1e-9);
    // A sent low-level FAP keeps its value under the default priority rule ...
    let s = m.state(&with_viseme(frame(3, &[(3, 50)]), viseme(5, 63, false)));
    assert_eq!(s.get(3), Some(50.0));
    assert_eq!(s.origin(3), Origin::Sent);
    // ... and adds under HighLevelMix::Add.
    let mut add = StreamMemory::new(HighLevelMix::Add, InitFace::Base);
    add.state(&def);
    assert_eq!(add.state(&with_viseme(frame(1, &[(3, 50)]), viseme(5, 63, false))).get(3), Some(350.0));
    // Another viseme without a definition still goes to the tables; a reset forgets.
    let s = m.state(&with_viseme(frame(4, &[]), viseme(7, 63, false)));
    assert_eq!(s.visemes[7], 63.0);
    m.reset();
    assert!(m.viseme(5).is_none());
    assert_eq!(m.state(&with_viseme(frame(5, &[]), viseme(5, 63, false))).visemes[5], 63.0);
}

#[test]
fn engine_pose_keeps_definitions_across_frames() {
    let av = avatar();
    let mut engine = Engine::new(&av).unwrap();
    let direct = Engine::new(&av).unwrap().pose(&frame(0, &[(3, 300)]));
    // The table of viseme 5 moves vertex 2; the stream redefines viseme 5 as FAP 3 = 300.
    let table_pose = Engine::new(&av).unwrap().pose(&with_viseme(frame(0, &[]), viseme(5, 63, false)));
    assert!(close(table_pose.meshes[0].positions[2], Vec3::new(0.63, 1.0, 0.0)));
    engine.pose(&with_viseme(frame(0, &[(3, 300)]), viseme(5, 0, true)));
    let reused = engine.pose(&with_viseme(frame(1, &[]), viseme(5, 63, false)));
    assert_eq!(reused, direct, "the defined viseme reproduces the defining frame's face");
    assert!(close(reused.meshes[0].positions[1], Vec3::new(1.0, -150.0, 0.0)));
    assert!(close(reused.meshes[0].positions[2], Vec3::Y), "the avatar's viseme-5 table is replaced");
    engine.reset_stream();
    assert_eq!(engine.pose(&with_viseme(frame(2, &[]), viseme(5, 63, false))), table_pose);
}

#[test]
fn expression_def_records_every_sent_fap() {
    let mut m = StreamMemory::default();
    let e = ExpressionParams { select1: 3, intensity1: 0, def: true, ..Default::default() };
    m.state(&with_expression(frame(0, &[(3, 300), (19, 100), (48, -2000)]), e));
    assert_eq!(m.expression(3).map(|d| d.faps.clone()), Some(vec![(3, 300.0), (19, 100.0), (48, -2000.0)]));
    let use3 = ExpressionParams { select1: 3, intensity1: 63, select2: 3, intensity2: 0, ..Default::default() };
    let s = m.state(&with_expression(frame(1, &[(19, 7)]), use3));
    assert_eq!((s.get(3), s.get(19), s.get(48)), (Some(300.0), Some(7.0), Some(-2000.0)));
    assert_eq!(s.expressions.iter().sum::<f64>(), 0.0);
    // Select 0 (neutral) defines nothing.
    let mut n = StreamMemory::default();
    n.state(&with_expression(frame(0, &[(3, 1)]), ExpressionParams { def: true, ..Default::default() }));
    assert!((0..7).all(|i| n.expression(i).is_none()));
}

#[test]
fn init_face_makes_the_expression_the_base_face() {
    let av = avatar();
    let mut engine = Engine::new(&av).unwrap();
    let init = ExpressionParams { init_face: true, ..joy(63) };
    let p0 = engine.pose(&with_expression(frame(0, &[]), init));
    // Joy at 63 moves vertex 1 by 0.63 in z.
    assert!(close(p0.meshes[0].positions[1], Vec3::new(1.0, 0.0, 0.63)));
    // Later frames keep the base face, and a sent FAP on the same vertex adds to it
    // (the base does not yield).
    let p1 = engine.pose(&frame(1, &[]));
    assert_eq!(p1, p0);
    let p2 = engine.pose(&frame(2, &[(3, 100)]));
    assert!(close(p2.meshes[0].positions[1], Vec3::new(1.0, -50.0, 0.63)), "{}", p2.meshes[0].positions[1]);
    // A plain FAP 2 in a later frame still yields to FAP 3 on vertex 1 but the base stays.
    let p3 = engine.pose(&with_expression(frame(3, &[(3, 100)]), joy(63)));
    assert_eq!(p3, p2);
    // init_face with zero intensity restores the neutral face.
    let p4 = engine.pose(&with_expression(frame(4, &[]), ExpressionParams { init_face: true, ..joy(0) }));
    assert!(close(p4.meshes[0].positions[1], Vec3::X));
    // InitFace::Ignore: the flag does nothing, FAP 2 acts in its frame only.
    let opts = Options { init_face: InitFace::Ignore, ..Options::default() };
    let mut ignore = Engine::with_options(&av, opts).unwrap();
    assert_eq!(ignore.pose(&with_expression(frame(0, &[]), init)), p0);
    assert!(close(ignore.pose(&frame(1, &[])).meshes[0].positions[1], Vec3::X));
}

#[test]
fn timeline_applies_definitions_in_frame_order() {
    let av = avatar();
    let engine = Engine::new(&av).unwrap();
    let mut seq = FapSequence::new("defs", 25.0);
    seq.frames.push(with_viseme(frame(0, &[(3, 300)]), viseme(5, 0, true)));
    seq.frames.push(with_viseme(frame(1, &[]), viseme(5, 42, false)));
    seq.frames.push(with_expression(frame(2, &[]), ExpressionParams { init_face: true, ..joy(30) }));
    seq.frames.push(frame(3, &[]));
    let timeline = engine.timeline(&seq).unwrap();
    let keys = timeline.keys();
    assert!((keys[1].value(3) - 200.0).abs() < 1e-9, "{}", keys[1].value(3));
    assert_eq!(keys[2].base_expressions[1], 30.0);
    assert_eq!(keys[3].base_expressions[1], 30.0, "the base face persists");
    // Interpolation blends the base face like any amplitude.
    let mid = timeline.sample(timeline.times()[1] + 0.5 / 25.0, fba::animate::Interpolation::Linear);
    assert!((mid.base_expressions[1] - 15.0).abs() < 1e-9);
    let _ = FapState::default();
}

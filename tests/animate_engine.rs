//! Cross-module checks of the animation engine: FAPU scaling, superposition, transform
//! composition, incremental updates, symmetry, high-level priority, FIT and left/right copy.

use fba::animate::fixture::{self, FixtureSize, EYEBALL, FACE, HEAD, LEFT_EYE};
use fba::animate::{Engine, FapState, HighLevelMix, Interpolation, LrCopy, Options};
use fba::face::{
    vertex_normals, Avatar, FaceDefMesh, FaceDefTable, FitTable, Geometry, Material, MeshInstance, Pose, TransformNode,
};
use fba::fap::{FapFrame, FapSequence, Fapu, VisemeParams};
use glam::Vec3;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

/// One triangle, no transforms, FAPU sizes chosen by hand.
fn tiny(tables: Vec<FaceDefTable>) -> Avatar {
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
    Avatar {
        geometries: vec![g],
        transforms: vec![],
        instances: vec![MeshInstance { geometry: 0, parent: None }],
        feature_points: vec![None; 84],
        tables,
        fit: None,
        fapu: Some(Fapu { irisd: 0.01, es: 0.02, ens: 0.03, mns: 0.5, mw: 0.25, au: 1e-5 }),
    }
}

fn table(fap: u8, borders: Vec<i32>, coord: Vec<u32>, d: Vec<Vec3>) -> FaceDefTable {
    FaceDefTable {
        fap_id: fap,
        high_level_select: 1,
        meshes: vec![FaceDefMesh { geometry: 0, interval_borders: borders, coord_index: coord, displacements: d }],
        transforms: vec![],
    }
}

#[test]
fn fapu_scaling_and_superposition() {
    // FAP 3 (MNS = 0.5) moves vertex 1 by (0,-1,0) per unit; FAP 6 (MW = 0.25) moves it by
    // (1,0,0) per unit on [0, 100] then (2,0,0).
    let av = tiny(vec![
        table(3, vec![0, 1000], vec![1], vec![Vec3::NEG_Y]),
        table(
            6,
            vec![-100, 0, 100, 1000],
            vec![1, 2],
            vec![Vec3::X, Vec3::X, Vec3::new(2.0, 0.0, 0.0), Vec3::Z, Vec3::Z, Vec3::Z],
        ),
    ]);
    let mut f = FapFrame::new(0);
    f.set(3, 40);
    f.set(6, 300);
    let pose = av.pose(&f).unwrap();
    let p = &pose.meshes[0].positions;
    // FAP 3: 40 * 0.5 * (0,-1,0) = (0,-20,0). FAP 6: 0.25 * (100 * 1 + 200 * 2) = 125 in x.
    assert!(close(p[1], Vec3::new(1.0 + 125.0, -20.0, 0.0), 1e-3), "{}", p[1]);
    // Vertex 2 only by FAP 6: 0.25 * 300 * (0,0,1).
    assert!(close(p[2], Vec3::new(0.0, 1.0, 75.0), 1e-3), "{}", p[2]);
    assert_eq!(p[0], Vec3::ZERO);
    // Negative value below the zero segment: -60 on [-100, 0] with slope (1,0,0): -15 in x.
    let mut g = FapFrame::new(1);
    g.set(6, -60);
    let q = av.pose(&g).unwrap();
    assert!(close(q.meshes[0].positions[1], Vec3::new(1.0 - 15.0, 0.0, 0.0), 1e-4));
    // Normals follow the deformed triangle.
    let n = vertex_normals(&q.meshes[0].positions, &av.geometries[0].triangles);
    assert_eq!(q.meshes[0].normals, n);
}

#[test]
fn missing_fapu_and_bad_tables_are_typed_errors() {
    let mut av = tiny(vec![table(3, vec![0, 1000], vec![1], vec![Vec3::NEG_Y])]);
    av.fapu = None;
    let e = Engine::new(&av).unwrap_err().to_string();
    assert!(e.contains("MNS") && e.contains("open_jaw"), "{e}");
    let bad = tiny(vec![table(3, vec![0, 1000], vec![7], vec![Vec3::NEG_Y])]);
    let e = Engine::new(&bad).unwrap_err().to_string();
    assert!(e.contains("coordIndex[0] = 7") && e.contains("FaceDefTables #0"), "{e}");
    let mut hl = tiny(vec![table(1, vec![0, 63], vec![1], vec![Vec3::Y])]);
    hl.tables[0].high_level_select = 15;
    assert!(Engine::new(&hl).unwrap_err().to_string().contains("highLevelSelect 15"));
    let mut inst = tiny(vec![]);
    inst.instances[0].parent = Some(3);
    assert!(Engine::new(&inst).unwrap_err().to_string().contains("Transform #3"));
}

fn assert_pose_eq(a: &Pose, b: &Pose, tol: f32, what: &str) {
    assert_eq!(a.meshes.len(), b.meshes.len());
    for (ma, mb) in a.meshes.iter().zip(b.meshes.iter()) {
        for (i, (pa, pb)) in ma.positions.iter().zip(mb.positions.iter()).enumerate() {
            assert!(close(*pa, *pb, tol), "{what}: instance {} vertex {i}: {pa} vs {pb}", ma.instance);
        }
        for (i, (na, nb)) in ma.normals.iter().zip(mb.normals.iter()).enumerate() {
            assert!(close(*na, *nb, tol), "{what}: instance {} normal {i}: {na} vs {nb}", ma.instance);
        }
    }
}

#[test]
fn incremental_engine_matches_fresh_engines() {
    let av = fixture::synthetic_head(FixtureSize::SMALL);
    let mut engine = Engine::new(&av).unwrap();
    let mut frames: Vec<FapFrame> = (0..6).map(fixture::busy_frame).collect();
    // Sparse frames in between, so vertices return to neutral and head motion stops.
    let mut sparse = FapFrame::new(10);
    sparse.set(3, 200);
    frames.insert(2, sparse.clone());
    frames.insert(4, FapFrame::new(11));
    frames.push(sparse);
    // Two more without head motion: the face's world matrix stays the identity, so only the
    // moved vertices are copied out (no transform).
    for (n, v) in [(12, -150), (13, 320)] {
        let mut f = FapFrame::new(n);
        f.set(3, v);
        f.set(19, v / 2);
        frames.push(f);
    }
    for (k, f) in frames.iter().enumerate() {
        let inc = engine.pose(f);
        let fresh = av.pose(f).unwrap();
        assert_pose_eq(&inc, &fresh, 1e-5, &format!("frame {k}"));
    }
    // And the neutral pose is the authored geometry in world space with its normals.
    let neutral = engine.pose(&FapFrame::new(0));
    let n = vertex_normals(&av.geometries[FACE].positions, &av.geometries[FACE].triangles);
    assert_eq!(neutral.meshes[0].positions, av.geometries[FACE].positions);
    assert!(neutral.meshes[0].normals.iter().zip(n.iter()).all(|(a, b)| close(*a, *b, 1e-6)));
}

#[test]
fn eye_and_head_transforms_compose_with_the_hierarchy() {
    let av = fixture::synthetic_head(FixtureSize::SMALL);
    let eye = &av.geometries[EYEBALL];
    // The eyeball's front vertex: the one with the largest z.
    let front = (0..eye.positions.len()).max_by(|&a, &b| eye.positions[a].z.total_cmp(&eye.positions[b].z)).unwrap();
    let r = eye.positions[front].z;
    let mut f = FapFrame::new(0);
    f.set(23, 20_000); // left eye yaw: 0.2 rad about +y
    let p = av.pose(&f).unwrap();
    let got = p.meshes[1].positions[front];
    let want = Vec3::new(0.35 + r * 0.2f32.sin(), 0.3, 0.5 + r * 0.2f32.cos());
    assert!(close(got, want, 1e-5), "{got} vs {want}");
    // The right eye did not move.
    assert!(close(p.meshes[2].positions[front], Vec3::new(-0.35, 0.3, 0.5 + r), 1e-6));
    // Head yaw 0.1 rad turns the face about the vertical axis through the head centre
    // (x = 0, z = 0) and carries the eyes along, on top of their own yaw.
    f.set(49, 10_000);
    let p = av.pose(&f).unwrap();
    let (s, c) = 0.1f32.sin_cos();
    let yaw = |v: Vec3| Vec3::new(v.x * c + v.z * s, v.y, -v.x * s + v.z * c);
    for (i, v) in av.geometries[FACE].positions.iter().enumerate().step_by(37) {
        assert!(close(p.meshes[0].positions[i], yaw(*v), 1e-5));
    }
    assert!(close(p.meshes[1].positions[front], yaw(want), 1e-5));
    // Thrust and dilate on the same eye compose with the rotation: translation in the
    // parent frame, scale inside the rotation. Eye centre moves by 0.5 * IRISD-free units.
    let fapu = av.fapu.unwrap();
    let mut g = FapFrame::new(1);
    g.set(27, 100); // thrust_l_eyeball, ES units
    g.set(29, 200); // dilate_l_pupil, IRISD units: scale 1 + 200 * irisd
    let p = av.pose(&g).unwrap();
    let scale = 1.0 + 200.0 * fapu.irisd as f32;
    let want = Vec3::new(0.35, 0.3, 0.5 + 100.0 * fapu.es as f32 + r * scale);
    assert!(close(p.meshes[1].positions[front], want, 1e-5), "{} vs {want}", p.meshes[1].positions[front]);
    let _ = (HEAD, LEFT_EYE);
}

#[test]
fn mirrored_faps_give_mirrored_poses() {
    let av = fixture::synthetic_head(FixtureSize::SMALL);
    let n = FixtureSize::SMALL.grid;
    let mut engine = Engine::new(&av).unwrap();
    for k in [0, 3, 11] {
        // A third of the busy amplitudes: the full ones fold the mouth region, where
        // normals become too sensitive to rounding for a tight comparison.
        let busy = fixture::busy_frame(k);
        let mut f = FapFrame::new(k);
        for n in busy.masked() {
            f.set(n, busy.get(n).unwrap() / 3);
        }
        let a = engine.pose(&f);
        let b = engine.pose(&fixture::mirror_frame(&f));
        let mirror = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
        for j in 0..n {
            for i in 0..n {
                let (va, vb) = (j * n + i, j * n + (n - 1 - i));
                let (pa, pb) = (a.meshes[0].positions[va], b.meshes[0].positions[vb]);
                assert!(close(mirror(pa), pb, 2e-5), "frame {k} vertex {va}: {pa} vs {pb}");
                let (na, nb) = (a.meshes[0].normals[va], b.meshes[0].normals[vb]);
                assert!(close(mirror(na), nb, 1e-4), "frame {k} normal {va}: {na} vs {nb}");
            }
        }
        // Left eye of one is the mirrored right eye of the other (vertex s <-> seg - s).
        let seg = FixtureSize::SMALL.eye_segments;
        for (v, pa) in a.meshes[1].positions.iter().enumerate() {
            let (ring, s) = (v / seg, v % seg);
            let w = ring * seg + (seg - s) % seg;
            assert!(close(mirror(*pa), b.meshes[2].positions[w], 2e-5), "frame {k} eye vertex {v}");
        }
    }
}

#[test]
fn low_level_faps_take_priority_over_visemes() {
    let av = fixture::synthetic_head(FixtureSize::SMALL);
    let viseme = |f: &mut FapFrame| {
        f.mask[0] = true;
        f.viseme = VisemeParams { select1: fixture::VISEME_AA, select2: 0, blend: 63, def: false };
    };
    let mut only_viseme = FapFrame::new(0);
    viseme(&mut only_viseme);
    let mut only_jaw = FapFrame::new(0);
    only_jaw.set(3, 300);
    let mut both = only_jaw.clone();
    viseme(&mut both);
    let neutral = &av.geometries[FACE].positions;
    let pv = av.pose(&only_viseme).unwrap();
    let pj = av.pose(&only_jaw).unwrap();
    let pb = av.pose(&both).unwrap();
    let aa = av.tables.iter().find(|t| t.fap_id == 1).unwrap();
    let m = &aa.meshes[0];
    // Viseme alone: amplitude 63 times the slope.
    for (slot, &v) in m.coord_index.iter().enumerate() {
        let want = neutral[v as usize] + 63.0 * m.displacements[slot];
        assert!(close(pv.meshes[0].positions[v as usize], want, 1e-5));
    }
    // The viseme's region is the jaw's: with the jaw sent, the jaw alone shows.
    assert_pose_eq(&pb, &pj, 0.0, "priority");
    // Additive mixing superposes.
    let opts = Options { high_level: HighLevelMix::Add, ..Options::default() };
    let mut add = Engine::with_options(&av, opts).unwrap();
    let pa = add.pose(&both);
    for &v in &m.coord_index {
        let v = v as usize;
        let sum = pj.meshes[0].positions[v] + (pv.meshes[0].positions[v] - neutral[v]);
        assert!(close(pa.meshes[0].positions[v], sum, 1e-5));
    }
}

#[test]
fn fit_computes_unsent_faps_and_lr_copy_is_the_fallback() {
    let mut av = fixture::synthetic_head(FixtureSize::SMALL);
    // FIT: {3} -> {4}: lower_t_midlip = 0.25 * open_jaw.
    av.fit = Some(FitTable {
        faps: vec![3, -1, 4],
        graph: vec![0, 1],
        numerator_terms: vec![1],
        denominator_terms: vec![0],
        numerator_exp: vec![1],
        denominator_exp: vec![],
        numerator_impulse: vec![0],
        numerator_coefs: vec![0.25],
        denominator_coefs: vec![],
    });
    let mut sent = FapFrame::new(0);
    sent.set(3, 400);
    let mut explicit = sent.clone();
    explicit.set(4, 100);
    assert_pose_eq(&av.pose(&sent).unwrap(), &av.pose(&explicit).unwrap(), 1e-6, "FIT");
    // Left/right copy: only for mask-type-2 groups by default.
    av.fit = None;
    let mut left = FapFrame::new(0);
    left.set(6, 150);
    let mut both = left.clone();
    both.set(7, 150);
    let no_copy = av.pose(&left).unwrap();
    left.interpolate_groups = 1 << 1; // group 2
    let copied = av.pose(&left).unwrap();
    assert_pose_eq(&copied, &av.pose(&both).unwrap(), 1e-6, "LR copy");
    assert!(no_copy != copied);
    let off = Options { lr_copy: LrCopy::Off, ..Options::default() };
    assert_pose_eq(&Engine::with_options(&av, off).unwrap().pose(&left), &no_copy, 0.0, "LR off");
}

#[test]
fn sequence_poses_at_another_rate() {
    let av = fixture::synthetic_head(FixtureSize::SMALL);
    let mut seq = FapSequence::new("s", 25.0);
    for k in 0..5 {
        let mut f = fixture::busy_frame(k * 3);
        f.number = k;
        seq.frames.push(f);
    }
    let mut engine = Engine::new(&av).unwrap();
    let poses: Vec<Pose> = engine.poses(&seq, 60.0, Interpolation::Linear).unwrap().collect();
    // 4 frame periods = 0.16 s -> 0.16 * 60 = 9.6 -> 10 output frames.
    assert_eq!(poses.len(), 10);
    // Output frame 3 (t = 0.05) sits halfway between decoded frames 1 and 2 (0.04, 0.08)
    // at w = 0.25.
    let a = FapState::from(&seq.frames[1]);
    let b = FapState::from(&seq.frames[2]);
    let mut fresh = Engine::new(&av).unwrap();
    let want = fresh.update(&FapState::blend(&a, &b, 0.25)).clone();
    assert_pose_eq(&poses[3], &want, 1e-4, "interpolated pose");
    assert_pose_eq(&poses[0], &av.pose(&seq.frames[0]).unwrap(), 1e-6, "first frame");
}

#[test]
fn shared_geometry_transforms_and_authored_hierarchy() {
    // The fixture instances the eyeball twice; with a tilted head Transform both follow.
    let mut av = fixture::synthetic_head(FixtureSize::SMALL);
    av.transforms[HEAD] = TransformNode { translation: Vec3::new(0.0, 0.0, -2.0), ..av.transforms[HEAD].clone() };
    let p = av.pose(&FapFrame::new(0)).unwrap();
    let m = av.world_matrix(Some(LEFT_EYE));
    for (i, v) in av.geometries[EYEBALL].positions.iter().enumerate() {
        assert!(close(p.meshes[1].positions[i], m.transform_point3(*v), 1e-6));
    }
    assert!(close(p.meshes[0].positions[0], av.geometries[FACE].positions[0] + Vec3::new(0.0, 0.0, -2.0), 1e-6));
}

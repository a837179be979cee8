//! Unit tests of the rasteriser.

use super::*;

/// `creaseAngle`: the synthetic head's mouth box (crease 0, 8 shared corners) splits into
/// one normal per triangle corner; the smooth sphere (crease 1 rad) and any geometry with
/// authored normals keep the pose's per-vertex normals.
#[test]
fn crease_tables_only_where_an_edge_is_sharp() {
    let avatar = crate::render::synthetic::avatar(&crate::render::synthetic::Options::default());
    let by_name = |n: &str| avatar.geometries.iter().find(|g| g.name == n).expect("geometry");
    let mouth = by_name("Mouth");
    let table = crease_table(mouth).expect("the box has sharp edges");
    // creaseAngle 0 facets everything (even the two coplanar triangles of a box face
    // are not "less than 0" apart): one normal per corner of the 12 triangles.
    assert_eq!(mouth.triangles.len(), 12);
    assert_eq!(table.slot_count(), 36);
    assert!(crease_table(by_name("Head")).is_none());
    let mut authored = mouth.clone();
    authored.normals = Some(vec![Vec3::Z; authored.positions.len()]);
    assert!(crease_table(&authored).is_none());
    let mut smooth = mouth.clone();
    smooth.crease_angle = std::f32::consts::PI;
    assert!(crease_table(&smooth).is_none());
}

/// The tabulated lobe matches `powf` to well under an 8-bit step wherever the shader
/// uses it, and below its start it is `powf` itself.
#[test]
fn specular_lobe_matches_powf() {
    let mut worst = 0.0f32;
    for exponent in [1.0f32, 2.0, 5.0, 12.8, 25.6, 64.0, 100.0, 128.0] {
        for spec in [0.002f32, 0.05, 0.5, 1.0] {
            let lobe = SpecularLobe::new(exponent, spec);
            for k in 0..=20_000 {
                let x = k as f32 / 20_000.0;
                let err = (lobe.eval(x) - x.powf(exponent)).abs();
                if x >= lobe.start {
                    worst = worst.max(err);
                } else {
                    assert_eq!(err, 0.0, "below the table, e {exponent}, x {x}");
                }
            }
            assert!((lobe.eval(1.0) - 1.0).abs() < 1e-6);
        }
    }
    assert!(worst < 1e-5, "worst interpolation error {worst}");
}

/// Count how many triangles cover each sample centre of a small buffer.
fn coverage(tris: &[[(i64, i64); 3]], w: usize, h: usize) -> Vec<u32> {
    let mut counts = vec![0u32; w * h];
    for (k, t) in tris.iter().enumerate() {
        let mut b = Buffers::default();
        b.reset(w, h);
        let (mut x, mut y) = (t.map(|p| p.0), t.map(|p| p.1));
        if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
            x.swap(1, 2);
            y.swap(1, 2);
        }
        b.rasterize(x, y, [0.5; 3], k as u32);
        for (c, id) in counts.iter_mut().zip(&b.ids) {
            if *id != EMPTY {
                *c += 1;
            }
        }
    }
    counts
}

#[test]
fn top_left_rule_covers_shared_edges_exactly_once() {
    // A 4x4-sample square split into triangles whose edges pass exactly through sample
    // centres (horizontal, vertical and diagonal), as a fan around the centre.
    let s = SUB;
    let h = SUB / 2;
    let c = (2 * s, 2 * s);
    let corners = [(h, h), (4 * s - h, h), (4 * s - h, 4 * s - h), (h, 4 * s - h)];
    let mids = [(2 * s, h), (4 * s - h, 2 * s), (2 * s, 4 * s - h), (h, 2 * s)];
    let ring = [corners[0], mids[0], corners[1], mids[1], corners[2], mids[2], corners[3], mids[3]];
    let tris: Vec<_> = (0..8).map(|i| [c, ring[i], ring[(i + 1) % 8]]).collect();
    let counts = coverage(&tris, 4, 4);
    // The square's own boundary follows the same rule (top and left edges in, the others
    // out), so the outer ring is partly covered; the interior sample centres exactly once.
    for yy in 0..4 {
        for xx in 0..4 {
            let v = counts[yy * 4 + xx];
            assert!(v <= 1, "sample ({xx},{yy}) covered {v} times");
        }
    }
    for (xx, yy) in [(1, 1), (2, 1), (1, 2), (2, 2)] {
        assert_eq!(counts[yy * 4 + xx], 1, "interior sample ({xx},{yy})");
    }
}

/// A xorshift64 generator from `seed` (non-zero): each call gives a value in `0..m`.
pub(super) fn xorshift(mut seed: u64) -> impl FnMut(i64) -> i64 {
    move |m: i64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % m as u64) as i64
    }
}

#[test]
fn random_fans_have_no_cracks_or_overlaps() {
    // Fans of triangles around random centres, vertices at arbitrary sub-sample positions.
    let mut rnd = xorshift(0x1234_5678u64);
    for _ in 0..50 {
        let (w, h) = (24usize, 24usize);
        let c = (8 * SUB + rnd(8 * SUB), 8 * SUB + rnd(8 * SUB));
        let k = 8 + rnd(9) as usize;
        let ring: Vec<(i64, i64)> = (0..k)
            .map(|i| {
                let a = std::f64::consts::TAU * (i as f64 + rnd(100) as f64 / 200.0) / k as f64;
                let r = (6 + rnd(5)) as f64 * SUB as f64;
                (c.0 + (r * a.cos()) as i64, c.1 + (r * a.sin()) as i64)
            })
            .collect();
        let tris: Vec<_> = (0..k).map(|i| [c, ring[i], ring[(i + 1) % k]]).collect();
        let counts = coverage(&tris, w, h);
        // Every sample strictly inside the inscribed disc is covered exactly once.
        for yy in 0..h {
            for xx in 0..w {
                let px = xx as i64 * SUB + SUB / 2 - c.0;
                let py = yy as i64 * SUB + SUB / 2 - c.1;
                let v = counts[yy * w + xx];
                assert!(v <= 1, "double hit at ({xx},{yy})");
                let d2 = (px * px + py * py) as f64;
                if d2 < (4.0 * SUB as f64).powi(2) {
                    assert_eq!(v, 1, "crack at ({xx},{yy})");
                }
            }
        }
    }
}

/// The row spans of `rasterize` (stepped with [`EdgeWalk`]) cover exactly the sample centres where all three biased edge
/// functions are non-negative (checked sample by sample), with the affine depth, for slivers,
/// large triangles and triangles hanging over every side of the buffer.
#[test]
fn row_spans_match_the_per_sample_edge_test() {
    let mut rnd = xorshift(0x2545_f491_4f6c_dd1du64);
    let (w, h) = (41usize, 33usize);
    let mut inside_total = 0;
    for round in 0..600 {
        // Vertices up to 10 samples beyond the buffer; every third triangle a sliver (two
        // vertices within a sample of each other), every fifth one with an axis-aligned edge.
        let mut span = |n: usize| rnd((n as i64 + 20) * SUB) - 10 * SUB;
        let mut x = [span(w), span(w), span(w)];
        let mut y = [span(h), span(h), span(h)];
        if round % 3 == 0 {
            x[2] = x[1] + rnd(SUB) - SUB / 2;
            y[2] = y[1] + rnd(SUB) - SUB / 2;
        }
        if round % 5 == 0 {
            y[1] = y[0];
            x[2] = x[0];
        }
        if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
            x.swap(1, 2);
            y.swap(1, 2);
        }
        let area = orient(x[0], y[0], x[1], y[1], x[2], y[2]);
        let z = [0.25f32, 0.5, 0.75];
        let mut b = Buffers::default();
        b.reset(w, h);
        let covered = b.rasterize(x, y, z, 7);
        let mut any = false;
        for sy in 0..h {
            for sx in 0..w {
                let (px, py) = (sx as i64 * SUB + SUB / 2, sy as i64 * SUB + SUB / 2);
                let e = |a: usize, c: usize| {
                    let bias = if is_top_left(x[a], y[a], x[c], y[c]) { 0 } else { -1 };
                    orient(x[a], y[a], x[c], y[c], px, py) + bias >= 0
                };
                let inside = area > 0 && e(1, 2) && e(2, 0) && e(0, 1);
                let i = sy * w + sx;
                assert_eq!(b.ids[i] == 7, inside, "round {round}, sample ({sx},{sy})");
                if inside {
                    any = true;
                    inside_total += 1;
                    let (l1, l2) =
                        (orient(x[2], y[2], x[0], y[0], px, py) as f64, orient(x[0], y[0], x[1], y[1], px, py) as f64);
                    let want = 0.25 + (l1 * 0.25 + l2 * 0.5) / area as f64;
                    assert!((f64::from(b.depth[i]) - want).abs() < 1e-6, "round {round}: depth {}", b.depth[i]);
                    let (lo, hi) = (b.span_lo[sy] as usize, b.span_hi[sy] as usize);
                    assert!(lo <= sx && sx < hi, "sample outside its row's span");
                }
            }
        }
        assert_eq!(covered, any, "round {round}");
    }
    assert!(inside_total > 10_000, "too few covered samples to mean anything: {inside_total}");
}

#[test]
fn tile_occlusion_never_rejects_a_triangle_that_would_change_a_sample() {
    let mut rnd = xorshift(0x9e37_79b9_7f4a_7c15u64);
    let (w, h) = (37usize, 29usize);
    let mut rejected = 0;
    for round in 0..40 {
        let mut b = Buffers::default();
        b.reset(w, h);
        // An occluder layer of random triangles at random depths.
        for k in 0..12 {
            let v = |r: &mut dyn FnMut(i64) -> i64| (r(w as i64 * SUB), r(h as i64 * SUB));
            let (p0, p1, p2) = (v(&mut rnd), v(&mut rnd), v(&mut rnd));
            let (mut x, mut y) = ([p0.0, p1.0, p2.0], [p0.1, p1.1, p2.1]);
            if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
                x.swap(1, 2);
                y.swap(1, 2);
            }
            let z = [0, 1, 2].map(|_| rnd(1000) as f32 / 1000.0);
            b.rasterize(x, y, z, k);
        }
        b.build_tile_max();
        for k in 0..30 {
            let c = (rnd(w as i64 * SUB), rnd(h as i64 * SUB));
            let r = 1 + rnd(12 * SUB);
            let mut x = [c.0, c.0 + r, c.0 - rnd(r + 1)];
            let mut y = [c.1, c.1 + rnd(r + 1), c.1 + r];
            if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
                x.swap(1, 2);
                y.swap(1, 2);
            }
            let z = [0, 1, 2].map(|_| 0.5 + rnd(500) as f32 / 1000.0);
            let s = [0, 1, 2].map(|i| ScreenVert { x: x[i], y: y[i], z: z[i], inv_w: 1.0 });
            if b.occluded(&s) {
                rejected += 1;
                let before = b.ids.clone();
                b.rasterize(x, y, z, 1000 + round * 100 + k);
                assert_eq!(before, b.ids, "an occluded triangle changed a sample");
            }
        }
    }
    assert!(rejected > 0, "the test never exercised a rejection");
}

#[test]
fn clearing_only_touched_spans_restores_an_empty_buffer() {
    let mut b = Buffers::default();
    b.reset(20, 10);
    b.rasterize([2 * SUB, 15 * SUB, 4 * SUB], [SUB, 3 * SUB, 9 * SUB], [0.5; 3], 0);
    assert!(b.ids.contains(&0));
    b.reset(20, 10);
    assert!(b.ids.iter().all(|&i| i == EMPTY));
    assert!(b.depth.iter().all(|&d| d == f32::INFINITY));
    assert!(b.span_lo.iter().zip(&b.span_hi).all(|(lo, hi)| lo >= hi));
}

#[test]
fn clipping_at_the_near_plane_is_consistent_for_neighbours() {
    let v = |x: f32, y: f32, z: f32, w: f32| ClipVert { clip: Vec4::new(x, y, z, w), ..ClipVert::default() };
    let a = v(0.0, 0.0, -1.0, 0.5);
    let b = v(1.0, 0.0, 1.0, 2.0);
    let c1 = v(0.0, 1.0, 1.0, 2.0);
    let c2 = v(0.0, -1.0, 1.0, 2.0);
    let mut p1 = [ClipVert::default(); MAX_CLIP_VERTS];
    let mut p2 = [ClipVert::default(); MAX_CLIP_VERTS];
    let n1 = clip_polygon(&[a, b, c1], &mut p1);
    let n2 = clip_polygon(&[b, a, c2], &mut p2);
    assert_eq!((n1, n2), (4, 4));
    let on_ab = |p: &[ClipVert]| p.iter().find(|q| q.clip.y == 0.0 && q.clip.z == 0.0).map(|q| q.clip);
    let (e1, e2) = (on_ab(&p1[..n1]), on_ab(&p2[..n2]));
    assert!(e1.is_some());
    assert_eq!(e1, e2, "shared edge clipped to different points");
    for p in &p1[..n1] {
        assert!(p.clip.z >= 0.0);
    }
    // Entirely behind: nothing.
    assert_eq!(clip_polygon(&[v(0.0, 0.0, -1.0, 1.0), v(1.0, 0.0, -1.0, 1.0), v(0.0, 1.0, -2.0, 1.0)], &mut p1), 0);
}

/// `round_to_i64` is `f32::round` then `as i64` for every kind of input: halves of both
/// signs, neighbours of halves, large and huge values, infinities and NaN.
#[test]
fn round_to_i64_matches_std_round() {
    let mut values = vec![0.0f32, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, f32::INFINITY, f32::NEG_INFINITY, f32::NAN];
    values.extend([8_388_607.5f32, 8_388_608.0, 16_777_217.0, 1e19, -1e19, 9.3e18, -9.3e18, f32::MAX, f32::MIN]);
    for k in -5000i32..5000 {
        let h = k as f32 + 0.5;
        values.extend([h, h.next_up(), h.next_down(), k as f32 * 0.37, k as f32 * 1234.567]);
    }
    for v in values {
        assert_eq!(round_to_i64(v), v.round() as i64, "{v:e}");
    }
}

#[test]
fn bad_options_are_rejected() {
    let avatar = crate::render::synthetic::avatar(&Default::default());
    let o = RenderOptions { width: 0, ..RenderOptions::default() };
    assert!(matches!(Renderer::new(&avatar, o), Err(RenderError::BadSize { .. })));
    let o = RenderOptions { supersample: 9, ..RenderOptions::default() };
    assert_eq!(Renderer::new(&avatar, o).err(), Some(RenderError::BadSupersample(9)));
}

#[test]
fn hostile_poses_do_not_panic() {
    let avatar = crate::render::synthetic::avatar(&Default::default());
    let opts = RenderOptions { width: 32, height: 24, ..RenderOptions::default() };
    let mut r = Renderer::new(&avatar, opts).unwrap();
    let mut pose = crate::render::neutral_pose(&avatar);
    pose.meshes[0].positions[3] = Vec3::NAN;
    pose.meshes[0].positions[4] = Vec3::splat(1e30);
    pose.meshes[1].positions.truncate(5);
    pose.meshes[2].normals.clear();
    pose.meshes.push(crate::face::PosedMesh { instance: 99, geometry: 99, positions: vec![], normals: vec![] });
    let img = r.render(&pose);
    assert_eq!(img.dimensions(), (32, 24));
}

/// `viewport_code` marks the sides beyond which a clip-space point lies (NaN: none).
#[test]
fn viewport_code_marks_each_side() {
    let code = |x: f32, y: f32, w: f32| viewport_code(Vec4::new(x, y, 0.5, w));
    assert_eq!(code(0.0, 0.0, 1.0), 0);
    assert_eq!(code(1.0, -1.0, 1.0), 0, "on the edges is inside");
    assert_eq!(code(2.0, 0.0, 1.0), 1);
    assert_eq!(code(-2.0, 0.0, 1.0), 2);
    assert_eq!(code(0.0, 2.0, 1.0), 4);
    assert_eq!(code(0.0, -2.0, 1.0), 8);
    assert_eq!(code(3.0, 3.0, 1.0), 5);
    assert_eq!(code(f32::NAN, 0.0, 1.0), 0);
}

/// The renderer drops triangles whose corners share a `viewport_code` side before any set-up:
/// such a triangle, rasterised anyway, covers no sample centre, even with corners a few
/// millionths beyond the edge.
#[test]
fn triangles_beyond_one_viewport_side_cover_no_sample() {
    let (sw, sh) = (40usize, 30usize);
    let mut b = Buffers::default();
    b.reset(sw, sh);
    let mut rand = xorshift(0x0ff5_c7ee);
    let coord = |rand: &mut dyn FnMut(i64) -> i64| match rand(3) {
        // Just beyond an edge.
        0 => (1.0 + rand(50) as f32 * 1e-6) * if rand(2) == 0 { 1.0 } else { -1.0 },
        _ => (rand(2601) - 1300) as f32 / 1000.0,
    };
    let (mut tested, mut crossing) = (0, 0);
    for _ in 0..40_000 {
        let mut corner = || {
            let w = 0.5 + rand(1000) as f32 / 400.0;
            let (x, y) = (coord(&mut rand), coord(&mut rand));
            Vec4::new(x * w, y * w, 0.5 * w, w)
        };
        let c = [corner(), corner(), corner()];
        let (Some(s0), Some(s1), Some(s2)) = (
            project(c[0], sw as f32, sh as f32),
            project(c[1], sw as f32, sh as f32),
            project(c[2], sw as f32, sh as f32),
        ) else {
            continue;
        };
        let area = orient(s0.x, s0.y, s1.x, s1.y, s2.x, s2.y);
        if area == 0 {
            continue;
        }
        let meta = TriMeta { geometry: 0, mesh: 0, source: 0, two_sided: true };
        let covered = b.push_triangle([s0, s1, s2], area, [Corner::default(); 3], meta);
        let codes = c.map(viewport_code);
        if codes[0] & codes[1] & codes[2] != 0 {
            tested += 1;
            assert!(!covered, "{c:?} shares a side {codes:?} but covers a sample");
        } else if covered && codes.iter().any(|&k| k != 0) {
            crossing += 1;
        }
    }
    assert!(tested > 1000 && crossing > 500, "{tested} beyond one side, {crossing} crossing an edge and drawn");
}

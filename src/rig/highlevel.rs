//! Visemes (FAP 1) and expressions (FAP 2) as combinations of low-level FAPs.
//!
//! Amplitude convention (vrml-face-nodes.md §3.2 leaves it open; decided here): a FAP 1 / FAP 2
//! table is driven by the blend weight / intensity, 0..63, with unit size 1 (FapUnit::None).
//! Borders are [0, 21, 42, 63]: at 63 the table gives exactly the displacement of the listed
//! low-level FAP values (evaluated through their own tables, so rotations such as the jaw stay
//! rotations), at 21 and 42 one third and two thirds of those values.
//!
//! Sources of the combinations:
//! - joy, anger, fear, disgust: the peak frame (largest total |FAP|) of the Xface emotion
//!   animations `joy.fap`, `anger.fap`, `fear.fap`, `disgust.fap` (FBK-irst, zlib-style licence,
//!   in `tests/vectors/fba/fap/`), keeping the face FAPs and dropping head and eyeball
//!   rotations; the full blink (19/20 = 1024) in disgust's peak frame is replaced by a slight
//!   narrowing (150).
//! - sadness and surprise: FACS action-unit descriptions (Ekman & Friesen; as summarised e.g. at
//!   <https://www.jurreblom.nl/work/facial-expression-illustrations>): sadness = AU1 inner brow
//!   raiser + AU4 brow lowerer + AU15 lip corner depressor (+ AU17 chin raiser, drooping lids);
//!   surprise = AU1 + AU2 brow raisers + AU5 upper lid raiser + AU26 jaw drop. The FAP amounts
//!   are this project's choice.
//! - visemes: the phoneme classes are the standard's (bitstream.md §5, vrml-face-nodes.md §4.5);
//!   the mouth shapes are this project's, from textbook articulatory descriptions (bilabial
//!   closure for p b m, lower lip to upper teeth for f v, tongue tip between the teeth for th,
//!   tongue tip to the alveolar ridge for t d n l, tongue body to the velum for k g, rounded
//!   protruded lips for ch sh and u, spread lips for s and i, open jaw for a).

use std::collections::BTreeMap;

use glam::Vec3;

use crate::face::{FaceDefMesh, FaceDefTable, Geometry};
use crate::fap::tables::{EXPRESSION_NAMES, VISEME_NAMES};
use crate::fap::Fapu;

use super::build::{eval_mesh, unit_of};
use super::report::{FapReport, MeshReport, Status};

/// FAP 1/2 borders.
pub const HIGH_LEVEL_BORDERS: [i32; 4] = [0, 21, 42, 63];
/// Full intensity / blend.
pub const FULL: i32 = 63;

/// (FAP id, select, low-level FAP values at full intensity).
pub type Combo = (u8, u8, &'static [(u8, i32)]);

/// Expressions 1..=6 (EXPRESSION_NAMES order).
pub const EXPRESSIONS: [Combo; 6] = [
    (
        2,
        1,
        &[
            (3, 227),
            (4, -91),
            (5, -327),
            (6, 110),
            (7, 110),
            (8, -91),
            (9, -91),
            (10, -327),
            (11, -327),
            (12, 150),
            (13, 150),
            (14, 22),
            (16, -1),
            (17, -8),
            (19, 128),
            (20, 128),
            (21, 64),
            (22, 64),
            (41, 148),
            (42, 148),
            (51, -92),
            (52, -327),
            (53, 110),
            (54, 110),
            (55, -92),
            (56, -92),
            (57, -327),
            (58, -327),
            (59, 150),
            (60, 150),
        ],
    ),
    (
        2,
        2,
        &[
            (31, 150),
            (32, 150),
            (37, 60),
            (38, 60),
            (33, -40),
            (34, -40),
            (19, 200),
            (20, 200),
            (12, -150),
            (13, -150),
            (59, -150),
            (60, -150),
            (5, 60),
            (52, 60),
            (18, 100),
        ],
    ),
    (
        2,
        3,
        &[
            (3, 227),
            (4, -91),
            (5, -327),
            (6, 110),
            (7, 110),
            (8, -91),
            (9, -91),
            (10, -327),
            (11, -327),
            (14, 22),
            (16, -1),
            (17, -8),
            (19, -100),
            (20, -100),
            (31, -70),
            (32, -70),
            (33, -35),
            (34, -35),
            (37, 70),
            (38, 70),
            (41, 48),
            (42, 48),
            (51, -92),
            (52, -327),
            (53, 110),
            (54, 110),
            (55, -92),
            (56, -92),
            (57, -327),
            (58, -327),
        ],
    ),
    (
        2,
        4,
        &[
            (3, 571),
            (4, 10),
            (5, -735),
            (6, 60),
            (7, 60),
            (8, 10),
            (9, 10),
            (10, -735),
            (11, -735),
            (12, -400),
            (13, -400),
            (14, 17),
            (16, -3),
            (17, -8),
            (19, -200),
            (20, -200),
            (21, -100),
            (22, -100),
            (31, 50),
            (32, 50),
            (33, 100),
            (34, 100),
            (35, 50),
            (36, 50),
            (37, 75),
            (38, 75),
            (41, 50),
            (42, 50),
            (51, 12),
            (52, -735),
            (53, 60),
            (54, 60),
            (55, 12),
            (56, 12),
            (57, -735),
            (58, -735),
            (59, -400),
            (60, -400),
        ],
    ),
    (
        2,
        5,
        &[
            (3, 83),
            (4, -190),
            (5, -95),
            (6, 9),
            (7, 9),
            (8, -190),
            (9, -190),
            (10, -95),
            (11, -95),
            (14, 8),
            (16, -5),
            (17, -13),
            (18, 300),
            (19, 150),
            (20, 150),
            (31, -30),
            (32, -30),
            (33, -15),
            (34, -15),
            (37, 30),
            (38, 30),
            (41, 7),
            (42, 7),
            (51, -185),
            (52, -95),
            (53, 9),
            (54, 9),
            (55, -185),
            (56, -185),
            (57, -95),
            (58, -95),
            (61, 50),
            (62, 50),
        ],
    ),
    (
        2,
        6,
        &[
            (31, 200),
            (32, 200),
            (33, 250),
            (34, 250),
            (35, 200),
            (36, 200),
            (19, -200),
            (20, -200),
            (3, 400),
            (5, -100),
            (52, -100),
        ],
    ),
];

/// Visemes 1..=14 (VISEME_NAMES order).
pub const VISEMES: [Combo; 14] = [
    (1, 1, &[(4, 150), (5, 170), (8, 120), (9, 120), (10, 140), (11, 140), (51, 100), (52, 100), (16, 40), (17, 40)]),
    (1, 2, &[(5, 260), (10, 220), (11, 220), (16, -120), (52, 160), (57, 130), (58, 130), (4, -50)]),
    (1, 3, &[(3, 120), (45, 300), (44, 80)]),
    (1, 4, &[(3, 100), (44, 250), (45, 100)]),
    (1, 5, &[(3, 150), (46, 250)]),
    (1, 6, &[(3, 100), (16, 200), (17, 200), (6, -100), (7, -100), (53, -100), (54, -100), (4, -60), (5, -60)]),
    (1, 7, &[(3, 40), (6, 80), (7, 80), (53, 80), (54, 80), (4, -50), (5, -50)]),
    (1, 8, &[(3, 120), (44, 300)]),
    (1, 9, &[(3, 120), (16, 120), (17, 120), (6, -80), (7, -80), (53, -80), (54, -80), (46, 100)]),
    (1, 10, &[(3, 500), (4, -80), (6, 60), (7, 60)]),
    (1, 11, &[(3, 250), (6, 120), (7, 120), (53, 120), (54, 120), (4, -60)]),
    (1, 12, &[(3, 150), (6, 180), (7, 180), (53, 180), (54, 180), (12, 60), (13, 60), (59, 60), (60, 60)]),
    (1, 13, &[(3, 400), (6, -150), (7, -150), (53, -150), (54, -150), (16, 150), (17, 150)]),
    (1, 14, &[(3, 150), (6, -250), (7, -250), (53, -250), (54, -250), (16, 250), (17, 250), (4, 60)]),
];

/// (FAP id, select, name, low-level FAP values at full intensity).
pub type NamedCombo = (u8, u8, &'static str, &'static [(u8, i32)]);

/// All combinations with their names.
pub fn definitions() -> Vec<NamedCombo> {
    let name = |fap: u8, sel: u8| -> &'static str {
        if fap == 1 {
            VISEME_NAMES.get(usize::from(sel)).copied().unwrap_or("?")
        } else {
            EXPRESSION_NAMES.get(usize::from(sel)).copied().unwrap_or("?")
        }
    };
    VISEMES.iter().chain(EXPRESSIONS.iter()).map(|&(f, s, c)| (f, s, name(f, s), c)).collect()
}

/// Build one high-level table from the low-level tables (`low`: FAP -> its meshes).
#[allow(clippy::too_many_arguments)]
pub fn build(
    fap_id: u8,
    select: u8,
    name: &str,
    combo: &[(u8, i32)],
    low: &BTreeMap<u8, Vec<FaceDefMesh>>,
    fapu: &Fapu,
    geos: &[Geometry],
    report_mesh: impl Fn(&FaceDefMesh) -> MeshReport,
) -> (Option<FaceDefTable>, FapReport) {
    let missing: Vec<u8> = combo.iter().map(|c| c.0).filter(|f| !low.contains_key(f)).collect();
    // geometry -> vertex -> displacement per border
    let mut acc: BTreeMap<usize, BTreeMap<u32, [Vec3; 4]>> = BTreeMap::new();
    for &(f, value) in combo {
        let Some(meshes) = low.get(&f) else { continue };
        let u = fapu.size(unit_of(f)) as f32;
        for m in meshes {
            // Displacements at each border, parallel to `m.coord_index`.
            let at_borders =
                HIGH_LEVEL_BORDERS.map(|border| eval_mesh(m, value as f32 * border as f32 / FULL as f32, u));
            let per_geo = acc.entry(m.geometry).or_default();
            for (k, &v) in m.coord_index.iter().enumerate() {
                let sums = per_geo.entry(v).or_insert([Vec3::ZERO; 4]);
                for (sum, d) in sums.iter_mut().zip(&at_borders) {
                    if let Some(dv) = d.get(k) {
                        *sum += *dv;
                    }
                }
            }
        }
    }
    let mut meshes = Vec::new();
    for (g, verts) in acc {
        let mut coord_index = Vec::new();
        let mut displacements = Vec::new();
        for (v, d) in verts {
            if d.iter().all(|x| x.length() < 1e-7) {
                continue;
            }
            coord_index.push(v);
            let intervals = HIGH_LEVEL_BORDERS.iter().zip(HIGH_LEVEL_BORDERS.iter().skip(1));
            for ((&b0, &b1), (&d0, &d1)) in intervals.zip(d.iter().zip(d.iter().skip(1))) {
                displacements.push((d1 - d0) / (b1 - b0) as f32);
            }
        }
        if !coord_index.is_empty() {
            meshes.push(FaceDefMesh {
                geometry: g,
                interval_borders: HIGH_LEVEL_BORDERS.to_vec(),
                coord_index,
                displacements,
            });
        }
    }
    let max_displacement =
        meshes.iter().flat_map(|m| eval_mesh(m, FULL as f32, 1.0)).map(|d| d.length()).fold(0.0, f32::max);
    let combo_text: Vec<String> = combo.iter().map(|(f, v)| format!("{f}={v}")).collect();
    let mut note = format!("combination at intensity 63: {}", combo_text.join(" "));
    if !missing.is_empty() {
        note.push_str(&format!("; FAPs without a table (ignored): {missing:?}"));
    }
    let rep = FapReport {
        fap: fap_id,
        high_level_select: select,
        name: name.to_string(),
        unit: "-",
        status: if meshes.is_empty() { Status::Skipped } else { Status::Rigged },
        note,
        feature_point: None,
        anchor: None,
        borders: HIGH_LEVEL_BORDERS.to_vec(),
        meshes: meshes.iter().map(&report_mesh).collect(),
        transforms: vec![],
        typical_range: FULL,
        max_displacement,
        feature_point_displacement: None,
    };
    let _ = geos;
    let table =
        (!meshes.is_empty()).then(|| FaceDefTable { fap_id, high_level_select: select, meshes, transforms: vec![] });
    (table, rep)
}

//! Wavefront OBJ reader and writer for [`Geometry`].
//!
//! Reading: `v`, `vt`, `vn` and `f` (forms `v`, `v/vt`, `v//vn`, `v/vt/vn`; negative indices
//! count back from the latest element); polygons are fan-triangulated; `o` and `g` start a new
//! geometry named after them (`usemtl`, `mtllib`, `s`, `l`, `p` and unknown statements are
//! ignored). Vertex numbering: a file with a single object keeps every `v` line in order, so
//! vertex k of the geometry is OBJ vertex k + 1 (landmark indices of meshes such as MediaPipe's
//! survive); with several objects each geometry holds the vertices its faces use, in ascending
//! OBJ order.
//!
//! Writing: one `o` block per mesh, `v`, one `vt` per triangle corner when the mesh has UVs,
//! `vn` per vertex when it has normals, and `f v/vt/vn` triangles.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::model::{Geometry, Material};

/// Largest polygon accepted (corners per `f` line).
pub const MAX_POLYGON_CORNERS: usize = 4096;

/// What is wrong with an OBJ file.
#[derive(Debug, thiserror::Error)]
pub enum ObjError {
    /// Malformed input, with the line it was found on.
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// File name (or `<memory>`).
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The rule broken.
        message: String,
    },
    /// The file holds no triangles at all.
    #[error("{file}: no faces")]
    Empty {
        /// File name.
        file: PathBuf,
    },
    /// The file could not be read.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}

/// One face corner: (vertex, uv, normal) global 0-based indices.
type Corner = (usize, Option<usize>, Option<usize>);

#[derive(Default)]
struct Group {
    name: String,
    /// Corners: (vertex, uv, normal) global 0-based indices.
    triangles: Vec<[Corner; 3]>,
}

/// Read an OBJ file.
pub fn read_obj(path: &Path) -> Result<Vec<Geometry>, ObjError> {
    let bytes = crate::io::read_file(path)?;
    let text = String::from_utf8_lossy(&bytes);
    parse_obj(&text, path)
}

/// Parse OBJ text; `file` is only used in error messages.
pub fn parse_obj(text: &str, file: &Path) -> Result<Vec<Geometry>, ObjError> {
    let err = |line: usize, message: String| ObjError::Syntax { file: file.to_path_buf(), line, message };
    let mut v: Vec<Vec3> = Vec::new();
    let mut vt: Vec<Vec2> = Vec::new();
    let mut vn: Vec<Vec3> = Vec::new();
    let mut groups: Vec<Group> = vec![Group { name: "mesh".into(), ..Group::default() }];
    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else { continue };
        let floats = |words: std::str::SplitWhitespace<'_>, need: usize| -> Result<Vec<f32>, ObjError> {
            let vals: Vec<f32> = words
                .map(|w| w.parse::<f32>().map_err(|_| err(line_no, format!("'{w}' is not a number"))))
                .collect::<Result<_, _>>()?;
            if vals.len() < need {
                return Err(err(line_no, format!("'{keyword}' needs {need} numbers, found {}", vals.len())));
            }
            if vals.iter().any(|x| !x.is_finite()) {
                return Err(err(line_no, format!("'{keyword}' value is not finite")));
            }
            Ok(vals)
        };
        match keyword {
            "v" => {
                if let [x, y, z, ..] = *floats(words, 3)?.as_slice() {
                    v.push(Vec3::new(x, y, z));
                }
            }
            "vt" => {
                if let [s, ref rest @ ..] = *floats(words, 1)?.as_slice() {
                    vt.push(Vec2::new(s, rest.first().copied().unwrap_or(0.0)));
                }
            }
            "vn" => {
                if let [x, y, z, ..] = *floats(words, 3)?.as_slice() {
                    vn.push(Vec3::new(x, y, z));
                }
            }
            "o" | "g" => {
                let name: Vec<&str> = words.collect();
                let name = if name.is_empty() { format!("mesh{}", groups.len()) } else { name.join("_") };
                match groups.last_mut() {
                    Some(g) if g.triangles.is_empty() => g.name = name,
                    _ => groups.push(Group { name, ..Group::default() }),
                }
            }
            "f" => {
                let mut corners = Vec::new();
                for w in words {
                    if corners.len() >= MAX_POLYGON_CORNERS {
                        return Err(err(line_no, format!("polygon has more than {MAX_POLYGON_CORNERS} corners")));
                    }
                    let mut parts = w.split('/');
                    let resolve = |s: Option<&str>, count: usize, what: &str| -> Result<Option<usize>, ObjError> {
                        let Some(s) = s.filter(|s| !s.is_empty()) else { return Ok(None) };
                        let i: i64 = s.parse().map_err(|_| err(line_no, format!("'{s}' is not a {what} index")))?;
                        let count_i = i64::try_from(count).unwrap_or(i64::MAX);
                        let idx = if i > 0 && i <= count_i {
                            i - 1
                        } else if i < 0 && -i <= count_i {
                            count_i + i
                        } else {
                            return Err(err(line_no, format!("{what} index {i} out of range (1..={count})")));
                        };
                        Ok(usize::try_from(idx).ok())
                    };
                    let vi = resolve(parts.next(), v.len(), "vertex")?
                        .ok_or_else(|| err(line_no, format!("face corner '{w}' has no vertex index")))?;
                    let ti = resolve(parts.next(), vt.len(), "texture")?;
                    let ni = resolve(parts.next(), vn.len(), "normal")?;
                    corners.push((vi, ti, ni));
                }
                if corners.len() < 3 {
                    return Err(err(line_no, format!("face has {} corners, needs at least 3", corners.len())));
                }
                if let (Some(g), Some((&c0, rest))) = (groups.last_mut(), corners.split_first()) {
                    // A fan from the first corner.
                    for w in rest.windows(2) {
                        if let [b, c] = *w {
                            g.triangles.push([c0, b, c]);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    groups.retain(|g| !g.triangles.is_empty());
    if groups.is_empty() {
        return Err(ObjError::Empty { file: file.to_path_buf() });
    }
    let single = groups.len() == 1;
    Ok(groups.into_iter().map(|g| build_geometry(g, &v, &vt, &vn, single)).collect())
}

fn build_geometry(g: Group, v: &[Vec3], vt: &[Vec2], vn: &[Vec3], keep_all: bool) -> Geometry {
    // Global -> local vertex numbering.
    let mut map: BTreeMap<usize, u32> = BTreeMap::new();
    if keep_all {
        for i in 0..v.len() {
            map.insert(i, i as u32);
        }
    } else {
        for t in &g.triangles {
            for c in t {
                map.insert(c.0, 0);
            }
        }
        for (k, slot) in map.values_mut().enumerate() {
            *slot = k as u32;
        }
    }
    let positions: Vec<Vec3> = map.keys().map(|&i| v.get(i).copied().unwrap_or(Vec3::ZERO)).collect();
    let triangles: Vec<[u32; 3]> = g.triangles.iter().map(|t| t.map(|c| map.get(&c.0).copied().unwrap_or(0))).collect();
    let corner_uvs = if g.triangles.iter().all(|t| t.iter().all(|c| c.1.is_some())) {
        Some(
            g.triangles.iter().map(|t| t.map(|c| c.1.and_then(|i| vt.get(i)).copied().unwrap_or(Vec2::ZERO))).collect(),
        )
    } else {
        None
    };
    // Per-vertex normals only when every corner has one and they agree per vertex.
    let mut normals: Option<Vec<Option<Vec3>>> = Some(vec![None; positions.len()]);
    for t in &g.triangles {
        for c in t {
            let (Some(list), Some(ni)) = (normals.as_mut(), c.2) else {
                normals = None;
                break;
            };
            let n = vn.get(ni).copied().unwrap_or(Vec3::Z);
            let local = map.get(&c.0).copied().unwrap_or(0) as usize;
            match list.get_mut(local) {
                Some(slot @ None) => *slot = Some(n),
                Some(Some(old)) if (*old - n).length() < 1e-5 => {}
                _ => {
                    normals = None;
                    break;
                }
            }
        }
    }
    let normals = normals.map(|l| l.into_iter().map(|n| n.unwrap_or(Vec3::Z)).collect());
    Geometry {
        name: g.name,
        coord_def: None,
        positions,
        triangles,
        corner_uvs,
        normals,
        crease_angle: 0.0,
        solid: false,
        material: Material::default(),
    }
}

/// One mesh to write: borrowed buffers (a geometry, or a posed copy of one).
#[derive(Clone, Copy, Debug)]
pub struct ObjMesh<'a> {
    /// Object name (`o` line).
    pub name: &'a str,
    /// Vertex positions.
    pub positions: &'a [Vec3],
    /// Triangles indexing `positions`.
    pub triangles: &'a [[u32; 3]],
    /// Per-corner UVs parallel to `triangles`.
    pub corner_uvs: Option<&'a [[Vec2; 3]]>,
    /// Per-vertex normals parallel to `positions`.
    pub normals: Option<&'a [Vec3]>,
}

impl<'a> From<&'a Geometry> for ObjMesh<'a> {
    fn from(g: &'a Geometry) -> Self {
        ObjMesh {
            name: &g.name,
            positions: &g.positions,
            triangles: &g.triangles,
            corner_uvs: g.corner_uvs.as_deref(),
            normals: g.normals.as_deref(),
        }
    }
}

/// OBJ text for several meshes (shortest round-trip float formatting).
pub fn obj_to_string(meshes: &[ObjMesh<'_>]) -> String {
    let mut out = String::from("# written by fba\n");
    let (mut v0, mut t0, mut n0) = (1usize, 1usize, 1usize);
    for m in meshes {
        let name: String = m.name.chars().map(|c| if c.is_whitespace() { '_' } else { c }).collect();
        let _ = writeln!(out, "o {}", if name.is_empty() { "mesh" } else { &name });
        for p in m.positions {
            let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
        }
        let uvs = m.corner_uvs.filter(|u| u.len() == m.triangles.len());
        if let Some(uvs) = uvs {
            for t in uvs {
                for c in t {
                    let _ = writeln!(out, "vt {} {}", c.x, c.y);
                }
            }
        }
        let normals = m.normals.filter(|n| n.len() == m.positions.len());
        if let Some(ns) = normals {
            for n in ns {
                let _ = writeln!(out, "vn {} {} {}", n.x, n.y, n.z);
            }
        }
        for (k, t) in m.triangles.iter().enumerate() {
            out.push('f');
            for (c, &vi) in t.iter().enumerate() {
                let vi = v0 + vi as usize;
                match (uvs.is_some(), normals.is_some()) {
                    (false, false) => {
                        let _ = write!(out, " {vi}");
                    }
                    (true, false) => {
                        let _ = write!(out, " {vi}/{}", t0 + 3 * k + c);
                    }
                    (false, true) => {
                        let _ = write!(out, " {vi}//{}", n0 + (vi - v0));
                    }
                    (true, true) => {
                        let _ = write!(out, " {vi}/{}/{}", t0 + 3 * k + c, n0 + (vi - v0));
                    }
                }
            }
            out.push('\n');
        }
        v0 += m.positions.len();
        if uvs.is_some() {
            t0 += 3 * m.triangles.len();
        }
        if normals.is_some() {
            n0 += m.positions.len();
        }
    }
    out
}

/// Write meshes to an OBJ file atomically.
pub fn write_obj(path: &Path, meshes: &[ObjMesh<'_>]) -> Result<(), crate::io::IoError> {
    crate::io::write_atomic(path, obj_to_string(meshes).as_bytes())
}

/// The fuzz target's body (shared with `tests/fuzz_replay_obj_parse.rs`): parse; on success
/// the written text must parse back to the same triangles and positions.
pub fn fuzz_one(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(geos) = parse_obj(&text, Path::new("fuzz.obj")) else { return };
    let meshes: Vec<ObjMesh<'_>> = geos.iter().map(ObjMesh::from).collect();
    let again = parse_obj(&obj_to_string(&meshes), Path::new("again.obj"));
    let Ok(again) = again else { panic!("written OBJ does not parse back") };
    assert_eq!(again.len(), geos.len());
    for (a, b) in geos.iter().zip(&again) {
        assert_eq!(a.triangles, b.triangles);
        if geos.len() == 1 {
            assert_eq!(a.positions, b.positions);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn p() -> &'static Path {
        Path::new("t.obj")
    }

    #[test]
    fn quads_are_triangulated_and_negative_indices_resolve() {
        let g = parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n", p()).unwrap();
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn objects_split_and_renumber() {
        let text = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 4/ 5 6\n";
        let g = parse_obj(text, p()).unwrap();
        assert_eq!(g.iter().map(|g| g.name.as_str()).collect::<Vec<_>>(), ["a", "b"]);
        assert_eq!(g[1].positions[0], Vec3::new(5.0, 0.0, 0.0));
        assert_eq!(g[1].triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 9\n", p()).unwrap_err().to_string();
        assert!(e.starts_with("t.obj:3:"), "{e}");
        let e = parse_obj("v 0 0\n", p()).unwrap_err().to_string();
        assert!(e.contains(":1:"), "{e}");
        assert!(matches!(parse_obj("v 0 0 0\n", p()), Err(ObjError::Empty { .. })));
    }

    proptest! {
        #[test]
        fn write_then_read_round_trips(
            pts in proptest::collection::vec((-1e3f32..1e3, -1e3f32..1e3, -1e3f32..1e3), 3..20),
            tris in proptest::collection::vec((0usize..1000, 0usize..1000, 0usize..1000), 1..20),
            with_uv in any::<bool>(),
        ) {
            let positions: Vec<Vec3> = pts.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            let n = positions.len();
            let triangles: Vec<[u32; 3]> = tris.iter().map(|&(a, b, c)| [(a % n) as u32, (b % n) as u32, (c % n) as u32]).collect();
            let uvs: Vec<[Vec2; 3]> = triangles.iter().enumerate().map(|(k, _)| [Vec2::new(k as f32 * 0.5, 0.25), Vec2::ZERO, Vec2::ONE]).collect();
            let mesh = ObjMesh { name: "m", positions: &positions, triangles: &triangles, corner_uvs: with_uv.then_some(&uvs[..]), normals: None };
            let back = parse_obj(&obj_to_string(&[mesh]), p()).unwrap();
            prop_assert_eq!(back.len(), 1);
            prop_assert_eq!(&back[0].positions, &positions);
            prop_assert_eq!(&back[0].triangles, &triangles);
            if with_uv { prop_assert_eq!(back[0].corner_uvs.as_ref(), Some(&uvs)); }
        }
    }
}

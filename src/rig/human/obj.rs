//! Reader of the MakeHuman base mesh (`3dobjs/base.obj`): every `v` line in file order (so the
//! face units' 0-based vertex indices index [`BaseMesh::positions`] directly), the `vt` lines,
//! and the polygons with their `g` group. Only what the hm08 file uses is accepted: `v`, `vt`,
//! `g`, `f` with `v` or `v/vt` corners (1-based, positive), comments, `s`, `o`, `usemtl`,
//! `mtllib` (ignored).

use std::path::Path;

use glam::{Vec2, Vec3};

use super::HumanError;

/// One polygon of the base mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseFace {
    /// Index into [`BaseMesh::groups`].
    pub group: usize,
    /// Vertex indices (0-based) of the corners, in file order.
    pub vertices: Vec<u32>,
    /// Texture coordinate indices (0-based) of the corners, when the face has them.
    pub uvs: Option<Vec<u32>>,
}

/// The base mesh as read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BaseMesh {
    /// `v` lines, in file units (decimetres).
    pub positions: Vec<Vec3>,
    /// `vt` lines.
    pub uvs: Vec<Vec2>,
    /// Group names in order of first appearance.
    pub groups: Vec<String>,
    /// Polygons.
    pub faces: Vec<BaseFace>,
}

impl BaseMesh {
    /// Index of group `name`.
    pub fn group(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g == name)
    }

    /// Sorted distinct vertices of the faces of group `name` (empty when the group is absent).
    pub fn group_vertices(&self, name: &str) -> Vec<u32> {
        let Some(g) = self.group(name) else { return Vec::new() };
        let mut v: Vec<u32> = self.faces.iter().filter(|f| f.group == g).flat_map(|f| f.vertices.clone()).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Mean position of the vertices of group `name` (the joint cubes mark joint centres).
    pub fn group_centre(&self, name: &str) -> Option<Vec3> {
        let v = self.group_vertices(name);
        if v.is_empty() {
            return None;
        }
        let sum: Vec3 = v.iter().filter_map(|&i| self.positions.get(i as usize)).copied().sum();
        Some(sum / v.len() as f32)
    }
}

fn err(path: &Path, line: usize, message: impl Into<String>) -> HumanError {
    HumanError::Asset { path: path.to_path_buf(), line, message: message.into() }
}

fn floats<const N: usize>(path: &Path, line: usize, rest: &str) -> Result<[f32; N], HumanError> {
    let mut out = [0f32; N];
    let mut it = rest.split_whitespace();
    for slot in out.iter_mut() {
        let tok = it.next().ok_or_else(|| err(path, line, format!("expected {N} numbers")))?;
        let v: f32 = tok.parse().map_err(|_| err(path, line, format!("{tok:?} is not a number")))?;
        if !v.is_finite() {
            return Err(err(path, line, format!("{tok:?} is not finite")));
        }
        *slot = v;
    }
    Ok(out)
}

fn index(path: &Path, line: usize, tok: &str, count: usize, what: &str) -> Result<u32, HumanError> {
    let k: u64 = tok.parse().map_err(|_| err(path, line, format!("{what} index {tok:?} is not a positive number")))?;
    if k == 0 || k > count as u64 {
        return Err(err(path, line, format!("{what} index {k} outside 1..={count} (declared so far)")));
    }
    u32::try_from(k - 1).map_err(|_| err(path, line, format!("{what} index {k} too large")))
}

/// Parse base-mesh text; `path` names the file in errors.
pub fn parse_base_obj(text: &str, path: &Path) -> Result<BaseMesh, HumanError> {
    let mut mesh = BaseMesh::default();
    let mut group: Option<usize> = None;
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let l = raw.trim();
        let (key, rest) = l.split_once(char::is_whitespace).unwrap_or((l, ""));
        match key {
            "" | "#" | "s" | "o" | "usemtl" | "mtllib" => {}
            k if k.starts_with('#') => {}
            "v" => mesh.positions.push(Vec3::from_array(floats::<3>(path, line, rest)?)),
            "vt" => mesh.uvs.push(Vec2::from_array(floats::<2>(path, line, rest)?)),
            "g" => {
                let name = rest.trim().to_string();
                group = Some(match mesh.groups.iter().position(|g| *g == name) {
                    Some(g) => g,
                    None => {
                        mesh.groups.push(name);
                        mesh.groups.len() - 1
                    }
                });
            }
            "f" => {
                let g = group.ok_or_else(|| err(path, line, "face before any `g` group"))?;
                let mut vertices = Vec::new();
                let mut uvs = Vec::new();
                for corner in rest.split_whitespace() {
                    let mut parts = corner.split('/');
                    let v = parts.next().unwrap_or("");
                    vertices.push(index(path, line, v, mesh.positions.len(), "vertex")?);
                    if let Some(t) = parts.next().filter(|t| !t.is_empty()) {
                        uvs.push(index(path, line, t, mesh.uvs.len(), "texture coordinate")?);
                    }
                }
                if vertices.len() < 3 {
                    return Err(err(path, line, format!("a face needs 3 corners, has {}", vertices.len())));
                }
                let uvs = match uvs.len() {
                    0 => None,
                    k if k == vertices.len() => Some(uvs),
                    _ => return Err(err(path, line, "texture coordinates on some corners only")),
                };
                mesh.faces.push(BaseFace { group: g, vertices, uvs });
            }
            other => return Err(err(path, line, format!("unsupported OBJ statement {other:?}"))),
        }
    }
    if mesh.faces.is_empty() {
        return Err(err(path, 0, "no faces"));
    }
    Ok(mesh)
}

/// Read the base mesh.
pub fn read_base_obj(path: &Path) -> Result<BaseMesh, HumanError> {
    let bytes = crate::io::read_file(path)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| err(path, 0, format!("not UTF-8: {e}")))?;
    parse_base_obj(text, path)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn reads_groups_quads_and_uvs() {
        let text = "# c\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\ng body\ns off\n\
                    f 1/1 2/2 3/3 4/4\ng joint-a\nf 1 2 3\n";
        let m = parse_base_obj(text, Path::new("x.obj")).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.groups, ["body", "joint-a"]);
        assert_eq!(m.faces[0].vertices, [0, 1, 2, 3]);
        assert_eq!(m.faces[0].uvs.as_deref(), Some(&[0, 1, 2, 3][..]));
        assert_eq!(m.faces[1].uvs, None);
        assert_eq!(m.group_vertices("joint-a"), [0, 1, 2]);
        assert_eq!(m.group_centre("joint-a").unwrap(), Vec3::new(2.0 / 3.0, 1.0 / 3.0, 0.0));
    }

    #[test]
    fn bad_input_names_the_line() {
        for (text, needle) in [
            ("v 0 0 0\ng a\nf 1 2 3\n", "line 3"),
            ("v 0 0 x\n", "line 1"),
            ("v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n", "before any"),
            ("v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\ng a\nf 1/1 2 3\n", "some corners"),
            ("v 0 0 0\nl 1 2\n", "unsupported"),
        ] {
            let e = parse_base_obj(text, Path::new("m.obj")).unwrap_err().to_string();
            assert!(e.contains("m.obj") && e.contains(needle), "{text:?}: {e}");
        }
    }
}

//! Reader of MakeHuman `.target` files (the face units): one `VERTEX DX DY DZ` per line, the
//! displacement of base-mesh vertex VERTEX (0-based) at full weight, in the mesh's units.
//! `#` comments and blank lines are skipped.

use std::path::Path;

use glam::Vec3;

use super::HumanError;

/// A shape target: sparse vertex displacements, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Target {
    /// (vertex, displacement) pairs.
    pub offsets: Vec<(u32, Vec3)>,
}

impl Target {
    /// Displacement of `vertex` (zero when the target does not move it). The lists are short
    /// (at most a few thousand rows), and a vertex appearing twice adds up.
    pub fn at(&self, vertex: u32) -> Vec3 {
        self.offsets.iter().filter(|(v, _)| *v == vertex).map(|(_, d)| *d).sum()
    }
}

/// Parse a target; `vertex_count` bounds the indices, `path` names the file in errors.
pub fn parse_target(text: &str, vertex_count: usize, path: &Path) -> Result<Target, HumanError> {
    let err = |line: usize, message: String| HumanError::Asset { path: path.to_path_buf(), line, message };
    let mut offsets = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let toks: Vec<&str> = l.split_whitespace().collect();
        let [v, dx, dy, dz] = toks.as_slice() else {
            return Err(err(line, format!("expected `VERTEX DX DY DZ`, found {} fields", toks.len())));
        };
        let vertex: u32 = v.parse().map_err(|_| err(line, format!("vertex {v:?} is not a whole number")))?;
        if vertex as usize >= vertex_count {
            return Err(err(line, format!("vertex {vertex} outside the base mesh's {vertex_count} vertices")));
        }
        let mut d = [0f32; 3];
        for (slot, tok) in d.iter_mut().zip([dx, dy, dz]) {
            *slot = tok.parse().map_err(|_| err(line, format!("{tok:?} is not a number")))?;
            if !slot.is_finite() {
                return Err(err(line, format!("{tok:?} is not finite")));
            }
        }
        offsets.push((vertex, Vec3::from_array(d)));
    }
    Ok(Target { offsets })
}

/// Read a target file.
pub fn read_target(path: &Path, vertex_count: usize) -> Result<Target, HumanError> {
    let bytes = crate::io::read_file(path)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| HumanError::Asset {
        path: path.to_path_buf(),
        line: 0,
        message: format!("not UTF-8: {e}"),
    })?;
    parse_target(text, vertex_count, path)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn reads_rows() {
        let t = parse_target("# x\n3 0 -.001 0\n\n1 0.5 0 2\n", 4, Path::new("a.target")).unwrap();
        assert_eq!(t.offsets.len(), 2);
        assert_eq!(t.at(3), Vec3::new(0.0, -0.001, 0.0));
        assert_eq!(t.at(1), Vec3::new(0.5, 0.0, 2.0));
        assert_eq!(t.at(0), Vec3::ZERO);
    }

    #[test]
    fn rejects_bad_rows_with_their_line() {
        for (text, needle) in [
            ("1 0 0\n", "found 3 fields"),
            ("9 0 0 0\n", "outside"),
            ("1 0 x 0\n", "not a number"),
            ("a 0 0 0", "whole"),
        ] {
            let e = parse_target(text, 4, Path::new("u.target")).unwrap_err().to_string();
            assert!(e.contains("u.target") && e.contains("line 1") && e.contains(needle), "{e}");
        }
    }
}

//! Photo arguments: files, folders (their images, sorted by name) and simple globs
//! (`*` and `?` in the last path component).

use std::path::{Path, PathBuf};

use super::EstimateError;
use crate::io::IoError;

/// File extensions taken from a folder or glob.
pub const PHOTO_EXTENSIONS: [&str; 5] = ["jpg", "jpeg", "png", "gif", "JPG"];

/// Whether `name` matches `pattern` (`*` any run, `?` one character); iterative, no
/// backtracking blow-up beyond O(n m).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    let (mut pi, mut ni, mut star, mut mark) = (0usize, 0usize, None::<usize>, 0usize);
    while ni < n.len() {
        match p.get(pi) {
            Some('*') => {
                star = Some(pi);
                mark = ni;
                pi += 1;
            }
            Some(&c) if c == '?' || n.get(ni) == Some(&c) => {
                pi += 1;
                ni += 1;
            }
            _ => match star {
                Some(s) => {
                    pi = s + 1;
                    mark += 1;
                    ni = mark;
                }
                None => return false,
            },
        }
    }
    p.get(pi..).unwrap_or_default().iter().all(|&c| c == '*')
}

fn is_photo(p: &Path) -> bool {
    p.extension().and_then(|e| e.to_str()).is_some_and(|e| PHOTO_EXTENSIONS.iter().any(|x| x.eq_ignore_ascii_case(e)))
}

fn list(dir: &Path, keep: impl Fn(&Path) -> bool) -> Result<Vec<PathBuf>, EstimateError> {
    let rd = std::fs::read_dir(dir).map_err(|e| IoError::new(dir, "cannot list folder", e))?;
    let mut out: Vec<PathBuf> =
        rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file() && keep(p)).collect();
    out.sort();
    Ok(out)
}

/// Expand the photo arguments in order.
pub fn expand(args: &[PathBuf]) -> Result<Vec<PathBuf>, EstimateError> {
    let mut out = Vec::new();
    for a in args {
        let s = a.to_string_lossy();
        let name = a.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.contains(['*', '?']) {
            let dir = a.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            let found = list(dir, |p| p.file_name().is_some_and(|n| glob_match(&name, &n.to_string_lossy())))?;
            if found.is_empty() {
                return Err(EstimateError::Photo { path: a.clone(), reason: format!("no file matches '{s}'") });
            }
            out.extend(found);
        } else if a.is_dir() {
            let found = list(a, is_photo)?;
            if found.is_empty() {
                return Err(EstimateError::Photo {
                    path: a.clone(),
                    reason: "folder holds no .jpg/.png/.gif photo".into(),
                });
            }
            out.extend(found);
        } else {
            out.push(a.clone());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("*.jpg", "a.jpg"));
        assert!(glob_match("f??.png", "f01.png"));
        assert!(!glob_match("*.jpg", "a.png"));
        assert!(glob_match("*", ""));
        assert!(glob_match("a*b*c", "aXXbYYc"));
        assert!(!glob_match("a*b*c", "aXXbYY"));
    }

    #[test]
    fn folders_and_globs_expand_sorted() {
        let d = tempfile::tempdir().unwrap();
        for n in ["b.png", "a.jpg", "notes.txt"] {
            std::fs::write(d.path().join(n), b"x").unwrap();
        }
        let got = expand(&[d.path().to_path_buf()]).unwrap();
        assert_eq!(got, vec![d.path().join("a.jpg"), d.path().join("b.png")]);
        let got = expand(&[d.path().join("*.png")]).unwrap();
        assert_eq!(got, vec![d.path().join("b.png")]);
        assert!(expand(&[d.path().join("*.gif")]).is_err());
    }
}

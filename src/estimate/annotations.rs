//! 68-point face annotations (the iBUG 300-W scheme: jaw 0-16, brows 17-26, nose 27-35, eyes
//! 36-47, lips 48-67), read from the two files such sets come in:
//!
//! - dlib's image-metadata XML (`<image file=..><box top left width height><part name x y/>`),
//!   one file for many faces, coordinates 0-based pixels;
//! - PTS files (`version: 1`, `n_points: 68`, `{`, one `x y` line per point, `}`), one face per
//!   file with its image beside it under the same stem (`indoor_001.pts` + `indoor_001.png`),
//!   as 300-W, LFPW, HELEN, AFW and iBUG distribute their hand annotations. **Choice:** PTS
//!   coordinates are read as 1-based pixels (the 300-W convention, which menpo also assumes),
//!   so 1 is subtracted; [`PtsOrigin::ZeroBased`] reads them as they are.
//!
//! A PTS face's box is the bounding box of its 68 points, as 300-W defines its ground-truth
//! boxes. Both readers report errors with the file and the line (and, for PTS, the column).

use std::path::{Path, PathBuf};

use glam::Vec2;

use super::geometry::Rect;
use super::EstimateError;

/// Points of the iBUG 300-W scheme.
pub const POINTS_68: usize = 68;

/// One annotated face.
#[derive(Clone, Debug, PartialEq)]
pub struct AnnotatedFace {
    /// The image: for an XML, its `file` joined to the XML's folder; for a PTS, the image
    /// found beside it.
    pub image: PathBuf,
    /// Face box.
    pub rect: Rect,
    /// The 68 parts (None when absent).
    pub parts: Vec<Option<Vec2>>,
}

/// How the numbers of a PTS file count pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PtsOrigin {
    /// The first pixel's centre is 1 (300-W): 1 is subtracted.
    #[default]
    OneBased,
    /// The first pixel's centre is 0.
    ZeroBased,
}

impl std::str::FromStr for PtsOrigin {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "1" | "one" => Ok(PtsOrigin::OneBased),
            "0" | "zero" => Ok(PtsOrigin::ZeroBased),
            _ => Err(format!("PTS origin is 1 or 0, not {s:?}")),
        }
    }
}

fn attr(tag: &str, name: &str) -> Option<String> {
    for q in ['\'', '"'] {
        let key = format!("{name}={q}");
        if let Some(i) = tag.find(&key) {
            let rest = tag.get(i + key.len()..)?;
            return rest.find(q).and_then(|j| rest.get(..j)).map(str::to_string);
        }
    }
    None
}

fn file_error(path: &Path, line: usize, what: &str) -> EstimateError {
    EstimateError::PointsFile { path: path.to_path_buf(), reason: format!("line {line}: {what}") }
}

/// Parse dlib's image-metadata XML (`<image file=..><box top left width height><part name x
/// y/>..`); images are resolved against `dir`. Tolerant of layout; errors name the file and
/// line.
pub fn parse_dlib_xml(text: &str, path: &Path, dir: &Path) -> Result<Vec<AnnotatedFace>, EstimateError> {
    let bad = |line: usize, what: &str| file_error(path, line, what);
    let mut faces = Vec::new();
    let mut image: Option<String> = None;
    for (n, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with("<image ") {
            image = Some(attr(l, "file").ok_or_else(|| bad(n + 1, "<image> without file"))?);
        } else if l.starts_with("<box ") {
            let num = |k: &str| -> Result<f32, EstimateError> {
                attr(l, k)
                    .and_then(|v| v.parse::<f32>().ok())
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| bad(n + 1, "bad <box> attribute"))
            };
            let (t, le, w, h) = (num("top")?, num("left")?, num("width")?, num("height")?);
            let img = image.as_deref().ok_or_else(|| bad(n + 1, "<box> outside <image>"))?;
            faces.push(AnnotatedFace {
                image: dir.join(img),
                rect: Rect { x0: le, y0: t, x1: le + w, y1: t + h },
                parts: vec![None; POINTS_68],
            });
        } else if l.starts_with("<part ") {
            let face = faces.last_mut().ok_or_else(|| bad(n + 1, "<part> outside <box>"))?;
            let idx: usize = attr(l, "name").and_then(|v| v.parse().ok()).ok_or_else(|| bad(n + 1, "bad part name"))?;
            let coord = |k: &str| attr(l, k).and_then(|v| v.parse::<f32>().ok()).filter(|v| v.is_finite());
            let x = coord("x").ok_or_else(|| bad(n + 1, "bad part x"))?;
            let y = coord("y").ok_or_else(|| bad(n + 1, "bad part y"))?;
            if let Some(slot) = face.parts.get_mut(idx) {
                *slot = Some(Vec2::new(x, y));
            }
        }
    }
    Ok(faces)
}

/// Parse a PTS file (version 1): the points in file order, 1 subtracted for
/// [`PtsOrigin::OneBased`]. Errors name the file, the line and column, and the rule broken.
pub fn parse_pts(text: &str, path: &Path, origin: PtsOrigin) -> Result<Vec<Vec2>, EstimateError> {
    let bad = |line: usize, col: usize, what: String| EstimateError::PointsFile {
        path: path.to_path_buf(),
        reason: format!("{line}:{col}: {what}"),
    };
    // `part` is a piece of `line`: its column is its byte offset + 1.
    let col_of = |line: &str, part: &str| (part.as_ptr() as usize).saturating_sub(line.as_ptr() as usize) + 1;
    let shift = match origin {
        PtsOrigin::OneBased => 1.0,
        PtsOrigin::ZeroBased => 0.0,
    };
    let mut lines = text.lines().enumerate().map(|(n, l)| (n + 1, l));
    let (mut version, mut count) = (None, None);
    let mut open_line = 0;
    for (n, line) in lines.by_ref() {
        let l = line.trim();
        if l.is_empty() {
            continue;
        }
        if l == "{" {
            open_line = n;
            break;
        }
        let Some((key, value)) = l.split_once(':') else {
            return Err(bad(n, 1, format!("expected `version: 1`, `n_points: N` or `{{`, found {l:?}")));
        };
        let value = value.trim();
        match key.trim() {
            "version" => {
                if value != "1" {
                    return Err(bad(n, col_of(line, value), format!("PTS version {value:?}: only version 1 is read")));
                }
                version = Some(1);
            }
            "n_points" => {
                let v: usize = value
                    .parse()
                    .map_err(|_| bad(n, col_of(line, value), format!("n_points {value:?} is not a count")))?;
                count = Some(v);
            }
            other => {
                return Err(bad(n, 1, format!("unknown header {other:?} (PTS version 1 has version and n_points)")))
            }
        }
    }
    if open_line == 0 {
        return Err(bad(text.lines().count().max(1), 1, "no `{` opening the points".into()));
    }
    if version.is_none() {
        return Err(bad(open_line, 1, "no `version: 1` line before `{`".into()));
    }
    let Some(count) = count else { return Err(bad(open_line, 1, "no `n_points: N` line before `{`".into())) };
    let mut points = Vec::new();
    for (n, line) in lines.by_ref() {
        let l = line.trim();
        if l.is_empty() {
            continue;
        }
        if l == "}" {
            if points.len() != count {
                return Err(bad(n, 1, format!("{} points, but n_points says {count}", points.len())));
            }
            if let Some((m, rest)) = lines.find(|(_, l)| !l.trim().is_empty()) {
                return Err(bad(m, 1, format!("text after the closing `}}`: {:?}", rest.trim())));
            }
            return Ok(points);
        }
        let mut fields = l.split_whitespace();
        let mut coord = || -> Result<f32, EstimateError> {
            let f = fields.next().ok_or_else(|| bad(n, line.len() + 1, "a point needs two numbers, x and y".into()))?;
            f.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .map(|v| v - shift)
                .ok_or_else(|| bad(n, col_of(line, f), format!("{f:?} is not a finite number")))
        };
        let (x, y) = (coord()?, coord()?);
        if let Some(extra) = fields.next() {
            return Err(bad(n, col_of(line, extra), "a point has two numbers, x and y".into()));
        }
        if points.len() == count {
            return Err(bad(n, 1, format!("more points than n_points ({count})")));
        }
        points.push(Vec2::new(x, y));
    }
    Err(bad(text.lines().count().max(1), 1, "no `}` closing the points".into()))
}

/// Image extensions tried beside a PTS file, in order.
const IMAGE_EXTENSIONS: [&str; 6] = ["png", "jpg", "jpeg", "PNG", "JPG", "JPEG"];

/// The face of one PTS file, its image found beside it under the same stem.
pub fn read_pts_face(path: &Path, origin: PtsOrigin) -> Result<AnnotatedFace, EstimateError> {
    let points = parse_pts(&read_text(path)?, path, origin)?;
    if points.len() != POINTS_68 {
        return Err(EstimateError::PointsFile {
            path: path.to_path_buf(),
            reason: format!("{} points: the iBUG 300-W scheme has {POINTS_68}", points.len()),
        });
    }
    let image = IMAGE_EXTENSIONS.iter().map(|e| path.with_extension(e)).find(|p| p.is_file()).ok_or_else(|| {
        EstimateError::PointsFile {
            path: path.to_path_buf(),
            reason: format!("no image beside it (tried {})", IMAGE_EXTENSIONS.join(", ")),
        }
    })?;
    Ok(AnnotatedFace { image, rect: bounding_box(&points), parts: points.into_iter().map(Some).collect() })
}

fn bounding_box(points: &[Vec2]) -> Rect {
    let lo = points.iter().copied().reduce(Vec2::min).unwrap_or(Vec2::ZERO);
    let hi = points.iter().copied().reduce(Vec2::max).unwrap_or(Vec2::ZERO);
    Rect { x0: lo.x, y0: lo.y, x1: hi.x, y1: hi.y }
}

/// The faces of a dlib XML file (images beside it).
pub fn read_dlib_xml(path: &Path) -> Result<Vec<AnnotatedFace>, EstimateError> {
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    parse_dlib_xml(&read_text(path)?, path, &dir)
}

/// An annotation file's text; an error names the file and where its bytes stop being UTF-8.
fn read_text(path: &Path) -> Result<String, EstimateError> {
    String::from_utf8(crate::io::read_file(path)?)
        .map_err(|e| EstimateError::PointsFile { path: path.to_path_buf(), reason: format!("not UTF-8: {e}") })
}

/// The PTS files of a folder (not its subfolders), sorted by name.
pub fn pts_files_in(dir: &Path) -> Result<Vec<PathBuf>, EstimateError> {
    let entries = std::fs::read_dir(dir).map_err(|e| crate::io::IoError::new(dir, "cannot list", e))?;
    let mut files = Vec::new();
    for e in entries {
        let p = e.map_err(|e| crate::io::IoError::new(dir, "cannot list", e))?.path();
        if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("pts")) && p.is_file() {
            files.push(p);
        }
    }
    files.sort();
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pts(body: &str) -> String {
        format!("version: 1\nn_points:  2\n{{\n{body}}}\n")
    }

    #[test]
    fn parses_dlib_xml() {
        let xml = "<images>\n<image file='a.jpg'>\n<box top='10' left='20' width='30' height='40'>\n\
                   <part name='36' x='25' y='20'/>\n<part name='45' x='45' y='20'/>\n<part name='08' x='35' y='48'/>\n\
                   </box>\n</image>\n</images>\n";
        let f = parse_dlib_xml(xml, Path::new("t.xml"), Path::new("d")).unwrap();
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].image, Path::new("d/a.jpg"));
        assert_eq!(f[0].rect, Rect { x0: 20.0, y0: 10.0, x1: 50.0, y1: 50.0 });
        assert_eq!(f[0].parts[8], Some(Vec2::new(35.0, 48.0)));
        let e = parse_dlib_xml("<part name='1' x='1' y='2'/>", Path::new("t.xml"), Path::new(".")).unwrap_err();
        assert!(e.to_string().contains("line 1"));
        let e = parse_dlib_xml(
            "<image file='a'>\n<box top='1' left='1' width='1' height='1'>\n<part name='3' x='nan' y='2'/>",
            Path::new("t.xml"),
            Path::new("."),
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "t.xml: line 3: bad part x");
    }

    #[test]
    fn pts_points_are_one_based_by_default() {
        let text = pts("1 1\n10.5 20.25\n");
        assert_eq!(
            parse_pts(&text, Path::new("a.pts"), PtsOrigin::OneBased).unwrap(),
            [Vec2::ZERO, Vec2::new(9.5, 19.25)]
        );
        assert_eq!(
            parse_pts(&text, Path::new("a.pts"), PtsOrigin::ZeroBased).unwrap(),
            [Vec2::ONE, Vec2::new(10.5, 20.25)]
        );
    }

    #[test]
    fn pts_tolerates_blank_lines_and_crlf() {
        let text = "version: 1\r\nn_points: 2\r\n\r\n{\r\n 3 4 \r\n5 6\r\n}\r\n\r\n";
        assert_eq!(
            parse_pts(text, Path::new("a.pts"), PtsOrigin::ZeroBased).unwrap(),
            [Vec2::new(3.0, 4.0), Vec2::new(5.0, 6.0)]
        );
    }

    #[test]
    fn bad_pts_files_name_line_column_and_rule() {
        let p = Path::new("a.pts");
        let err = |t: &str| parse_pts(t, p, PtsOrigin::OneBased).unwrap_err().to_string();
        assert_eq!(err(&pts("1 2\n3 x\n")), "a.pts: 5:3: \"x\" is not a finite number");
        assert_eq!(err(&pts("1 2\n3\n")), "a.pts: 5:2: a point needs two numbers, x and y");
        assert_eq!(err(&pts("1 2\n3 4 5\n")), "a.pts: 5:5: a point has two numbers, x and y");
        assert_eq!(err(&pts("1 2\n")), "a.pts: 5:1: 1 points, but n_points says 2");
        assert_eq!(err(&pts("1 2\n3 4\n5 6\n")), "a.pts: 6:1: more points than n_points (2)");
        assert_eq!(err(&pts("1 2\n3 inf\n")), "a.pts: 5:3: \"inf\" is not a finite number");
        assert_eq!(
            err("version: 2\nn_points: 1\n{\n1 1\n}\n"),
            "a.pts: 1:10: PTS version \"2\": only version 1 is read"
        );
        assert_eq!(err("version: 1\n{\n1 1\n}\n"), "a.pts: 2:1: no `n_points: N` line before `{`");
        assert_eq!(err("n_points: 1\n{\n1 1\n}\n"), "a.pts: 2:1: no `version: 1` line before `{`");
        assert_eq!(err("version: 1\nn_points: -1\n{\n}\n"), "a.pts: 2:11: n_points \"-1\" is not a count");
        assert_eq!(err("version: 1\nn_points: 1\n{\n1 1\n"), "a.pts: 4:1: no `}` closing the points");
        assert_eq!(err("version: 1\nn_points: 1\n{\n1 1\n}\n1 1\n"), "a.pts: 6:1: text after the closing `}`: \"1 1\"");
        assert_eq!(
            err("version: 1\nwidth: 3\n"),
            "a.pts: 2:1: unknown header \"width\" (PTS version 1 has version and n_points)"
        );
        assert_eq!(err(""), "a.pts: 1:1: no `{` opening the points");
        assert_eq!(err("hello\n"), "a.pts: 1:1: expected `version: 1`, `n_points: N` or `{`, found \"hello\"");
    }

    #[test]
    fn a_pts_face_finds_its_image_and_box() {
        let dir = std::env::temp_dir().join(format!("fba-pts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let body: String = (0..68).map(|k| format!("{} {}\n", 11 + k, 21 + 2 * k)).collect();
        let path = dir.join("face.pts");
        std::fs::write(&path, format!("version: 1\nn_points: 68\n{{\n{body}}}\n")).unwrap();
        let e = read_pts_face(&path, PtsOrigin::OneBased).unwrap_err().to_string();
        assert!(e.contains("no image beside it"), "{e}");
        std::fs::write(dir.join("face.jpg"), b"not decoded here").unwrap();
        let f = read_pts_face(&path, PtsOrigin::OneBased).unwrap();
        assert_eq!(f.image, dir.join("face.jpg"));
        assert_eq!(f.rect, Rect { x0: 10.0, y0: 20.0, x1: 77.0, y1: 154.0 });
        assert_eq!(pts_files_in(&dir).unwrap(), std::slice::from_ref(&path));
        std::fs::write(&path, pts("1 1\n2 2\n")).unwrap();
        let e = read_pts_face(&path, PtsOrigin::OneBased).unwrap_err().to_string();
        assert!(e.ends_with("2 points: the iBUG 300-W scheme has 68"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    proptest! {
        /// Points written as PTS (shortest round-trip decimals, any spacing) parse back bit for
        /// bit, and shifted by one for the 1-based reading.
        #[test]
        fn written_pts_parse_back(points in proptest::collection::vec((-1e6f32..1e6, -1e6f32..1e6), 0..80), gap in 1usize..4) {
            let sep = " ".repeat(gap);
            let body: String = points.iter().map(|(x, y)| format!("{x}{sep}{y}\n")).collect();
            let text = format!("version: 1\nn_points:{sep}{}\n{{\n{body}}}\n", points.len());
            let zero = parse_pts(&text, Path::new("p.pts"), PtsOrigin::ZeroBased).unwrap();
            let want: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            prop_assert_eq!(&zero, &want);
            let one = parse_pts(&text, Path::new("p.pts"), PtsOrigin::OneBased).unwrap();
            let shifted: Vec<Vec2> = want.iter().map(|p| *p - Vec2::ONE).collect();
            prop_assert_eq!(one, shifted);
        }
    }
}

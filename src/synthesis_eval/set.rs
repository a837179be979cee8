//! Expression sets: the cases `fba eval-synthesis` renders, as a small text format
//! (`docs/synthesis-eval.md`) and the built-in set.
//!
//! One case per line:
//!
//! ```text
//! # comment
//! NAME [scale=S] [shift=DX,DY] : FAP=VALUE FAP=VALUE ...
//! ```
//!
//! `FAP` is a number (3..=68) or a name (`open_jaw`), `VALUE` a whole number of FAP units.
//! `scale` (0.3..=1, default 1) is the size of the rendered face relative to the full
//! picture, `shift` (fractions of the picture side, default 0,0) moves it off centre; the
//! shifted face must stay inside the picture. Head poses are the head FAPs 48-50.

use std::path::Path;

use crate::fap::tables;

use super::SynthesisError;

/// Smallest face scale accepted (below it the detector misses the face at 480 px).
pub const MIN_SCALE: f32 = 0.3;

/// One rendered expression with known FAPs.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Case {
    /// Case name (unique in its set).
    pub name: String,
    /// FAPs sent, in file order: (number, value).
    pub faps: Vec<(u8, i32)>,
    /// Face size relative to the picture (1 = the renderer's own framing).
    pub scale: f32,
    /// Offset of the face centre, fractions of the picture side (x right, y down).
    pub shift: [f32; 2],
}

impl Case {
    fn new(name: &str, faps: &[(u8, i32)]) -> Case {
        Case { name: name.into(), faps: faps.to_vec(), scale: 1.0, shift: [0.0, 0.0] }
    }

    fn placed(mut self, scale: f32, shift: [f32; 2]) -> Case {
        self.scale = scale;
        self.shift = shift;
        self
    }

    /// The value sent for FAP `n`.
    pub fn sent(&self, n: u8) -> Option<i32> {
        self.faps.iter().find(|f| f.0 == n).map(|f| f.1)
    }
}

/// The built-in set: every FAP group the estimator measures alone, then combinations, then
/// head poses and face sizes. Values are moderate expressions (about a third to a half of a
/// FAP's usual range) so that the avatar's tables stay in their linear part.
pub fn builtin() -> Vec<Case> {
    let brows = [(31, 200), (32, 200), (33, 200), (34, 200), (35, 200), (36, 200)];
    let smile = [(53, 120), (54, 120), (59, 200), (60, 200)];
    let mut smile_brows = smile.to_vec();
    smile_brows.extend_from_slice(&[(31, 150), (32, 150), (33, 150), (34, 150), (35, 150), (36, 150)]);
    vec![
        Case::new("jaw", &[(3, 400)]),
        Case::new("lower_top_lip", &[(51, 150)]),
        Case::new("raise_bottom_lip", &[(52, -150)]),
        Case::new("stretch", &[(53, 200), (54, 200)]),
        Case::new("squeeze", &[(53, -150), (54, -150)]),
        Case::new("corners_up", &[(59, 200), (60, 200)]),
        Case::new("blink", &[(19, 700), (20, 700), (21, 300), (22, 300)]),
        Case::new("wide_eyes", &[(19, -250), (20, -250)]),
        Case::new("brows_raised", &brows),
        Case::new("brows_inner", &[(31, 250), (32, 250)]),
        Case::new("brows_squeeze", &[(37, 150), (38, 150)]),
        Case::new("look_left", &[(23, 15000), (24, 15000)]),
        Case::new("look_down", &[(25, 12000), (26, 12000)]),
        Case::new("head_pitch", &[(48, 8000)]),
        Case::new("head_yaw", &[(49, 8000)]),
        Case::new("head_roll", &[(50, 8000)]),
        Case::new("smile_brows", &smile_brows),
        Case::new("blink_look_aside", &[(19, 700), (20, 700), (23, -15000), (24, -15000)]),
        Case::new("jaw_small", &[(3, 400)]).placed(0.55, [0.1, -0.05]),
        Case::new("brows_small_rolled", &[(31, 200), (32, 200), (50, 6000)]).placed(0.7, [-0.08, 0.05]),
        Case::new("smile_yawed", &[(53, 120), (54, 120), (59, 200), (60, 200), (49, -6000)]),
        Case::new("neutral_small", &[]).placed(0.6, [0.0, 0.1]),
    ]
}

fn located(file: &str, line: usize, rule: impl Into<String>) -> SynthesisError {
    SynthesisError::Set { file: file.into(), line, rule: rule.into() }
}

fn parse_fap(file: &str, line: usize, text: &str) -> Result<(u8, i32), SynthesisError> {
    let (key, value) =
        text.split_once('=').ok_or_else(|| located(file, line, format!("{text:?}: expected FAP=VALUE")))?;
    let number = match key.parse::<u8>() {
        Ok(n) => n,
        Err(_) => tables::fap_by_name(key)
            .map(|f| f.number)
            .ok_or_else(|| located(file, line, format!("{key:?} is not a FAP number or name")))?,
    };
    if !(3..=68).contains(&number) {
        return Err(located(file, line, format!("FAP {number}: only low-level FAPs 3..=68 can be sent")));
    }
    let value = value
        .parse::<i32>()
        .map_err(|_| located(file, line, format!("{text:?}: the value must be a whole number of FAP units")))?;
    Ok((number, value))
}

fn parse_float(file: &str, line: usize, what: &str, text: &str) -> Result<f32, SynthesisError> {
    text.parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| located(file, line, format!("{what} {text:?} is not a number")))
}

fn parse_line(file: &str, line: usize, text: &str) -> Result<Case, SynthesisError> {
    let (head, faps) =
        text.split_once(':').ok_or_else(|| located(file, line, "expected NAME [scale=S] [shift=DX,DY] : FAP=V ..."))?;
    let mut words = head.split_whitespace();
    let name = words.next().ok_or_else(|| located(file, line, "the case has no name before ':'"))?;
    if name.contains('=') {
        return Err(located(file, line, format!("the case name comes first, got {name:?}")));
    }
    let mut case = Case::new(name, &[]);
    for w in words {
        match w.split_once('=') {
            Some(("scale", v)) => {
                let s = parse_float(file, line, "scale", v)?;
                if !(MIN_SCALE..=1.0).contains(&s) {
                    return Err(located(file, line, format!("scale {s} is outside {MIN_SCALE}..=1")));
                }
                case.scale = s;
            }
            Some(("shift", v)) => {
                let (x, y) =
                    v.split_once(',').ok_or_else(|| located(file, line, format!("shift {v:?}: expected DX,DY")))?;
                case.shift = [parse_float(file, line, "shift", x)?, parse_float(file, line, "shift", y)?];
            }
            _ => return Err(located(file, line, format!("unknown setting {w:?} (scale=S, shift=DX,DY)"))),
        }
    }
    let room = (1.0 - case.scale) / 2.0 + 1e-6;
    if case.shift.iter().any(|s| s.abs() > room) {
        return Err(located(
            file,
            line,
            format!(
                "shift {:?} moves a face of scale {} out of the picture (at most ±{:.3})",
                case.shift, case.scale, room
            ),
        ));
    }
    for w in faps.split_whitespace() {
        let f = parse_fap(file, line, w)?;
        if case.sent(f.0).is_some() {
            return Err(located(file, line, format!("FAP {} is given twice", f.0)));
        }
        case.faps.push(f);
    }
    Ok(case)
}

/// Parse a set; `file` names the source in errors.
pub fn parse(text: &str, file: &str) -> Result<Vec<Case>, SynthesisError> {
    let mut cases: Vec<Case> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let t = raw.split_once('#').map_or(raw, |(a, _)| a).trim();
        if t.is_empty() {
            continue;
        }
        let case = parse_line(file, line, t)?;
        if cases.iter().any(|c| c.name == case.name) {
            return Err(located(file, line, format!("case {:?} is defined twice", case.name)));
        }
        cases.push(case);
    }
    if cases.is_empty() {
        return Err(located(file, 0, "the set has no case"));
    }
    Ok(cases)
}

/// Read and parse a set file.
pub fn read(path: &Path) -> Result<Vec<Case>, SynthesisError> {
    let bytes = crate::io::read_file(path)?;
    let name = path.display().to_string();
    let text = std::str::from_utf8(&bytes).map_err(|e| located(&name, 0, format!("not UTF-8 text: {e}")))?;
    parse(text, &name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_parse_with_names_numbers_and_placement() {
        let set = parse("# test\njaw : open_jaw=400\nsmall scale=0.5 shift=0.1,-0.2 : 31=200 32=-5 # c\n\n", "t.set")
            .unwrap();
        assert_eq!(set.len(), 2);
        assert_eq!(set[0].faps, vec![(3, 400)]);
        assert_eq!((set[0].scale, set[0].shift), (1.0, [0.0, 0.0]));
        assert_eq!(set[1].faps, vec![(31, 200), (32, -5)]);
        assert_eq!((set[1].scale, set[1].shift), (0.5, [0.1, -0.2]));
    }

    #[test]
    fn errors_name_the_file_line_and_rule() {
        for (text, line, rule) in [
            ("a : 3=400\nb 3=400\n", 2, "expected NAME"),
            ("a : 2=400\n", 1, "only low-level"),
            ("a : frown=1\n", 1, "not a FAP number or name"),
            ("a : 3=4.5\n", 1, "whole number"),
            ("a : 3=1 3=2\n", 1, "twice"),
            ("a : 3=1\n\na : 4=1\n", 3, "defined twice"),
            ("a scale=0.2 : 3=1\n", 1, "outside"),
            ("a scale=0.6 shift=0.3,0 : 3=1\n", 1, "out of the picture"),
            ("a zoom=2 : 3=1\n", 1, "unknown setting"),
            ("a shift=1 : 3=1\n", 1, "expected DX,DY"),
            ("# nothing\n", 0, "no case"),
        ] {
            let e = parse(text, "x.set").unwrap_err();
            let s = e.to_string();
            assert!(s.starts_with(&format!("x.set:{line}:")), "{text:?}: {s}");
            assert!(s.contains(rule), "{text:?}: {s}");
        }
    }

    #[test]
    fn the_builtin_set_is_valid_and_covers_every_group() {
        let set = builtin();
        let text: String = set
            .iter()
            .map(|c| {
                let faps: Vec<String> = c.faps.iter().map(|(n, v)| format!("{n}={v}")).collect();
                format!("{} scale={} shift={},{} : {}\n", c.name, c.scale, c.shift[0], c.shift[1], faps.join(" "))
            })
            .collect();
        assert_eq!(parse(&text, "builtin").unwrap(), set, "the built-in set round-trips through the format");
        for n in [3, 19, 23, 25, 31, 33, 35, 37, 48, 49, 50, 51, 52, 53, 59] {
            assert!(set.iter().any(|c| c.sent(n).is_some()), "FAP {n} is driven");
        }
    }
}

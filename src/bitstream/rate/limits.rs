//! Error limits of rate control: the largest allowed difference between an input value and
//! the held decoded value, per parameter, in the parameter's own units (FAPU or 1e-5 rad for
//! FAPs 3..68, levels of blend/intensity for FAPs 1 and 2, BAP units for BAPs).
//!
//! The limits file (`--error-file`) is plain text, one rule per line, `#` starts a comment;
//! later lines override earlier ones:
//!
//! ```text
//! default 100      # every FAP 3..68 and BAP (FAPs 1 and 2 stay exact)
//! group 2 20       # FAP group 2 (jaw, chin, inner lips)
//! fap 48 500       # head_pitch
//! viseme 2         # FAP 1: viseme_blend (selects are always exact)
//! expression 4     # FAP 2: the two intensities
//! bap 4 2000       # l_hip_flexion
//! bapgroup 19 10   # BAP group 19 (HumanoidRoot translations)
//! ```

use crate::bap::tables::{BAPS, NUM_BAPS};
use crate::fap::tables::{FAPS, NUM_FAPS, NUM_FAP_GROUPS};

/// Largest limit accepted (a FAP value range is far smaller).
pub const MAX_LIMIT: i64 = 1 << 30;

/// Per-parameter error limits.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ErrorLimits {
    /// Index FAP - 1. For FAPs 1 and 2 the limit of the blend / intensity fields (the selects
    /// are always exact).
    pub fap: [i32; NUM_FAPS],
    /// Index BAP - 1.
    pub bap: Vec<i32>,
}

/// A bad limits file: which file, which line, what rule is broken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{source_name}:{line}: {message}")]
pub struct LimitsError {
    /// File name (or `<string>`).
    pub source_name: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl ErrorLimits {
    /// The same limit `e` for every FAP 3..68 and every BAP. FAPs 1 and 2 stay exact (limit
    /// 0): their blend and intensity are levels 0..63, not FAP units, so a limit in FAP units
    /// would let them drift anywhere; the `viseme` / `expression` rules set them.
    pub fn uniform(e: i32) -> Self {
        let mut fap = [e; NUM_FAPS];
        fap[0] = 0;
        fap[1] = 0;
        ErrorLimits { fap, bap: vec![e; NUM_BAPS] }
    }

    /// The limit of FAP `fap` (1-based); 0 outside 1..=68.
    pub fn fap_limit(&self, fap: u8) -> i32 {
        usize::from(fap).checked_sub(1).and_then(|i| self.fap.get(i)).copied().unwrap_or(0)
    }

    /// The smallest limit of any FAP or BAP.
    pub fn min(&self) -> i32 {
        self.fap.iter().chain(&self.bap).copied().min().unwrap_or(0)
    }

    /// Parse a limits file on top of a default limit `default`.
    pub fn parse(text: &str, source_name: &str, default: i32) -> Result<Self, LimitsError> {
        let mut out = ErrorLimits::uniform(default);
        for (n, raw) in text.lines().enumerate() {
            let err = |message: String| LimitsError { source_name: source_name.to_string(), line: n + 1, message };
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let words: Vec<&str> = line.split_whitespace().collect();
            let number = |w: &str, what: &str| -> Result<i64, LimitsError> {
                w.parse::<i64>().map_err(|_| err(format!("{what} '{w}' is not an integer")))
            };
            let limit = |w: &str| -> Result<i32, LimitsError> {
                let v = number(w, "limit")?;
                if !(0..=MAX_LIMIT).contains(&v) {
                    return Err(err(format!("limit {v} is not in 0..={MAX_LIMIT}")));
                }
                Ok(v as i32)
            };
            let in_range = |v: i64, max: usize, what: &str| -> Result<usize, LimitsError> {
                if v < 1 || v > max as i64 {
                    return Err(err(format!("{what} {v} is not in 1..={max}")));
                }
                Ok(v as usize)
            };
            match words.as_slice() {
                ["default", e] => {
                    let e = limit(e)?;
                    out = ErrorLimits::uniform(e);
                }
                ["fap", n, e] => {
                    let i = in_range(number(n, "FAP number")?, NUM_FAPS, "FAP")?;
                    let e = limit(e)?;
                    if let Some(slot) = out.fap.get_mut(i - 1) {
                        *slot = e;
                    }
                }
                ["group", g, e] => {
                    let g = in_range(number(g, "group number")?, NUM_FAP_GROUPS, "FAP group")?;
                    let e = limit(e)?;
                    for (slot, info) in out.fap.iter_mut().zip(FAPS.iter()) {
                        if usize::from(info.group) == g {
                            *slot = e;
                        }
                    }
                }
                ["viseme", e] => out.fap[0] = limit(e)?,
                ["expression", e] => out.fap[1] = limit(e)?,
                ["bap", n, e] => {
                    let i = in_range(number(n, "BAP number")?, NUM_BAPS, "BAP")?;
                    let e = limit(e)?;
                    if let Some(slot) = out.bap.get_mut(i - 1) {
                        *slot = e;
                    }
                }
                ["bapgroup", g, e] => {
                    let g = number(g, "group number")?;
                    let g = in_range(g, crate::bap::tables::NUM_BAP_GROUPS, "BAP group")?;
                    let e = limit(e)?;
                    for (slot, info) in out.bap.iter_mut().zip(BAPS.iter()) {
                        if usize::from(info.group) == g {
                            *slot = e;
                        }
                    }
                }
                _ => {
                    return Err(err(format!(
                        "'{line}' is not a rule (default E | fap N E | group G E | viseme E | expression E | \
                         bap N E | bapgroup G E)"
                    )))
                }
            }
        }
        Ok(out)
    }

    /// Read a limits file (the path goes into errors).
    pub fn read(path: &std::path::Path, default: i32) -> Result<Self, LimitsError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| LimitsError {
            source_name: name.clone(),
            line: 0,
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, &name, default)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_apply_in_order() {
        let text = "# a comment\ndefault 50\ngroup 2 20 # jaw\nfap 3 7\nviseme 1\nbap 4 900\nbapgroup 19 3\n";
        let l = ErrorLimits::parse(text, "t.lim", 10).unwrap();
        assert_eq!(l.fap_limit(3), 7);
        assert_eq!(l.fap_limit(4), 20); // group 2
        assert_eq!(l.fap_limit(48), 50);
        assert_eq!(l.fap_limit(1), 1);
        assert_eq!(l.fap_limit(2), 0); // `default` leaves FAPs 1 and 2 exact
        assert_eq!(ErrorLimits::uniform(9).fap_limit(2), 0);
        assert_eq!(l.bap[3], 900);
        assert_eq!(l.bap[180], 3); // BAP 181 is in group 19
        assert_eq!(l.bap[0], 50);
        assert_eq!(l.min(), 0); // FAP 2
    }

    #[test]
    fn bad_lines_name_file_and_line() {
        let e = ErrorLimits::parse("default 5\nfap 69 3\n", "x.lim", 0).unwrap_err();
        assert_eq!((e.source_name.as_str(), e.line), ("x.lim", 2));
        assert!(e.message.contains("FAP 69 is not in 1..=68"), "{e}");
        let e = ErrorLimits::parse("fap 3 -1", "x.lim", 0).unwrap_err();
        assert!(e.message.contains("limit -1"), "{e}");
        let e = ErrorLimits::parse("jaw 3", "x.lim", 0).unwrap_err();
        assert!(e.to_string().starts_with("x.lim:1: 'jaw 3' is not a rule"), "{e}");
        let e = ErrorLimits::parse("group two 3", "x.lim", 0).unwrap_err();
        assert!(e.message.contains("'two' is not an integer"), "{e}");
    }
}

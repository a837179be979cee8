//! The closed-loop report: per case and FAP, sent / estimated / gain; spurious FAPs beyond the
//! dead band; a summary and a per-group table.

use std::fmt::Write as _;

use crate::fap::tables::{self, FapUnit};
use crate::fap::FapFrame;

use super::set::Case;

/// Gains counted as recovered: estimated / sent within this range (issue 18).
pub const GAIN_RANGE: (f64, f64) = (0.7, 1.4);
/// Dead band for spurious FAPs in FAP units (MNS, MW, ENS, ES, IRISD).
pub const DEAD_BAND: i32 = 120;
/// Dead band for spurious angle FAPs (AU: eyeballs 23-26, head 48-50).
pub const ANGLE_DEAD_BAND: i32 = 3000;

/// The dead band of FAP `n`.
pub fn dead_band(n: u8) -> i32 {
    match tables::fap(n).map(|f| f.unit) {
        Some(FapUnit::Au) => ANGLE_DEAD_BAND,
        _ => DEAD_BAND,
    }
}

/// The reporting group of a FAP (the list).
pub fn group_name(n: u8) -> &'static str {
    match n {
        3 | 14..=18 => "jaw",
        4 | 5 | 8..=11 => "inner lips",
        51 | 52 | 55..=58 => "outer lips",
        6 | 7 | 53 | 54 => "lip stretch/squeeze",
        12 | 13 | 59 | 60 => "lip corner raise",
        19..=22 => "eyelids",
        23..=26 => "gaze",
        31..=36 => "brows raise",
        37 | 38 => "brows squeeze",
        39..=42 => "cheeks",
        48..=50 => "head",
        61..=64 => "nose",
        _ => "other",
    }
}

/// One sent FAP of one case.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Driven {
    /// FAP number.
    pub fap: u8,
    /// FAP name.
    pub name: &'static str,
    /// Value sent.
    pub sent: i32,
    /// Value estimated (None: not estimated or the case failed).
    pub estimated: Option<i32>,
    /// estimated / sent.
    pub gain: Option<f64>,
    /// Whether the gain is within [`GAIN_RANGE`].
    pub within: bool,
}

/// A FAP estimated but not sent, beyond its dead band.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Spurious {
    /// FAP number.
    pub fap: u8,
    /// FAP name.
    pub name: &'static str,
    /// Value estimated.
    pub estimated: i32,
    /// The dead band it exceeds.
    pub band: i32,
}

/// One case's result.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CaseReport {
    /// The case.
    pub case: Case,
    /// Why it produced no FAPs, if it did not.
    pub error: Option<String>,
    /// Sent FAPs.
    pub driven: Vec<Driven>,
    /// Spurious FAPs.
    pub spurious: Vec<Spurious>,
}

/// Compare an estimate with what the case sent.
pub fn compare_case(case: &Case, estimate: Result<&FapFrame, String>) -> CaseReport {
    let (frame, error) = match estimate {
        Ok(f) => (Some(f), None),
        Err(e) => (None, Some(e)),
    };
    let driven = case
        .faps
        .iter()
        .map(|&(n, sent)| {
            let estimated = frame.and_then(|f| f.get(n));
            let gain = estimated.filter(|_| sent != 0).map(|e| f64::from(e) / f64::from(sent));
            let within = gain.is_some_and(|g| (GAIN_RANGE.0..=GAIN_RANGE.1).contains(&g));
            Driven { fap: n, name: tables::fap(n).map_or("?", |f| f.name), sent, estimated, gain, within }
        })
        .collect();
    let spurious = frame
        .map(|f| {
            f.masked()
                .filter(|&n| case.sent(n).is_none())
                .filter_map(|n| Some((n, f.get(n)?)))
                .filter(|&(n, v)| v.abs() > dead_band(n))
                .map(|(n, v)| Spurious {
                    fap: n,
                    name: tables::fap(n).map_or("?", |f| f.name),
                    estimated: v,
                    band: dead_band(n),
                })
                .collect()
        })
        .unwrap_or_default();
    CaseReport { case: case.clone(), error, driven, spurious }
}

/// Per-group counts.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GroupRow {
    /// Group name ([`group_name`]).
    pub group: &'static str,
    /// Driven (case, FAP) pairs.
    pub driven: usize,
    /// Of which within [`GAIN_RANGE`].
    pub within: usize,
    /// Median gain of the group's driven pairs that were estimated.
    pub median_gain: Option<f64>,
    /// Spurious FAPs of the group over all cases.
    pub spurious: usize,
}

/// The whole evaluation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    /// Avatar file.
    pub avatar: String,
    /// Picture side in pixels.
    pub side: u32,
    /// Cases.
    pub cases: Vec<CaseReport>,
}

/// The summary line's figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Summary {
    /// Driven (case, FAP) pairs.
    pub driven: usize,
    /// Of which within [`GAIN_RANGE`].
    pub within: usize,
    /// Spurious FAPs over all cases.
    pub spurious: usize,
    /// Cases that produced no FAPs.
    pub failed_cases: usize,
}

impl Report {
    /// Totals.
    pub fn summary(&self) -> Summary {
        let driven = self.cases.iter().map(|c| c.driven.len()).sum();
        let within = self.cases.iter().flat_map(|c| &c.driven).filter(|d| d.within).count();
        let spurious = self.cases.iter().map(|c| c.spurious.len()).sum();
        let failed_cases = self.cases.iter().filter(|c| c.error.is_some()).count();
        Summary { driven, within, spurious, failed_cases }
    }

    /// Per-group table, in the order groups first appear.
    pub fn groups(&self) -> Vec<GroupRow> {
        let mut rows: Vec<(GroupRow, Vec<f64>)> = Vec::new();
        fn row<'a>(rows: &'a mut Vec<(GroupRow, Vec<f64>)>, g: &'static str) -> Option<&'a mut (GroupRow, Vec<f64>)> {
            let i = match rows.iter().position(|r| r.0.group == g) {
                Some(i) => i,
                None => {
                    rows.push((
                        GroupRow { group: g, driven: 0, within: 0, median_gain: None, spurious: 0 },
                        Vec::new(),
                    ));
                    rows.len() - 1
                }
            };
            rows.get_mut(i)
        }
        for c in &self.cases {
            for d in &c.driven {
                if let Some((r, gains)) = row(&mut rows, group_name(d.fap)) {
                    r.driven += 1;
                    r.within += usize::from(d.within);
                    gains.extend(d.gain);
                }
            }
            for s in &c.spurious {
                if let Some((r, _)) = row(&mut rows, group_name(s.fap)) {
                    r.spurious += 1;
                }
            }
        }
        rows.into_iter()
            .map(|(mut r, mut g)| {
                g.sort_by(f64::total_cmp);
                r.median_gain = g.get(g.len() / 2).copied();
                r
            })
            .collect()
    }

    /// The text the command prints.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}: {} cases, {}x{} px", self.avatar, self.cases.len(), self.side, self.side);
        for c in &self.cases {
            let place = if c.case.scale < 1.0 || c.case.shift != [0.0, 0.0] {
                format!(" (scale {}, shift {},{})", c.case.scale, c.case.shift[0], c.case.shift[1])
            } else {
                String::new()
            };
            let _ = writeln!(s, "case {}{place}", c.case.name);
            if let Some(e) = &c.error {
                let _ = writeln!(s, "  failed: {e}");
            }
            for d in &c.driven {
                let est = d.estimated.map_or("-".into(), |v| v.to_string());
                let gain = d.gain.map_or("-".into(), |g| format!("{g:.2}"));
                let mark = if d.within { "" } else { "  <- outside 0.7-1.4" };
                let _ = writeln!(
                    s,
                    "  {:>2} {:<22} sent {:>6} estimated {:>6} gain {:>5}{mark}",
                    d.fap, d.name, d.sent, est, gain
                );
            }
            for p in &c.spurious {
                let _ = writeln!(s, "  spurious {:>2} {:<22} {:>6} (dead band {})", p.fap, p.name, p.estimated, p.band);
            }
        }
        let _ = writeln!(s, "group                 driven within median-gain spurious");
        for g in self.groups() {
            let m = g.median_gain.map_or("-".into(), |v| format!("{v:.2}"));
            let _ = writeln!(s, "{:<21} {:>6} {:>6} {:>11} {:>8}", g.group, g.driven, g.within, m, g.spurious);
        }
        let t = self.summary();
        let pct = if t.driven > 0 { 100.0 * t.within as f64 / t.driven as f64 } else { 0.0 };
        let _ = writeln!(
            s,
            "summary: {} of {} driven FAPs within gain {}-{} ({pct:.0} %), {} spurious FAPs beyond the dead band ({DEAD_BAND} units, {ANGLE_DEAD_BAND} AU), {} failed cases",
            t.within, t.driven, GAIN_RANGE.0, GAIN_RANGE.1, t.spurious, t.failed_cases
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_dead_bands_and_groups() {
        let case = Case { name: "c".into(), faps: vec![(3, 400), (31, 200), (19, 500)], scale: 1.0, shift: [0.0; 2] };
        let mut f = FapFrame::new(0);
        f.set(3, 300); // 0.75: within
        f.set(31, 40); // 0.2: outside; 19 not estimated
        f.set(32, 121); // spurious
        f.set(33, -120); // inside the band
        f.set(23, 2999); // inside the angle band
        f.set(24, -3001); // spurious
        let r = compare_case(&case, Ok(&f));
        let gains: Vec<_> = r.driven.iter().map(|d| (d.gain, d.within)).collect();
        assert_eq!(gains, vec![(Some(0.75), true), (Some(0.2), false), (None, false)]);
        assert_eq!(r.spurious.iter().map(|s| s.fap).collect::<Vec<_>>(), vec![24, 32]);
        let failed = compare_case(&case, Err("no face".into()));
        assert_eq!(failed.driven.iter().filter(|d| d.estimated.is_some()).count(), 0);
        let report = Report { avatar: "a".into(), side: 10, cases: vec![r, failed] };
        assert_eq!(report.summary(), Summary { driven: 6, within: 1, spurious: 2, failed_cases: 1 });
        let g = report.groups();
        let jaw = g.iter().find(|r| r.group == "jaw").unwrap();
        assert_eq!((jaw.driven, jaw.within, jaw.median_gain), (2, 1, Some(0.75)));
        assert_eq!(g.iter().find(|r| r.group == "gaze").unwrap().spurious, 1);
        assert!(report.text().contains("summary: 1 of 6 driven FAPs within gain 0.7-1.4 (17 %), 2 spurious"));
    }
}

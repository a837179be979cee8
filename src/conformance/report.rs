//! Verdicts, the run report and its three forms: text (terminal), JSON and JUnit XML.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::command::Exit;
use super::diff::Difference;

/// What happened to one stream (or encoder input).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Verdict {
    /// Everything agrees.
    Pass,
    /// The output differs from the expected one.
    Differs {
        /// The first difference.
        difference: Difference,
    },
    /// An encoder's decoded value is farther from its input than the stream's quantiser allows.
    OutOfBound {
        /// The first such value (expected = input, got = decoded).
        difference: Difference,
        /// The bound at that frame and parameter (half the quantiser step).
        bound: i64,
    },
    /// The stream breaks a rule of the syntax (strict decoder).
    Violation {
        /// Bit offset.
        bit: u64,
        /// The rule broken.
        rule: String,
    },
    /// The command crashed, exited non-zero, timed out or could not start.
    Command {
        /// How it ended.
        exit: Exit,
        /// The tail of its stderr.
        stderr_tail: String,
    },
    /// The command succeeded but did not write an output.
    MissingOutput {
        /// The file expected.
        path: String,
    },
    /// The output does not parse.
    Unreadable {
        /// The file.
        path: String,
        /// Why.
        error: String,
    },
}

impl Verdict {
    /// Short status name ("pass", "differs", "crash", "exit", "timeout", ...).
    pub fn status(&self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Differs { .. } => "differs",
            Verdict::OutOfBound { .. } => "out_of_bound",
            Verdict::Violation { .. } => "violation",
            Verdict::Command { exit: Exit::Timeout { .. }, .. } => "timeout",
            Verdict::Command { exit: Exit::Signal { .. }, .. } => "crash",
            Verdict::Command { exit: Exit::SpawnFailed { .. }, .. } => "not_started",
            Verdict::Command { .. } => "exit",
            Verdict::MissingOutput { .. } => "missing_output",
            Verdict::Unreadable { .. } => "unreadable",
        }
    }

    /// One line for people.
    pub fn describe(&self) -> String {
        match self {
            Verdict::Pass => "pass".into(),
            Verdict::Differs { difference } => format!("differs: {difference}"),
            Verdict::OutOfBound { difference, bound } => {
                format!("error beyond the quantiser bound {bound}: {difference}")
            }
            Verdict::Violation { bit, rule } => format!("syntax violation at bit {bit}: {rule}"),
            Verdict::Command { exit, .. } => match exit {
                Exit::Success => "command succeeded".into(),
                Exit::Status { code } => format!("command exited with status {code}"),
                Exit::Signal { status } => format!("command crashed: {status}"),
                Exit::Timeout { seconds } => format!("command timed out after {seconds} s (killed)"),
                Exit::SpawnFailed { error } => format!("command could not start: {error}"),
            },
            Verdict::MissingOutput { path } => format!("command wrote no output {path}"),
            Verdict::Unreadable { path, error } => format!("output {path} does not parse: {error}"),
        }
    }
}

/// Encoder measurements.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EncoderMetrics {
    /// Stream size.
    pub bytes: u64,
    /// Frames of the input.
    pub frames: usize,
    /// Bitrate over the input's duration (frames / frame rate), kbit/s.
    pub kbit_per_s: f64,
    /// Largest |decoded - input| over low-level FAPs and BAPs (FAPU, BAP units).
    pub max_error: i64,
    /// Where (frame index, "FAP n" / "BAP n"), when non-zero.
    pub max_error_at: Option<(usize, String)>,
}

/// One stream's result.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StreamResult {
    /// Stream or input name.
    pub name: String,
    /// Passed.
    pub pass: bool,
    /// Status name ([`Verdict::status`]).
    pub status: &'static str,
    /// Frame index of the first difference, when there is one.
    pub frame: Option<usize>,
    /// FAP or BAP number of the first difference, when there is one.
    pub parameter: Option<u16>,
    /// The verdict in full.
    pub verdict: Verdict,
    /// Features the stream exercises.
    pub features: Vec<String>,
    /// Wall time of the command, seconds.
    pub seconds: f64,
    /// The command run.
    pub argv: Vec<String>,
    /// Encoder measurements (encoder runs whose stream decoded).
    pub metrics: Option<EncoderMetrics>,
}

impl StreamResult {
    /// Assemble a result.
    pub fn new(name: &str, verdict: Verdict, features: Vec<String>, seconds: f64, argv: Vec<String>) -> StreamResult {
        let d = match &verdict {
            Verdict::Differs { difference } | Verdict::OutOfBound { difference, .. } => Some(difference),
            _ => None,
        };
        StreamResult {
            name: name.to_string(),
            pass: verdict == Verdict::Pass,
            status: verdict.status(),
            frame: d.map(|d| d.frame),
            parameter: d.and_then(|d| d.parameter),
            verdict,
            features,
            seconds,
            argv,
            metrics: None,
        }
    }
}

/// Per feature: streams exercising it, and how many of them fail.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Coverage {
    /// Feature name.
    pub feature: String,
    /// Streams with it.
    pub streams: usize,
    /// Failing streams with it.
    pub failing: usize,
}

/// A whole run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    /// "decoder" or "encoder".
    pub kind: &'static str,
    /// The suite folder.
    pub suite: String,
    /// The command template.
    pub command: String,
    /// Per stream, in suite order.
    pub results: Vec<StreamResult>,
}

impl Report {
    /// Whether every stream passed.
    pub fn all_pass(&self) -> bool {
        self.results.iter().all(|r| r.pass)
    }

    /// Count per status.
    pub fn counts(&self) -> BTreeMap<&'static str, usize> {
        let mut m = BTreeMap::new();
        for r in &self.results {
            *m.entry(r.status).or_insert(0) += 1;
        }
        m
    }

    /// The feature table, failing features first.
    pub fn coverage(&self) -> Vec<Coverage> {
        let mut m: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
        for r in &self.results {
            for f in &r.features {
                let e = m.entry(f).or_insert((0, 0));
                e.0 += 1;
                if !r.pass {
                    e.1 += 1;
                }
            }
        }
        let mut v: Vec<Coverage> = m
            .into_iter()
            .map(|(f, (streams, failing))| Coverage { feature: f.to_string(), streams, failing })
            .collect();
        v.sort_by(|a, b| {
            let ra = a.failing as f64 / a.streams.max(1) as f64;
            let rb = b.failing as f64 / b.streams.max(1) as f64;
            rb.total_cmp(&ra).then(b.failing.cmp(&a.failing)).then(a.feature.cmp(&b.feature))
        });
        v
    }

    /// The report as JSON: `{ kind, suite, command, pass, counts, coverage, results }`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "kind": self.kind,
            "suite": self.suite,
            "command": self.command,
            "pass": self.all_pass(),
            "counts": self.counts(),
            "coverage": self.coverage(),
            "results": self.results,
        })
    }

    /// The report for a terminal.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let width = self.results.iter().map(|r| r.name.len()).max().unwrap_or(4).max(4);
        for r in &self.results {
            let mut line = format!("{:<width$}  {:<14}", r.name, r.status.to_uppercase());
            if r.verdict != Verdict::Pass {
                line.push_str("  ");
                line.push_str(&r.verdict.describe());
            }
            if let Some(m) = &r.metrics {
                let _ = write!(line, "  [{} bytes, {:.2} kbit/s, max error {}]", m.bytes, m.kbit_per_s, m.max_error);
            }
            s.push_str(line.trim_end());
            s.push('\n');
            if let Verdict::Command { stderr_tail, .. } = &r.verdict {
                for line in stderr_tail.lines().rev().take(5).collect::<Vec<_>>().into_iter().rev() {
                    let _ = writeln!(s, "{:width$}    | {line}", "");
                }
            }
        }
        let passed = self.results.iter().filter(|r| r.pass).count();
        let counts: Vec<String> = self.counts().iter().map(|(k, v)| format!("{k} {v}")).collect();
        let _ = writeln!(s, "\n{passed}/{} passed ({})", self.results.len(), counts.join(", "));
        let failing: Vec<Coverage> = self.coverage().into_iter().filter(|c| c.failing > 0).collect();
        if !failing.is_empty() {
            let _ = writeln!(s, "\nfeatures of the failing streams (failing / streams with the feature):");
            for c in failing {
                let _ = writeln!(s, "  {:<24} {:>3} / {:<3}", c.feature, c.failing, c.streams);
            }
        }
        s
    }

    /// JUnit XML: one test suite, one test case per stream, a `<failure>` for each that fails.
    pub fn to_junit(&self) -> String {
        let failures = self.results.iter().filter(|r| !r.pass).count();
        let total: f64 = self.results.iter().map(|r| r.seconds).sum();
        let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let name = format!("fba conformance {}", self.kind);
        let _ = writeln!(
            s,
            "<testsuites name=\"{}\" tests=\"{}\" failures=\"{failures}\" time=\"{total:.3}\">",
            xml_escape(&name),
            self.results.len()
        );
        let _ = writeln!(
            s,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failures}\" errors=\"0\" time=\"{total:.3}\">",
            xml_escape(&self.suite),
            self.results.len()
        );
        for r in &self.results {
            let _ = write!(
                s,
                "    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3}\"",
                xml_escape(&name),
                xml_escape(&r.name),
                r.seconds
            );
            if r.pass {
                s.push_str("/>\n");
                continue;
            }
            s.push_str(">\n");
            let _ =
                write!(s, "      <failure type=\"{}\" message=\"{}\">", r.status, xml_escape(&r.verdict.describe()));
            let mut body = format!("features: {}\ncommand: {}\n", r.features.join(" "), r.argv.join(" "));
            if let Verdict::Command { stderr_tail, .. } = &r.verdict {
                body.push_str("stderr (tail):\n");
                body.push_str(stderr_tail);
            }
            s.push_str(&xml_escape(&body));
            s.push_str("</failure>\n    </testcase>\n");
        }
        s.push_str("  </testsuite>\n</testsuites>\n");
        s
    }
}

/// Escape text for XML attributes and content; characters XML 1.0 forbids become U+FFFD.
pub fn xml_escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            '\t' | '\n' | '\r' => s.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => s.push('\u{FFFD}'),
            c => s.push(c),
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> Report {
        let d = Difference {
            part: "FAP",
            frame: 3,
            frame_number: Some(3),
            parameter: Some(48),
            field: "value".into(),
            expected: 10,
            got: 11,
            bit_offset: Some(777),
        };
        let feats = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        Report {
            kind: "decoder",
            suite: "s<1>".into(),
            command: "dec {in} {out}".into(),
            results: vec![
                StreamResult::new("a", Verdict::Pass, feats(&["face", "p_frames"]), 0.5, vec![]),
                StreamResult::new(
                    "b&",
                    Verdict::Differs { difference: d },
                    feats(&["face", "skipped_frames"]),
                    0.25,
                    vec![],
                ),
                StreamResult::new(
                    "c",
                    Verdict::Command { exit: Exit::Status { code: 3 }, stderr_tail: "bad \u{1}<x>\n".into() },
                    feats(&["body"]),
                    0.1,
                    vec!["dec".into()],
                ),
            ],
        }
    }

    #[test]
    fn counts_coverage_and_json() {
        let r = report();
        assert!(!r.all_pass());
        assert_eq!(r.counts().get("pass"), Some(&1));
        assert_eq!(r.counts().get("exit"), Some(&1));
        let c = r.coverage();
        assert_eq!(c[0].feature, "body");
        let face = c.iter().find(|c| c.feature == "face").unwrap();
        assert_eq!((face.streams, face.failing), (2, 1));
        let j = r.to_json();
        assert_eq!(j["results"][1]["name"], "b&");
        assert_eq!(j["results"][1]["pass"], false);
        assert_eq!(j["results"][1]["frame"], 3);
        assert_eq!(j["results"][1]["parameter"], 48);
        assert_eq!(j["results"][1]["verdict"]["difference"]["bit_offset"], 777);
        assert_eq!(j["results"][0]["pass"], true);
        let t = r.to_text();
        assert!(t.contains("1/3 passed"), "{t}");
        assert!(t.contains("frame 3 (number 3) at bit 777: FAP 48 value: expected 10, got 11"), "{t}");
        assert!(t.contains("skipped_frames"), "{t}");
    }

    #[test]
    fn junit_has_one_case_per_stream_and_escapes() {
        let x = report().to_junit();
        assert_eq!(x.matches("<testcase ").count(), 3);
        assert_eq!(x.matches("<failure ").count(), 2);
        assert!(x.contains("name=\"b&amp;\""), "{x}");
        assert!(x.contains("bad \u{FFFD}&lt;x&gt;"), "{x}");
        assert!(x.contains("suite name=\"s&lt;1&gt;\"") || x.contains("testsuite name=\"s&lt;1&gt;\""), "{x}");
        assert_eq!(xml_escape("a\"'&<>"), "a&quot;&apos;&amp;&lt;&gt;");
    }
}

//! The user's command: a template split into words without a shell, placeholders filled in per
//! stream, run as a child process with a timeout.
//!
//! Template syntax:
//! - words are separated by blanks; `'...'` and `"..."` quote (no escapes inside single quotes,
//!   `\"` and `\\` inside double quotes, `\` before any character outside quotes);
//! - `{in}`, `{out}`, `{fap}`, `{bap}`, `{name}`, `{dir}` are replaced inside any word (also
//!   inside quotes);
//! - an optional group: the words between a bare `[` and a bare `]` are kept only when every
//!   placeholder they use has a value (`fba encode [ {fap} ] [ --bap {bap} ] -o {out}`). A
//!   quoted `'['` is a literal bracket.
//!
//! There is no shell unless the template runs one (`sh -c '...'`). The child gets its own
//! process group; on timeout the whole group is killed, so a command that forks a sleeper
//! cannot hang the kit. stdout and stderr go to files in the working folder (no pipe can fill
//! and block the child), and the kit reads the tail of stderr.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Placeholders a template may use.
pub const PLACEHOLDERS: [&str; 6] = ["in", "out", "fap", "bap", "name", "dir"];

/// Largest number of stderr bytes kept for the report.
pub const STDERR_TAIL: usize = 2000;

/// One word of a parsed template.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Word {
    /// A word with `{placeholder}` pieces.
    Plain(String),
    /// Optional group start / end.
    Open,
    /// Optional group end.
    Close,
}

/// A parsed command template.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Template {
    words: Vec<Word>,
    /// The template as given.
    pub text: String,
}

/// A template that cannot be used.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TemplateError {
    /// Quote not closed.
    #[error("command template: unterminated {0} quote")]
    Unterminated(char),
    /// Nothing to run.
    #[error("command template is empty")]
    Empty,
    /// `{x}` with an unknown name.
    #[error("command template: unknown placeholder {{{0}}} (known: {{in}} {{out}} {{fap}} {{bap}} {{name}} {{dir}})")]
    Unknown(String),
    /// `[` / `]` not balanced or nested.
    #[error("command template: unbalanced or nested [ ] optional group")]
    Brackets,
    /// The program itself is optional or a placeholder without value.
    #[error("command template: the program name is missing after filling in the placeholders")]
    NoProgram,
}

impl Template {
    /// Parse a template.
    pub fn parse(text: &str) -> Result<Template, TemplateError> {
        let mut words = Vec::new();
        let mut cur = String::new();
        let mut in_word = false;
        let mut quoted = false;
        let mut chars = text.chars();
        let mut depth = 0usize;
        let mut finish = |cur: &mut String, quoted: bool, words: &mut Vec<Word>| -> Result<(), TemplateError> {
            let w = std::mem::take(cur);
            match (w.as_str(), quoted) {
                ("[", false) => {
                    if depth > 0 {
                        return Err(TemplateError::Brackets);
                    }
                    depth += 1;
                    words.push(Word::Open);
                }
                ("]", false) => {
                    if depth == 0 {
                        return Err(TemplateError::Brackets);
                    }
                    depth -= 1;
                    words.push(Word::Close);
                }
                _ => {
                    check_placeholders(&w)?;
                    words.push(Word::Plain(w));
                }
            }
            Ok(())
        };
        while let Some(c) = chars.next() {
            match c {
                '\'' => {
                    in_word = true;
                    quoted = true;
                    loop {
                        match chars.next() {
                            Some('\'') => break,
                            Some(x) => cur.push(x),
                            None => return Err(TemplateError::Unterminated('\'')),
                        }
                    }
                }
                '"' => {
                    in_word = true;
                    quoted = true;
                    loop {
                        match chars.next() {
                            Some('"') => break,
                            Some('\\') => match chars.next() {
                                Some(x @ ('"' | '\\')) => cur.push(x),
                                Some(x) => {
                                    cur.push('\\');
                                    cur.push(x);
                                }
                                None => return Err(TemplateError::Unterminated('"')),
                            },
                            Some(x) => cur.push(x),
                            None => return Err(TemplateError::Unterminated('"')),
                        }
                    }
                }
                '\\' => {
                    in_word = true;
                    quoted = true;
                    if let Some(x) = chars.next() {
                        cur.push(x);
                    }
                }
                c if c.is_whitespace() => {
                    if in_word {
                        finish(&mut cur, quoted, &mut words)?;
                    }
                    in_word = false;
                    quoted = false;
                }
                c => {
                    in_word = true;
                    cur.push(c);
                }
            }
        }
        if in_word {
            finish(&mut cur, quoted, &mut words)?;
        }
        if depth != 0 {
            return Err(TemplateError::Brackets);
        }
        if !words.iter().any(|w| matches!(w, Word::Plain(_))) {
            return Err(TemplateError::Empty);
        }
        Ok(Template { words, text: text.to_string() })
    }

    /// The argument vector with the placeholders filled in (`values` maps a name to its
    /// value; a missing name has no value). Words of an optional group that uses a missing
    /// value are dropped; outside a group a missing value becomes an empty argument.
    pub fn expand(&self, values: &BTreeMap<&str, String>) -> Result<Vec<String>, TemplateError> {
        let mut out = Vec::new();
        let mut group: Option<(Vec<String>, bool)> = None;
        for w in &self.words {
            match w {
                Word::Open => group = Some((Vec::new(), true)),
                Word::Close => {
                    if let Some((words, ok)) = group.take() {
                        if ok {
                            out.extend(words);
                        }
                    }
                }
                Word::Plain(text) => {
                    let (s, complete) = fill(text, values);
                    match group.as_mut() {
                        Some((words, ok)) => {
                            words.push(s);
                            *ok &= complete;
                        }
                        None => out.push(s),
                    }
                }
            }
        }
        if out.first().is_none_or(|p| p.is_empty()) {
            return Err(TemplateError::NoProgram);
        }
        Ok(out)
    }
}

/// Names of the `{...}` pieces of a word.
fn placeholders(word: &str) -> Vec<&str> {
    let mut names = Vec::new();
    let mut rest = word;
    while let Some(start) = rest.find('{') {
        let after = rest.get(start + 1..).unwrap_or("");
        match after.find('}') {
            Some(end) => {
                names.push(after.get(..end).unwrap_or(""));
                rest = after.get(end + 1..).unwrap_or("");
            }
            None => break,
        }
    }
    names
}

fn check_placeholders(word: &str) -> Result<(), TemplateError> {
    match placeholders(word).into_iter().find(|n| !PLACEHOLDERS.contains(n)) {
        Some(bad) => Err(TemplateError::Unknown(bad.to_string())),
        None => Ok(()),
    }
}

/// Fill the placeholders of one word; `false` when one had no value.
fn fill(word: &str, values: &BTreeMap<&str, String>) -> (String, bool) {
    let mut s = word.to_string();
    let mut complete = true;
    for name in placeholders(word) {
        let key = format!("{{{name}}}");
        match values.get(name) {
            Some(v) => s = s.replace(&key, v),
            None => {
                complete = false;
                s = s.replace(&key, "");
            }
        }
    }
    (s, complete)
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Exit {
    /// Exit status 0.
    Success,
    /// Non-zero exit status.
    Status {
        /// The status.
        code: i32,
    },
    /// Killed by a signal (a crash: SIGSEGV, SIGABRT...).
    Signal {
        /// Description of the status.
        status: String,
    },
    /// Did not finish in time; killed.
    Timeout {
        /// The limit in seconds.
        seconds: f64,
    },
    /// Could not be started.
    SpawnFailed {
        /// Why.
        error: String,
    },
}

/// The outcome of one run of the user's command.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunOutcome {
    /// The argument vector run.
    pub argv: Vec<String>,
    /// How it ended.
    pub exit: Exit,
    /// The last bytes of its stderr (lossy UTF-8).
    pub stderr_tail: String,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// Run `argv` in `dir` with a time limit; stdout and stderr go to `dir/stdout.txt` and
/// `dir/stderr.txt`. Never waits longer than `timeout` (plus the kill).
pub fn run(argv: &[String], dir: &Path, timeout: Duration) -> RunOutcome {
    let started = Instant::now();
    let done = |exit: Exit| RunOutcome {
        argv: argv.to_vec(),
        exit,
        stderr_tail: tail(&dir.join("stderr.txt")),
        seconds: started.elapsed().as_secs_f64(),
    };
    let Some((program, args)) = argv.split_first() else {
        return done(Exit::SpawnFailed { error: "empty command".into() });
    };
    let files = std::fs::File::create(dir.join("stdout.txt"))
        .and_then(|o| std::fs::File::create(dir.join("stderr.txt")).map(|e| (o, e)));
    let (stdout, stderr) = match files {
        Ok(f) => f,
        Err(e) => {
            return done(Exit::SpawnFailed { error: format!("creating the output files in {}: {e}", dir.display()) })
        }
    };
    let mut cmd = Command::new(program);
    cmd.args(args).current_dir(dir).stdin(Stdio::null()).stdout(stdout).stderr(stderr);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        cmd.process_group(0);
    }
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => return done(Exit::SpawnFailed { error: format!("{program}: {e}") }),
    };
    let mut sleep = Duration::from_millis(1);
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return done(exit_of(status)),
            Ok(None) if started.elapsed() >= timeout => {
                kill_group(&mut child);
                return done(Exit::Timeout { seconds: timeout.as_secs_f64() });
            }
            Ok(None) => {
                std::thread::sleep(sleep);
                sleep = (sleep * 2).min(Duration::from_millis(20));
            }
            Err(e) => {
                kill_group(&mut child);
                return done(Exit::SpawnFailed { error: format!("waiting for {program}: {e}") });
            }
        }
    }
}

fn exit_of(status: std::process::ExitStatus) -> Exit {
    match status.code() {
        Some(0) => Exit::Success,
        Some(code) => Exit::Status { code },
        None => Exit::Signal { status: status.to_string() },
    }
}

/// Kill the child and, on Unix, its process group (children it forked), then reap it.
fn kill_group(child: &mut std::process::Child) {
    #[cfg(unix)]
    {
        // The child leads its own group (process_group(0)): its id is the group id. No libc
        // (unsafe code is forbidden crate-wide), so the standard `kill` utility does it.
        let group = format!("-{}", child.id());
        let _ = Command::new("kill")
            .args(["-s", "KILL", "--", &group])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// The last [`STDERR_TAIL`] bytes of a file, lossy UTF-8, starting at a line when possible.
fn tail(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap_or_default();
    let start = bytes.len().saturating_sub(STDERR_TAIL);
    let text = String::from_utf8_lossy(bytes.get(start..).unwrap_or(&[])).into_owned();
    match (start > 0, text.find('\n')) {
        (true, Some(nl)) => text.get(nl + 1..).unwrap_or("").to_string(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(pairs: &[(&'static str, &str)]) -> BTreeMap<&'static str, String> {
        pairs.iter().map(|(k, v)| (*k, v.to_string())).collect()
    }

    #[test]
    fn quotes_and_placeholders() {
        let t = Template::parse(r#"my-dec --x 'a b' "c \"d\"" e\ f {in} out={out}"#).unwrap();
        let argv = t.expand(&values(&[("in", "/s/x.fba"), ("out", "/w/x.fap")])).unwrap();
        assert_eq!(argv, ["my-dec", "--x", "a b", "c \"d\"", "e f", "/s/x.fba", "out=/w/x.fap"]);
        assert_eq!(Template::parse("a 'b").unwrap_err(), TemplateError::Unterminated('\''));
        assert_eq!(Template::parse("a \"b").unwrap_err(), TemplateError::Unterminated('"'));
        assert_eq!(Template::parse("  ").unwrap_err(), TemplateError::Empty);
        assert_eq!(Template::parse("a {inn}").unwrap_err(), TemplateError::Unknown("inn".into()));
    }

    #[test]
    fn optional_groups_need_all_their_values() {
        let t = Template::parse("enc [ {fap} ] [ --bap {bap} ] -o {out} '['").unwrap();
        let face = t.expand(&values(&[("fap", "a.fap"), ("out", "o")])).unwrap();
        assert_eq!(face, ["enc", "a.fap", "-o", "o", "["]);
        let body = t.expand(&values(&[("bap", "b.bap"), ("out", "o")])).unwrap();
        assert_eq!(body, ["enc", "--bap", "b.bap", "-o", "o", "["]);
        assert_eq!(Template::parse("a [ [ b ] ]").unwrap_err(), TemplateError::Brackets);
        assert_eq!(Template::parse("a ]").unwrap_err(), TemplateError::Brackets);
        assert_eq!(Template::parse("a [ b").unwrap_err(), TemplateError::Brackets);
        let t = Template::parse("[ {fap} ]").unwrap();
        assert_eq!(t.expand(&values(&[])).unwrap_err(), TemplateError::NoProgram);
        let t = Template::parse("{fap} x").unwrap();
        assert_eq!(t.expand(&values(&[])).unwrap_err(), TemplateError::NoProgram);
    }

    #[cfg(unix)]
    #[test]
    fn exit_status_stderr_timeout_and_missing_program() {
        let dir = tempfile::tempdir().unwrap();
        let argv = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let r = run(&argv(&["sh", "-c", "echo oops >&2; exit 3"]), dir.path(), Duration::from_secs(20));
        assert_eq!(r.exit, Exit::Status { code: 3 });
        assert_eq!(r.stderr_tail, "oops\n");
        let r = run(&argv(&["sh", "-c", "sleep 30; true"]), dir.path(), Duration::from_millis(300));
        assert_eq!(r.exit, Exit::Timeout { seconds: 0.3 });
        assert!(r.seconds < 20.0, "{}", r.seconds);
        let r = run(&argv(&["sh", "-c", "kill -SEGV $$"]), dir.path(), Duration::from_secs(20));
        assert!(matches!(r.exit, Exit::Signal { .. }), "{:?}", r.exit);
        let r = run(&argv(&["/nonexistent/decoder"]), dir.path(), Duration::from_secs(1));
        assert!(matches!(r.exit, Exit::SpawnFailed { .. }), "{:?}", r.exit);
        let r = run(&argv(&["true"]), dir.path(), Duration::from_secs(20));
        assert_eq!(r.exit, Exit::Success);
    }

    #[test]
    fn stderr_tail_keeps_the_end() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e");
        let text: String = (0..1000).map(|i| format!("line {i}\n")).collect();
        std::fs::write(&p, &text).unwrap();
        let t = tail(&p);
        assert!(t.len() <= STDERR_TAIL && t.ends_with("line 999\n") && t.starts_with("line "), "{t}");
    }
}

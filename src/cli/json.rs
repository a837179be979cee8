//! `--json FILE`: one meaning in every subcommand. It is the command's report as JSON, written
//! to FILE atomically, or to stdout when FILE is `-`. On stdout the JSON takes the place of the
//! text report, so the stream stays parseable. Where a command has other output files, the
//! report joins their [`crate::io::OutputSet`]: they are all written, or none is.

use std::path::Path;

use crate::io::{IoError, OutputSet};

/// Whether `--json` names stdout.
pub fn is_stdout(target: &Path) -> bool {
    target.as_os_str() == "-"
}

/// Whether the text report should be printed: not when the JSON goes to stdout.
pub fn text_wanted(target: Option<&Path>) -> bool {
    !target.is_some_and(is_stdout)
}

/// Write the report now: to stdout, or to the file atomically.
pub fn write(target: &Path, json: &str) -> Result<(), IoError> {
    if is_stdout(target) {
        crate::cli::stdout::write_or_exit(&with_newline(json));
        Ok(())
    } else {
        crate::io::write_atomic(target, with_newline(json).as_bytes())
    }
}

/// Add the report to a set of outputs written together. A stdout report is returned instead,
/// to be printed once the files are committed.
pub fn add(outputs: &mut OutputSet, target: &Path, json: &str) -> Result<Option<String>, IoError> {
    if is_stdout(target) {
        return Ok(Some(with_newline(json)));
    }
    outputs.add(target, with_newline(json).as_bytes())?;
    Ok(None)
}

fn with_newline(json: &str) -> String {
    if json.ends_with('\n') {
        json.to_string()
    } else {
        format!("{json}\n")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dash_is_stdout_and_suppresses_text() {
        assert!(is_stdout(Path::new("-")));
        assert!(!is_stdout(Path::new("report.json")));
        assert!(!text_wanted(Some(Path::new("-"))));
        assert!(text_wanted(Some(Path::new("r.json"))));
        assert!(text_wanted(None));
    }

    #[test]
    fn file_reports_join_the_output_set_and_stdout_ones_wait() {
        let dir = std::env::temp_dir().join(format!("fba-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("r.json");
        let mut set = OutputSet::new();
        assert_eq!(add(&mut set, &file, "{}").unwrap(), None);
        assert!(!file.exists(), "nothing is written before the set commits");
        set.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "{}\n");
        let mut set = OutputSet::new();
        assert_eq!(add(&mut set, Path::new("-"), "{}").unwrap().as_deref(), Some("{}\n"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! `fba --help`: the subcommands listed by task, not alphabetically. The list is data
//! ([`TASKS`]); a test checks that it names every subcommand exactly once.

/// The subcommands by the task a user brings, in the order a newcomer meets them.
pub const TASKS: &[(&str, &[(&str, &str)])] = &[
    ("Start here", &[("demo", "the whole pipeline on the bundled samples"), ("faps", "the standard's FAP table")]),
    (
        "Photos to FAPs",
        &[
            ("estimate", "FAPs from face photos (against a neutral photo or the canonical face)"),
            ("eval-landmarks", "landmark accuracy against 68-point annotations"),
            ("eval-synthesis", "closed loop: render known FAPs, estimate them back"),
            ("eval-video", "closed loop on a video clip: known FAP trajectories, tracked and smoothed"),
        ],
    ),
    (
        "FAP / BAP streams",
        &[
            ("encode", "a .fap (and .bap) file to an FBA stream; rate control"),
            ("decode", "an FBA stream to .fap / .bap"),
            ("dump", "the syntax trace of a stream, with bit offsets"),
            ("compare", "two .fap or two .bap files, value by value"),
            ("fap", "inspect and convert .fap files"),
        ],
    ),
    (
        "Conformance testing",
        &[
            ("conformance", "run another decoder or encoder over a suite; first difference per stream"),
            ("vectors", "generate the reproducible conformance suite"),
        ],
    ),
    (
        "Avatars",
        &[
            ("inspect", "meshes, feature points and FaceDefTables of a VRML97 avatar"),
            ("vrml", "re-write a VRML97 file canonically"),
            ("rig", "FaceDefTables for a neutral head"),
            ("deform", "pose an avatar for one frame and write it"),
            ("sample-avatar", "rebuild samples/avatar.wrl"),
            ("sample-human", "rebuild samples/human.wrl"),
        ],
    ),
    (
        "Play and export",
        &[
            ("render", "one pose to a PNG"),
            ("play", "a stream on an avatar: GIF, PNG, PNG folder, MP4"),
            ("export", "an avatar and a stream as glTF (.glb) or animated VRML97"),
        ],
    ),
];

/// The top-level help template: clap's usage and options, the subcommands by task.
pub fn template() -> String {
    let mut s = String::from("{before-help}{about-with-newline}\n{usage-heading} {usage}\n");
    for (task, commands) in TASKS {
        s.push_str(&format!("\n{task}:\n"));
        for (name, what) in *commands {
            s.push_str(&format!("  {name:<16} {what}\n"));
        }
    }
    s.push_str("  help             this list, or the help of a subcommand\n");
    s.push_str("\nOptions:\n{options}{after-help}");
    s
}

#[cfg(test)]
mod tests {
    use super::TASKS;
    use clap::CommandFactory;

    #[test]
    fn every_subcommand_is_listed_once_under_a_task() {
        let cmd = crate::cli::Cli::command();
        let real: Vec<String> = cmd.get_subcommands().map(|c| c.get_name().to_string()).collect();
        let listed: Vec<&str> = TASKS.iter().flat_map(|(_, cs)| cs.iter().map(|(n, _)| *n)).collect();
        for name in &real {
            let n = listed.iter().filter(|l| **l == name.as_str()).count();
            assert_eq!(n, 1, "subcommand `{name}` is listed {n} times in cli::help::TASKS");
        }
        for name in &listed {
            assert!(real.iter().any(|r| r == name), "cli::help::TASKS lists `{name}`, which is not a subcommand");
        }
    }

    #[test]
    fn top_level_help_groups_by_task() {
        let help = crate::cli::Cli::command().render_help().to_string();
        for (task, _) in TASKS {
            assert!(help.contains(&format!("{task}:")), "{help}");
        }
        let photos = help.find("Photos to FAPs:").unwrap();
        let estimate = help.find("  estimate ").unwrap();
        assert!(estimate > photos, "{help}");
    }
}

//! Argument parsing and dispatch. No logic lives here: each subcommand calls the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` for command output: a closed pipe (`fba faps | head`) ends the command
/// quietly ([`stdout::write_or_exit`]); any other write error is reported and exits with 1.
macro_rules! sayln {
    () => {
        $crate::cli::stdout::write_or_exit("\n")
    };
    ($($arg:tt)*) => {
        $crate::cli::stdout::write_or_exit(&format!("{}\n", format_args!($($arg)*)))
    };
}

pub mod compare;
pub mod conformance;
pub mod decode;
pub mod deform;
pub mod demo;
pub mod dump;
pub mod encode;
pub mod encode_rate;
pub mod estimate;
pub mod eval_landmarks;
pub mod eval_synthesis;
pub mod eval_video;
pub mod export;
pub mod fap;
pub mod help;
pub mod human;
pub mod inspect;
pub mod json;
pub mod limits;
pub mod play;
pub mod render;
pub mod rig;
pub mod stdout;
pub mod vectors;
pub mod vrml;

/// MPEG-4 Face and Body Animation toolchain.
#[derive(Debug, Parser)]
#[command(name = "fba", version, about, long_about = None, help_template = help::template())]
pub struct Cli {
    /// Subcommand.
    #[command(subcommand)]
    pub command: Command,
    /// Input size limits of the parameter-file readers.
    #[command(flatten)]
    pub param_limits: limits::ParamLimitArgs,
    /// Limits of the VRML97 parser.
    #[command(flatten)]
    pub vrml_limits: limits::VrmlLimitArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the whole pipeline on the bundled samples (estimate, encode, decode, play, export).
    Demo(demo::DemoArgs),
    /// Print the standard's FAP table.
    Faps,
    /// Show the meshes, feature points and FaceDefTables of a VRML97 avatar.
    Inspect(inspect::InspectArgs),
    /// Parse a VRML97 file and re-write it canonically (DEF names kept).
    Vrml(vrml::VrmlArgs),
    /// Inspect and convert `.fap` files.
    Fap(fap::FapArgs),
    /// Compare two `.fap` or two `.bap` files (exit 0 within tolerance, 1 not, 2 error).
    Compare(compare::CompareArgs),
    /// Estimate FAPs from face photos.
    Estimate(estimate::EstimateArgs),
    /// Landmark accuracy against 68-point annotations (dlib XML or 300-W PTS files).
    EvalLandmarks(eval_landmarks::EvalLandmarksArgs),
    /// Closed loop: render an avatar with known FAPs, estimate them back, compare.
    EvalSynthesis(eval_synthesis::EvalSynthesisArgs),
    /// Closed loop on video: render known FAP trajectories, encode, estimate them back.
    EvalVideo(eval_video::EvalVideoArgs),
    /// Encode a .fap file as an FBA stream.
    Encode(encode::EncodeArgs),
    /// Decode an FBA stream to a .fap file.
    Decode(decode::DecodeArgs),
    /// Print the syntax trace of an FBA stream.
    Dump(dump::DumpArgs),
    /// Run a decoder or encoder over a conformance suite (exit 0 all pass, 1 any fails, 2 error).
    Conformance(conformance::ConformanceArgs),
    /// Generate the reproducible conformance suite.
    Vectors(vectors::VectorsArgs),
    /// Generate FaceDefTables for a neutral head from its MPEG-4 feature points.
    Rig(rig::RigArgs),
    /// Rebuild the project's sample avatar (samples/avatar.wrl) from samples/avatar/.
    SampleAvatar(rig::SampleAvatarArgs),
    /// Rebuild the lifelike sample human (samples/human.wrl) from samples/makehuman/.
    SampleHuman(human::SampleHumanArgs),
    /// Play a FAP stream on an avatar: GIF, PNG, PNG folder or MP4 (or --compare A B).
    Play(play::PlayArgs),
    /// Render one pose (FAP values from --fap N=V) to a PNG.
    Render(render::RenderArgs),
    /// Export an avatar and a FAP stream as glTF binary (.glb) or animated VRML97 (.wrl).
    Export(export::ExportArgs),
    /// Pose an avatar for one frame and write it (.wrl keeps the face nodes, .obj is posed).
    Deform(deform::DeformArgs),
}

/// Entry point used by `src/main.rs`.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("fba: error: {e}");
            let mut source = std::error::Error::source(e.as_ref());
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::from(1)
        }
    }
}

/// Run one parsed command.
pub fn run(cli: Cli) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let limits = limits::InputLimits::from_flags(&cli.param_limits, &cli.vrml_limits);
    let limits = &limits;
    match cli.command {
        Command::Demo(a) => demo::run_cli(a, limits),
        Command::Faps => {
            for f in crate::fap::FAPS.iter() {
                let fp = f.feature_point.map(|p| p.to_string()).unwrap_or_else(|| "-".into());
                sayln!(
                    "{:>2} {:<24} {:<6} grp {:>2} fp {:<5} qp {:>3}",
                    f.number,
                    f.name,
                    f.unit.name(),
                    f.group,
                    fp,
                    f.qp
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Inspect(a) => inspect::run(&a, limits).map(|()| ExitCode::SUCCESS),
        Command::Vrml(a) => vrml::run(&a, limits).map(|()| ExitCode::SUCCESS),
        Command::Fap(args) => fap::run(args, limits),
        Command::Compare(args) => compare::run(args, limits),
        Command::Encode(a) => encode::run(a, limits),
        Command::Decode(a) => decode::run(a),
        Command::Dump(a) => dump::run(a),
        Command::Conformance(a) => conformance::run(a, limits),
        Command::Vectors(a) => vectors::run(a),
        Command::Rig(a) => rig::run(&a, limits).map(|()| ExitCode::SUCCESS),
        Command::SampleAvatar(a) => rig::run_sample(&a).map(|()| ExitCode::SUCCESS),
        Command::SampleHuman(a) => human::run(&a).map(|()| ExitCode::SUCCESS),
        Command::Estimate(a) => estimate::run(a),
        Command::EvalLandmarks(a) => eval_landmarks::run(a),
        Command::EvalSynthesis(a) => eval_synthesis::run(a, limits),
        Command::EvalVideo(a) => eval_video::run(a, limits),
        Command::Play(a) => play::run(&a, limits).map(|()| ExitCode::SUCCESS),
        Command::Render(a) => render::run(&a, limits).map(|()| ExitCode::SUCCESS),
        Command::Export(a) => export::run(&a, limits).map(|()| ExitCode::SUCCESS),
        Command::Deform(a) => deform::run(&a, limits).map(|()| ExitCode::SUCCESS),
    }
}

/// `--mesh-passes`: 1 to 4 Face Mesh passes (each re-runs the network on the previous box).
fn parse_mesh_passes(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n @ 1..=4) => Ok(n),
        Ok(n) => Err(format!("{n} passes: give 1 to 4")),
        Err(e) => Err(format!("not a pass count: {e}")),
    }
}

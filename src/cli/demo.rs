//! `fba demo`: run the whole pipeline on the bundled samples and print what it wrote.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::demo::{run, DemoOptions};

/// Arguments of `fba demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(short, long, default_value = "out/demo")]
    pub output: PathBuf,
    /// Folder with the bundled samples (photos/astronaut.png, avatar.wrl).
    #[arg(long, default_value = "samples")]
    pub samples: PathBuf,
    /// Picture size WxH.
    #[arg(long, default_value = "480x480")]
    pub size: String,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Run `fba demo`.
pub fn run_cli(args: DemoArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let (width, height) = crate::render::parse_size(&args.size)?;
    let opts = DemoOptions {
        samples: args.samples,
        out_dir: args.output,
        width,
        height,
        vrml_limits: limits.vrml,
        ..DemoOptions::default()
    };
    let mut bar = super::play::Bar::new("rendering", args.quiet);
    let started = std::time::Instant::now();
    let report = run(&opts, &mut |done, total| bar.update(done, total))?;
    bar.finish();
    for (i, step) in report.steps.iter().enumerate() {
        sayln!("{}. {} ({:.0} ms)", i + 1, step.name, step.millis);
        for note in &step.notes {
            sayln!("   {note}");
        }
        for f in &step.files {
            sayln!("   wrote {} ({})", f.path.display(), human_bytes(f.bytes));
        }
    }
    sayln!("done in {:.1} s; outputs in {}", started.elapsed().as_secs_f64(), opts.out_dir.display());
    Ok(ExitCode::SUCCESS)
}

fn human_bytes(n: u64) -> String {
    if n >= 1 << 20 {
        format!("{:.1} MiB", n as f64 / f64::from(1 << 20))
    } else if n >= 1 << 10 {
        format!("{:.1} KiB", n as f64 / 1024.0)
    } else {
        format!("{n} B")
    }
}

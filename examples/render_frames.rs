//! Render N frames of an avatar's neutral pose into a reused buffer, for profilers
//! (`valgrind --tool=callgrind`, `perf`): no encoding, no output file.
//!
//! `cargo build --release --no-default-features --example render_frames`
//! `valgrind --tool=callgrind target/release/examples/render_frames samples/avatar.wrl 3 2`
//! (arguments: avatar, frames, supersampling factor, optional PNG of the last frame)

use std::path::PathBuf;

use fba::face::Avatar;
use fba::render::{neutral_pose, RenderOptions, Renderer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(args.next().unwrap_or_else(|| "samples/avatar.wrl".into()));
    let frames: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(3);
    let supersample: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(RenderOptions::default().supersample);
    let avatar = Avatar::load(&path)?;
    let pose = neutral_pose(&avatar);
    let mut r = Renderer::new(&avatar, RenderOptions { supersample, ..RenderOptions::default() })?;
    let mut img = image::RgbImage::new(640, 480);
    let mut checksum = 0u64;
    for _ in 0..frames {
        r.render_into(&pose, &mut img);
        checksum = checksum.wrapping_add(img.as_raw().iter().map(|&b| u64::from(b)).sum::<u64>());
    }
    println!("{frames} frames, checksum {checksum}");
    if let Some(out) = args.next() {
        img.save(&out)?;
    }
    Ok(())
}

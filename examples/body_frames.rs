//! Pose N face + body frames of the sample human with [`BodyEngine`] (the frames of
//! `benches/body.rs`), for profilers (`valgrind --tool=callgrind`, `perf`) and for the peak
//! memory (`/usr/bin/time -v`): no rendering, no output file.
//!
//! `cargo build --profile profiling --no-default-features --example body_frames`
//! `valgrind --tool=callgrind target/profiling/examples/body_frames samples/human.wrl 50 faps`
//! (arguments: avatar, frames, `faps` | `baps` (BAPs only) | `none` (load and bind only))

use std::path::PathBuf;

use fba::animate::{fixture, BodyEngine, FapState, Options};
use fba::body::{body_from_scene, Conventions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(args.next().unwrap_or_else(|| "samples/human.wrl".into()));
    let frames: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(50);
    let mode = args.next().unwrap_or_else(|| "faps".into());
    let bytes = std::fs::read(&path)?;
    let scene = fba::vrml::parse(&bytes, &path.display().to_string())?;
    let avatar = fba::face::load::avatar_from_scene(&scene)?;
    let body = body_from_scene(&scene)?.ok_or("no Humanoid")?;
    let mut engine = BodyEngine::new(&avatar, body, Conventions::default(), Options::default())?;
    drop(scene);
    let rest = FapState::default();
    let mut checksum = 0f64;
    for k in 0..frames {
        if mode == "none" {
            break;
        }
        let faps = if mode == "faps" { FapState::from(&fixture::busy_frame((k % 64) as u32)) } else { rest.clone() };
        let baps: Vec<i32> = (1..=296)
            .map(|n: i32| {
                let k = (k % 64) as i32;
                if n <= 186 && !(181..=183).contains(&n) {
                    ((n * 37 + k * 101) % 4000) - 2000
                } else {
                    0
                }
            })
            .collect();
        let pose = engine.update(&faps, &baps);
        checksum += pose.meshes.iter().flat_map(|m| &m.positions).map(|p| f64::from(p.x + p.y + p.z)).sum::<f64>();
    }
    println!("{frames} frames ({mode}), checksum {checksum:.6}");
    Ok(())
}

//! The walk of `docs/body.md`: MakeHuman's walk cycle converted to BAPs for the sample human.
//!
//! ```text
//! cargo run --release --example body_walk -- samples/human.wrl samples/makehuman/walkcycles/crappy_experimental_female.json walk.bap
//! ```

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, avatar, cycle, out] = args.as_slice() else {
        return Err("usage: body_walk HUMAN.wrl WALKCYCLE.json OUT.bap".into());
    };
    let bytes = std::fs::read(avatar)?;
    let scene = fba::vrml::parse(&bytes, avatar)?;
    let body = fba::body::body_from_scene(&scene)?.ok_or("the avatar has no H-Anim Humanoid")?;
    let seq = fba::rig::human::hanim_walk::walk_baps(std::path::Path::new(cycle), &body, 2, 25.0)?;
    fba::bap::file::write_bap_file(out, &seq)?;
    eprintln!("wrote {out}: {} frames at {} fps", seq.frames.len(), seq.frame_rate);
    Ok(())
}

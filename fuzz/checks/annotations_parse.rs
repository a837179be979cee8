// Shared by `fuzz_targets/annotations_parse.rs` and `tests/fuzz_replay_reliab.rs` (via `include!`).
//
// The 68-point annotation readers (PTS and dlib XML) never panic: any text either fails with
// a typed error naming the file, or gives finite points (and, for PTS, as many as `n_points`
// says, one pixel apart between the two origins).

use fba::estimate::annotations::{parse_dlib_xml, parse_pts, PtsOrigin};
use std::path::Path;

pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match parse_pts(&text, Path::new("fuzz.pts"), PtsOrigin::ZeroBased) {
        Ok(zero) => {
            let one = parse_pts(&text, Path::new("fuzz.pts"), PtsOrigin::OneBased).expect("origin changes validity");
            assert_eq!(zero.len(), one.len());
            for (z, o) in zero.iter().zip(&one) {
                assert!(z.is_finite(), "non-finite point {z}");
                assert_eq!(*z - glam::Vec2::ONE, *o);
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.pts: "), "{e}"),
    }
    match parse_dlib_xml(&text, Path::new("fuzz.xml"), Path::new(".")) {
        Ok(faces) => {
            for f in &faces {
                assert_eq!(f.parts.len(), 68);
                assert!(f.parts.iter().flatten().all(|p| p.is_finite()));
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.xml: line "), "{e}"),
    }
}

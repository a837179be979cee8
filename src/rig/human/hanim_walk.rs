//! MakeHuman's walk cycle (`walkcycles/crappy_experimental_female.json`, Blender F-curves of
//! MPFB's IK rig) converted to BAPs for the H-Anim body of the sample human.
//!
//! The cycle has FK keys for the root and spine bones and IK targets for the feet, knees and
//! hands, in the IK bones' own frames, whose rest placement the file does not give. So:
//! - Keys (every 5 frames, 40 frames a cycle, Blender's 24 fps) are interpolated with cyclic
//!   Catmull-Rom splines (the file's AUTO_CLAMPED Bezier handles are not evaluated).
//! - Legs: each foot target's motion is split into a forward and a vertical part, the forward
//!   direction being the target's net motion over one cycle (it travels one stride while the
//!   root travels as far), the vertical the normal to it in the same plane, turned so that the
//!   swing lifts the foot. Relative to the root (the body walks in place), the ankle target is
//!   the rest ankle moved by those amounts; the pelvis drops just enough for both legs to reach
//!   (BAP 181) and a two-link inverse kinematics in the sagittal plane gives hip and knee
//!   flexion (BAPs 4, 5, 10, 11); the ankle (14, 15) keeps the foot at the pitch of its IK
//!   target.
//! - Pelvis turn and roll from the root's rotation (184, 185); spine and head tilt, torsion and
//!   roll from their FK bones (the vertebra BAPs of `hanim::JOINT_MAP`'s mapping).
//! - Arms: their IK targets are not converted; the shoulders swing opposite to the hips (half
//!   the hip flexion) with slightly bent elbows, as people do.

use std::path::Path;

use glam::{Vec2, Vec3};
use serde_json::Value;

use super::HumanError;
use crate::bap::{BapFrame, BapSequence};
use crate::body::Body;

/// Frames of one cycle in the file.
pub const CYCLE_FRAMES: f64 = 40.0;
/// Blender's default frame rate, the cycle's.
pub const CYCLE_FPS: f64 = 24.0;
/// Largest leg reach used, as a fraction of thigh + shank (the knee never locks).
pub const MAX_REACH: f32 = 0.985;

/// One channel (3 components) of a bone: cyclic keys.
struct Channel {
    frames: Vec<f64>,
    values: Vec<[f64; 3]>,
}

impl Channel {
    /// Catmull-Rom at `f` (cyclic over `CYCLE_FRAMES`).
    fn at(&self, f: f64) -> [f64; 3] {
        let n = self.frames.len();
        if n == 0 {
            return [0.0; 3];
        }
        let f = f.rem_euclid(CYCLE_FRAMES);
        // Keys without the closing duplicate (the key at 40 repeats the one at 0).
        let keys: Vec<(f64, [f64; 3])> =
            self.frames.iter().copied().zip(self.values.iter().copied()).filter(|(t, _)| *t < CYCLE_FRAMES).collect();
        let m = keys.len();
        if m == 1 {
            return keys.first().map_or([0.0; 3], |k| k.1);
        }
        let key = |i: isize| -> (f64, [f64; 3]) {
            let wraps = i.div_euclid(m as isize);
            let k = keys.get(i.rem_euclid(m as isize) as usize).copied().unwrap_or((0.0, [0.0; 3]));
            (k.0 + wraps as f64 * CYCLE_FRAMES, k.1)
        };
        let next = keys.partition_point(|(t, _)| *t <= f) as isize;
        let (p0, p1, p2, p3) = (key(next - 2), key(next - 1), key(next), key(next + 1));
        let span = (p2.0 - p1.0).max(1e-9);
        let s = (f - p1.0) / span;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let g = |p: (f64, [f64; 3])| p.1.get(c).copied().unwrap_or(0.0);
            let m1 = (g(p2) - g(p0)) / (p2.0 - p0.0).max(1e-9) * span;
            let m2 = (g(p3) - g(p1)) / (p3.0 - p1.0).max(1e-9) * span;
            let (s2, s3) = (s * s, s * s * s);
            *o = (2.0 * s3 - 3.0 * s2 + 1.0) * g(p1)
                + (s3 - 2.0 * s2 + s) * m1
                + (-2.0 * s3 + 3.0 * s2) * g(p2)
                + (s3 - s2) * m2;
        }
        out
    }
}

fn channel(data: &Value, bone: &str, name: &str) -> Channel {
    let mut keys: Vec<(f64, [f64; 3])> = Vec::new();
    if let Some(obj) = data.get(bone).and_then(Value::as_object) {
        for (frame, entry) in obj {
            let Ok(f) = frame.parse::<f64>() else { continue };
            let Some(vals) = entry.get(name).and_then(|c| c.get("values")).and_then(Value::as_array) else { continue };
            let v: Vec<f64> = vals.iter().filter_map(Value::as_f64).collect();
            if let [x, y, z] = *v.as_slice() {
                keys.push((f, [x, y, z]));
            }
        }
    }
    keys.sort_by(|a, b| a.0.total_cmp(&b.0));
    Channel { frames: keys.iter().map(|k| k.0).collect(), values: keys.iter().map(|k| k.1).collect() }
}

/// Sagittal angle of a leg vector (z forward, y up): 0 pointing down, positive forward (the
/// sense of a positive flexion BAP about -X).
fn angle(v: Vec2) -> f32 {
    v.x.atan2(-v.y)
}

/// (forward, up) of a point: (z, y).
fn sag(v: Vec3) -> Vec2 {
    Vec2::new(v.z, v.y)
}

fn units(rad: f32) -> i32 {
    (f64::from(rad) * 1e5).round() as i32
}

/// The walk: `cycles` cycles sampled at `fps`.
pub fn walk_baps(path: &Path, body: &Body, cycles: usize, fps: f64) -> Result<BapSequence, HumanError> {
    let bytes = crate::io::read_file(path)?;
    let root: Value = serde_json::from_slice(&bytes).map_err(|e| HumanError::Asset {
        path: path.to_path_buf(),
        line: e.line(),
        message: e.to_string(),
    })?;
    let data = root.get("animation_data").ok_or_else(|| HumanError::Asset {
        path: path.to_path_buf(),
        line: 0,
        message: "no animation_data".into(),
    })?;
    let centre = |n: &str| {
        body.joint(n)
            .and_then(|j| body.joints.get(j))
            .map(|j| j.center)
            .ok_or_else(|| HumanError::Build(format!("the body has no joint {n}")))
    };
    let legs = [("l", "left_foot_ik", 4u16, 10u16, 14u16, 32u16, 38u16), ("r", "right_foot_ik", 5, 11, 15, 33, 39)];
    let root_loc = channel(data, "root", "location");
    let root_rot = channel(data, "root", "rotation_euler");
    // Per leg: rest hip / knee / ankle (sagittal), thigh and shank lengths, foot motion axes.
    struct Leg {
        hip: Vec2,
        ankle: Vec2,
        a: f32,
        b: f32,
        rest_thigh: f32,
        rest_knee: f32,
        loc: Channel,
        rot: Channel,
        forward: Vec2,
        up: Vec2,
        mean: f64,
        ground: f64,
    }
    let mut ls = Vec::new();
    for (side, ik, ..) in legs {
        let (hip, knee, ankle) = (
            sag(centre(&format!("{side}_hip"))?),
            sag(centre(&format!("{side}_knee"))?),
            sag(centre(&format!("{side}_ankle"))?),
        );
        let loc = channel(data, ik, "location");
        let rot = channel(data, ik, "rotation_euler");
        let (l0, l1) = (loc.at(0.0), loc.at(CYCLE_FRAMES - 1e-6));
        // Net motion over a cycle in the target's (y, z) plane: the walking direction.
        let net = Vec2::new((l1[1] - l0[1]) as f32, (l1[2] - l0[2]) as f32);
        let end = loc.values.last().copied().unwrap_or(l0);
        let net = if net.length() < 1e-3 { Vec2::new((end[1] - l0[1]) as f32, (end[2] - l0[2]) as f32) } else { net };
        let forward = net.try_normalize().unwrap_or(Vec2::X);
        let mut up = forward.perp();
        let proj = |f: f64, d: Vec2| {
            let l = loc.at(f);
            f64::from(d.x) * l[1] + f64::from(d.y) * l[2]
        };
        // The swing lifts the foot: the vertical part must peak, not dip, away from its floor.
        let samples: Vec<f64> = (0..80).map(|i| proj(f64::from(i) * CYCLE_FRAMES / 80.0, up)).collect();
        let (lo, hi) = samples.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let median = {
            let mut s = samples.clone();
            s.sort_by(f64::total_cmp);
            s.get(s.len() / 2).copied().unwrap_or(0.0)
        };
        if hi - median < median - lo {
            up = -up;
        }
        let ground = (0..80).map(|i| proj(f64::from(i) * CYCLE_FRAMES / 80.0, up)).fold(f64::MAX, f64::min);
        let rel = |f: f64| proj(f, forward) - root_loc.at(f)[1];
        let mean = (0..80).map(|i| rel(f64::from(i) * CYCLE_FRAMES / 80.0)).sum::<f64>() / 80.0;
        ls.push(Leg {
            hip,
            ankle,
            a: (knee - hip).length(),
            b: (ankle - knee).length(),
            rest_thigh: angle(knee - hip),
            rest_knee: angle(ankle - knee) - angle(knee - hip),
            loc,
            rot,
            forward,
            up,
            mean,
            ground,
        });
    }
    let spine = [
        ("spine05", 120u16),
        ("spine04", 114),
        ("spine03", 108),
        ("spine02", 99),
        ("spine01", 87),
        ("neck01", 69),
        ("head", 48),
    ];
    let spine_rot: Vec<(Channel, u16)> =
        spine.iter().map(|(b, roll)| (channel(data, b, "rotation_euler"), *roll)).collect();

    let total = (cycles.max(1) as f64 * CYCLE_FRAMES / CYCLE_FPS * fps).round() as usize;
    let mut seq = BapSequence::new("walk (MakeHuman walk cycle)", fps);
    for i in 0..total {
        let f = i as f64 / fps * CYCLE_FPS;
        let mut frame = BapFrame::new(i as u32);
        // Ankle targets relative to the hips, then the pelvis height both legs reach.
        let targets: Vec<Vec2> = ls
            .iter()
            .map(|l| {
                let lift = {
                    let v = l.loc.at(f);
                    (f64::from(l.up.x) * v[1] + f64::from(l.up.y) * v[2] - l.ground) as f32
                };
                let ahead = {
                    let v = l.loc.at(f);
                    (f64::from(l.forward.x) * v[1] + f64::from(l.forward.y) * v[2] - root_loc.at(f)[1] - l.mean) as f32
                };
                l.ankle - l.hip + Vec2::new(ahead, lift)
            })
            .collect();
        let drop = ls
            .iter()
            .zip(&targets)
            .map(|(l, t)| {
                let reach = MAX_REACH * (l.a + l.b);
                let height = (reach * reach - t.x * t.x).max(0.0).sqrt();
                (-t.y - height).max(0.0)
            })
            .fold(0.0f32, f32::max);
        frame.set(181, -(f64::from(drop) * 1e3).round() as i32);
        for ((l, t), (_, _, hip_bap, knee_bap, ankle_bap, shoulder_bap, elbow_bap)) in ls.iter().zip(&targets).zip(legs)
        {
            let t = *t + Vec2::new(0.0, drop);
            let d = t.length().clamp((l.a - l.b).abs() + 1e-4, MAX_REACH * (l.a + l.b));
            let alpha = ((l.a * l.a + d * d - l.b * l.b) / (2.0 * l.a * d)).clamp(-1.0, 1.0).acos();
            let thigh = angle(t) + alpha;
            let knee_in = ((l.a * l.a + l.b * l.b - d * d) / (2.0 * l.a * l.b)).clamp(-1.0, 1.0).acos();
            let knee = -(std::f32::consts::PI - knee_in);
            let hip_flex = thigh - l.rest_thigh;
            let knee_flex = knee - l.rest_knee;
            // The foot's pitch: its IK target's x rotation (toes down when positive).
            let pitch = -(l.rot.at(f)[0] as f32);
            frame.set(hip_bap, units(hip_flex));
            frame.set(knee_bap, units(knee_flex));
            frame.set(ankle_bap, units(pitch - hip_flex - knee_flex));
            frame.set(shoulder_bap, units(-0.5 * hip_flex));
            frame.set(elbow_bap, units(0.25 + 0.3 * (-hip_flex).max(0.0)));
        }
        let r = root_rot.at(f);
        frame.set(184, units(r[2] as f32));
        frame.set(185, units(r[1] as f32));
        for (ch, roll) in &spine_rot {
            let v = ch.at(f);
            frame.set(*roll, units(v[2] as f32));
            frame.set(roll + 1, units(v[1] as f32));
            frame.set(roll + 2, units(-(v[0] as f32)));
        }
        seq.frames.push(frame);
    }
    Ok(seq)
}

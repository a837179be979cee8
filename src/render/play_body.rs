//! Playing body streams: BAPs (and optionally FAPs) -> [`BodyEngine`] -> renderer -> sink,
//! with the camera framing the whole body (or the face, on request).

use image::RgbImage;

use super::camera::{Camera, Framing};
use super::output::{open_sink, OutputKind};
use super::play::{keep_increasing, render_to_sink, renderer, PlayError, PlayOptions, PlaySummary, Progress};
use crate::animate::{skin_pose, BodyEngine, FapState, Interpolation, Options, SkinScratch, Timeline};
use crate::bap::{BapFrame, BapSequence};
use crate::body::{BapTrack, Body, Conventions};
use crate::face::{Avatar, Pose, TimedPose};
use crate::fap::FapSequence;

/// Most poses sampled to frame the camera on a moving body.
pub const FRAMING_SAMPLES: usize = 16;

/// What to play on a body.
#[derive(Clone, Copy, Debug)]
pub struct BodyStream<'a> {
    /// The avatar's H-Anim body.
    pub body: &'a Body,
    /// Face part, if any.
    pub faps: Option<&'a FapSequence>,
    /// Body part.
    pub baps: &'a BapSequence,
    /// BAP axis / order conventions.
    pub conventions: Conventions,
    /// What the camera frames.
    pub framing: Framing,
}

impl<'a> BodyStream<'a> {
    /// A face stream played on a body, framed on the face: `no_baps` is an empty BAP
    /// sequence the caller owns (at the FAP rate), so that the head FAPs turn the head on the
    /// neck through the body engine.
    pub fn face_only(
        body: &'a Body,
        faps: &'a FapSequence,
        no_baps: &'a BapSequence,
        conventions: Conventions,
    ) -> BodyStream<'a> {
        BodyStream { body, faps: Some(faps), baps: no_baps, conventions, framing: Framing::Face }
    }
}

/// Face and body timelines sampled together.
pub struct BodyClock {
    face: Option<Timeline>,
    track: BapTrack,
    start: f64,
    end: f64,
    fps: f64,
}

impl BodyClock {
    /// The clock of `stream` at `fps` output frames per second (None = the BAP rate, or the
    /// FAP rate of a stream without BAP frames: a face stream played on a body).
    pub fn new(engine: &BodyEngine, stream: &BodyStream<'_>, fps: Option<f64>) -> Result<BodyClock, PlayError> {
        let faps = stream.faps.filter(|f| !f.frames.is_empty());
        let (has_baps, rate) = match faps {
            _ if !stream.baps.frames.is_empty() => (true, stream.baps.frame_rate),
            Some(f) => (false, f.frame_rate),
            None => return Err(PlayError::Empty(stream.baps.name.clone())),
        };
        let track = BapTrack::new(stream.baps)?;
        let face = match faps {
            Some(f) => Some(engine.face().timeline(f)?),
            None => None,
        };
        let (mut start, mut end) = if has_baps { track.span() } else { (f64::INFINITY, f64::NEG_INFINITY) };
        if let Some(t) = &face {
            start = start.min(t.start());
            end = end.max(t.end());
        }
        let fps = fps.unwrap_or(rate);
        if !(fps.is_finite() && fps > 0.0) {
            return Err(PlayError::Animate(crate::animate::AnimateError::BadSequence {
                name: stream.baps.name.clone(),
                rule: format!("output rate {fps} must be positive"),
            }));
        }
        Ok(BodyClock { face, track, start, end, fps })
    }

    /// Output frame times.
    pub fn times(&self) -> Vec<f64> {
        let count = ((self.end - self.start) * self.fps + 1e-9).floor().max(0.0) as usize + 1;
        (0..count.min(crate::body::track::MAX_SAMPLES as usize)).map(|i| self.start + i as f64 / self.fps).collect()
    }

    /// Output rate.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The face pose and the skeleton at `t` (no skinning).
    pub fn parts<'e>(
        &self,
        engine: &'e mut BodyEngine,
        t: f64,
        interpolation: Interpolation,
        baps: &mut Vec<i32>,
    ) -> (&'e Pose, &'e crate::body::SkeletonPose) {
        let state = match &self.face {
            Some(tl) => tl.sample(t, interpolation),
            None => FapState::default(),
        };
        self.track.sample(t, interpolation != Interpolation::Step, baps);
        engine.update_parts(&state, baps)
    }

    /// Pose the engine at `t`.
    pub fn pose<'e>(
        &self,
        engine: &'e mut BodyEngine,
        t: f64,
        interpolation: Interpolation,
        baps: &mut Vec<i32>,
    ) -> &'e Pose {
        let state = match &self.face {
            Some(tl) => tl.sample(t, interpolation),
            None => FapState::default(),
        };
        self.track.sample(t, interpolation != Interpolation::Step, baps);
        engine.update(&state, baps)
    }
}

fn engine(avatar: &Avatar, stream: &BodyStream<'_>) -> Result<BodyEngine, PlayError> {
    Ok(BodyEngine::new(avatar, stream.body.clone(), stream.conventions, Options::default())?)
}

/// The camera for `stream`: the body over a few sampled poses, or the face.
fn camera(
    avatar: &Avatar,
    engine: &mut BodyEngine,
    clock: &BodyClock,
    stream: &BodyStream<'_>,
    opts: &PlayOptions,
) -> Camera {
    let aspect = opts.render.width as f32 / opts.render.height.max(1) as f32;
    let times = clock.times();
    let step = times.len().div_ceil(FRAMING_SAMPLES).max(1);
    let mut baps = Vec::new();
    let poses: Vec<Pose> =
        times.iter().step_by(step).map(|&t| clock.pose(engine, t, opts.interpolation, &mut baps).clone()).collect();
    match stream.framing {
        Framing::Body => Camera::frame_body(&poses.iter().collect::<Vec<_>>(), opts.render.view, aspect),
        Framing::Face => Camera::frame_face(avatar, &super::neutral_pose(avatar), opts.render.view, aspect),
    }
}

/// Play a body stream on an avatar into `output`.
pub fn play_body(
    avatar: &Avatar,
    stream: &BodyStream<'_>,
    output: &OutputKind,
    opts: &PlayOptions,
    progress: Progress<'_>,
) -> Result<PlaySummary, PlayError> {
    let mut engine = engine(avatar, stream)?;
    let clock = BodyClock::new(&engine, stream, opts.fps)?;
    let cam = camera(avatar, &mut engine, &clock, stream, opts);
    let mut r = renderer(avatar, opts)?;
    r.set_camera(cam);
    let times = clock.times();
    let total = times.len();
    let sink = open_sink(output, clock.fps(), opts.png_frame)?;
    let mut baps = Vec::new();
    let interpolation = opts.interpolation;
    let poses = times.into_iter().map(|t| clock.pose(&mut engine, t, interpolation, &mut baps).clone());
    let frames = render_to_sink(&mut r, poses, total, sink, progress)?;
    Ok(PlaySummary { frames, fps: clock.fps() })
}

/// One face + body pose, one picture.
pub fn render_body_frame(
    avatar: &Avatar,
    body: &Body,
    faps: &crate::fap::FapFrame,
    baps: &BapFrame,
    conventions: Conventions,
    framing: Framing,
    opts: &PlayOptions,
) -> Result<RgbImage, PlayError> {
    let mut engine = BodyEngine::new(avatar, body.clone(), conventions, Options::default())?;
    let mut memory = crate::animate::StreamMemory::default();
    let mut state = memory.state(faps);
    engine.face().complete(&mut state);
    let values = crate::body::pose::dense_values(baps);
    let pose = engine.update(&state, &values).clone();
    let aspect = opts.render.width as f32 / opts.render.height.max(1) as f32;
    let cam = match framing {
        Framing::Body => Camera::frame_body(&[&pose], opts.render.view, aspect),
        Framing::Face => Camera::frame_face(avatar, &super::neutral_pose(avatar), opts.render.view, aspect),
    };
    let mut r = renderer(avatar, opts)?;
    r.set_camera(cam);
    Ok(r.render(&pose))
}

/// What a skinned exporter needs of a body stream at `fps` (None = the BAP rate): per output
/// frame its time and face pose (before skinning) and its skeleton; and the skin binding.
pub struct BodyFrames {
    /// Face poses, with their times.
    pub faces: Vec<TimedPose>,
    /// Skeletons, parallel to `faces`.
    pub skeletons: Vec<crate::body::SkeletonPose>,
    /// The skin weights bound to the avatar's instances.
    pub skin: crate::animate::SkinBinding,
}

/// Sample `stream` for export.
pub fn body_frames(
    avatar: &Avatar,
    stream: &BodyStream<'_>,
    fps: Option<f64>,
    interpolation: Interpolation,
    progress: Progress<'_>,
) -> Result<BodyFrames, PlayError> {
    let mut engine = engine(avatar, stream)?;
    let clock = BodyClock::new(&engine, stream, fps)?;
    let times = clock.times();
    let total = times.len();
    let mut faces = Vec::with_capacity(total);
    let mut skeletons = Vec::with_capacity(total);
    let mut baps = Vec::new();
    for (i, &t) in times.iter().enumerate() {
        let (pose, skeleton) = clock.parts(&mut engine, t, interpolation, &mut baps);
        faces.push(TimedPose { time: t as f32, pose: pose.clone() });
        skeletons.push(skeleton.clone());
        progress(i + 1, total);
    }
    Ok(BodyFrames { faces, skeletons, skin: engine.skin().clone() })
}

impl BodyFrames {
    /// The skinned poses (what [`play_body`] draws), one per frame: for exporters that bake
    /// vertex positions (the VRML CoordinateInterpolator export), so that a face stream's
    /// head FAPs turn the head on the neck there too. Each face pose is dropped once skinned,
    /// so the frames are not held twice.
    pub fn into_skinned_poses(self) -> Vec<TimedPose> {
        let BodyFrames { faces, skeletons, skin } = self;
        let mut scratch = SkinScratch::default();
        let mut out: Vec<TimedPose> = Vec::with_capacity(faces.len());
        for (face, skeleton) in faces.into_iter().zip(&skeletons) {
            let mut pose = Pose::default();
            skin_pose(&skin, &face.pose, skeleton, &mut scratch, &mut pose);
            out.push(TimedPose { time: face.time, pose });
        }
        keep_increasing(&mut out);
        out
    }
}

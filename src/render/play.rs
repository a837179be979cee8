//! The frame loop: FAP sequence -> animation engine -> renderer -> frame sink, with progress
//! reported through a callback (the command line draws the bar; the library stays UI-free).

use std::sync::Arc;

use image::{Rgb, RgbImage};

use super::font;
use super::output::{open_sink, FrameSink, OutputError, OutputKind};
use super::raster::{RenderOptions, Renderer};
use super::texture::Texture;
use super::RenderError;
use crate::animate::{AnimateError, Engine, Interpolation};
use crate::face::TimedPose;
use crate::face::{Avatar, Pose};
use crate::fap::{FapFrame, FapSequence};

/// Progress of a long operation: called with (`done`, `total`) frames.
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize);

/// Why playing failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlayError {
    /// Renderer configuration.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Animation engine (bad tables, bad sequence).
    #[error(transparent)]
    Animate(#[from] AnimateError),
    /// Writing the frames.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Nothing to play.
    #[error("sequence {0:?} has no frames")]
    Empty(String),
    /// The body or the BAP sequence.
    #[error(transparent)]
    Body(#[from] crate::body::BodyError),
}

/// How to play.
#[derive(Clone, Debug)]
pub struct PlayOptions {
    /// Picture settings.
    pub render: RenderOptions,
    /// Output frame rate (None = the sequence's own).
    pub fps: Option<f64>,
    /// Between decoded frames.
    pub interpolation: Interpolation,
    /// For a single-PNG output: which output frame to keep (0-based).
    pub png_frame: usize,
    /// Texture per geometry (see [`super::texture::load_textures`]).
    pub textures: Vec<Option<Arc<Texture>>>,
}

impl Default for PlayOptions {
    fn default() -> Self {
        PlayOptions {
            render: RenderOptions::default(),
            fps: None,
            interpolation: Interpolation::Linear,
            png_frame: 0,
            textures: Vec::new(),
        }
    }
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaySummary {
    /// Frames rendered.
    pub frames: usize,
    /// Output rate.
    pub fps: f64,
}

/// A renderer for `opts` with its textures.
pub(crate) fn renderer(avatar: &Avatar, opts: &PlayOptions) -> Result<Renderer, RenderError> {
    let mut r = Renderer::new(avatar, opts.render.clone())?;
    for (g, t) in opts.textures.iter().enumerate() {
        if let Some(t) = t {
            r.set_texture(g, t.clone());
        }
    }
    Ok(r)
}

fn output_fps(seq: &FapSequence, opts: &PlayOptions) -> f64 {
    opts.fps.unwrap_or(seq.frame_rate)
}

/// Render every pose into the sink, calling `progress(done, total)` after each frame, then
/// finish the sink (which moves the output into place).
pub fn render_to_sink<I>(
    renderer: &mut Renderer,
    poses: I,
    total: usize,
    mut sink: Box<dyn FrameSink>,
    progress: Progress<'_>,
) -> Result<usize, OutputError>
where
    I: IntoIterator<Item = Pose>,
{
    let mut img = RgbImage::new(renderer.options().width, renderer.options().height);
    let mut count = 0;
    for pose in poses {
        renderer.render_into(&pose, &mut img);
        sink.push(&img)?;
        count += 1;
        progress(count, total);
    }
    sink.finish()?;
    Ok(count)
}

/// Play a FAP sequence on an avatar into `output`.
pub fn play(
    avatar: &Avatar,
    seq: &FapSequence,
    output: &OutputKind,
    opts: &PlayOptions,
    progress: Progress<'_>,
) -> Result<PlaySummary, PlayError> {
    if seq.frames.is_empty() {
        return Err(PlayError::Empty(seq.name.clone()));
    }
    let fps = output_fps(seq, opts);
    let mut engine = Engine::new(avatar)?;
    let total = engine.timeline(seq)?.sample_times(fps)?.count();
    let mut r = renderer(avatar, opts)?;
    let sink = open_sink(output, fps, opts.png_frame)?;
    let poses = engine.poses(seq, fps, opts.interpolation)?;
    let frames = render_to_sink(&mut r, poses, total, sink, progress)?;
    Ok(PlaySummary { frames, fps })
}

/// Play two sequences side by side (A left, B right) with the output frame number drawn;
/// the shorter one holds its last pose. Both use `a`'s frame rate unless `opts.fps` is set.
pub fn play_compare(
    avatar: &Avatar,
    a: &FapSequence,
    b: &FapSequence,
    output: &OutputKind,
    opts: &PlayOptions,
    progress: Progress<'_>,
) -> Result<PlaySummary, PlayError> {
    for s in [a, b] {
        if s.frames.is_empty() {
            return Err(PlayError::Empty(s.name.clone()));
        }
    }
    let fps = output_fps(a, opts);
    let (mut ea, mut eb) = (Engine::new(avatar)?, Engine::new(avatar)?);
    let na = ea.timeline(a)?.sample_times(fps)?.count();
    let nb = eb.timeline(b)?.sample_times(fps)?.count();
    let total = na.max(nb);
    let mut r = renderer(avatar, opts)?;
    let mut sink = open_sink(output, fps, opts.png_frame)?;
    let mut pa = ea.poses(a, fps, opts.interpolation)?;
    let mut pb = eb.poses(b, fps, opts.interpolation)?;
    let (mut last_a, mut last_b): (Option<RgbImage>, Option<RgbImage>) = (None, None);
    for i in 0..total {
        if let Some(p) = pa.next() {
            last_a = Some(r.render(&p));
        }
        if let Some(p) = pb.next() {
            last_b = Some(r.render(&p));
        }
        if let (Some(ia), Some(ib)) = (&last_a, &last_b) {
            sink.push(&side_by_side(ia, ib, i as u32))?;
        }
        progress(i + 1, total);
    }
    sink.finish()?;
    Ok(PlaySummary { frames: total, fps })
}

/// One pose, one picture.
pub fn render_frame(avatar: &Avatar, frame: &FapFrame, opts: &PlayOptions) -> Result<RgbImage, PlayError> {
    let mut engine = Engine::new(avatar)?;
    let pose = engine.pose(frame);
    Ok(renderer(avatar, opts)?.render(&pose))
}

/// The poses of a sequence at `fps` (None = its own rate) with their times, for exporters.
pub fn timed_poses(
    avatar: &Avatar,
    seq: &FapSequence,
    fps: Option<f64>,
    interpolation: Interpolation,
    progress: Progress<'_>,
) -> Result<Vec<TimedPose>, PlayError> {
    if seq.frames.is_empty() {
        return Err(PlayError::Empty(seq.name.clone()));
    }
    let fps = fps.unwrap_or(seq.frame_rate);
    let mut engine = Engine::new(avatar)?;
    let times: Vec<f64> = engine.timeline(seq)?.sample_times(fps)?.collect();
    let total = times.len();
    let mut out = Vec::with_capacity(total);
    for (i, (t, pose)) in times.iter().zip(engine.poses(seq, fps, interpolation)?).enumerate() {
        out.push(TimedPose { time: *t as f32, pose });
        progress(i + 1, total);
    }
    keep_increasing(&mut out);
    Ok(out)
}

/// f32 times can collide for very long streams at high rates: nudge each time that does not
/// exceed its predecessor to the next float up, so exporters see increasing keys.
pub(crate) fn keep_increasing(poses: &mut [TimedPose]) {
    let mut previous: Option<f32> = None;
    for timed in poses {
        if let Some(p) = previous.filter(|p| timed.time <= *p) {
            // `p` is not NaN (the comparison held), so its bits are below u32::MAX.
            timed.time = f32::from_bits(p.to_bits() + 1);
        }
        previous = Some(timed.time);
    }
}

/// Two pictures of equal height side by side, separated by a 2-pixel bar, with labels
/// "A" and "B" and the frame number drawn in the top-left corner.
pub fn side_by_side(a: &RgbImage, b: &RgbImage, frame_number: u32) -> RgbImage {
    let gap = 2;
    let h = a.height().max(b.height());
    let mut out = RgbImage::from_pixel(a.width() + gap + b.width(), h, Rgb([0, 0, 0]));
    image::imageops::replace(&mut out, a, 0, 0);
    image::imageops::replace(&mut out, b, i64::from(a.width() + gap), 0);
    let scale = (h / 120).clamp(1, 6);
    let ink = Rgb([255, 255, 255]);
    let back = Rgb([0, 0, 0]);
    let pad = 2 * scale;
    font::draw_text(&mut out, pad, pad, &format!("F{frame_number}"), scale, ink, back);
    let label_y = h.saturating_sub((font::GLYPH_H + 2) * scale + pad);
    font::draw_text(&mut out, pad, label_y, "A", scale, ink, back);
    font::draw_text(&mut out, a.width() + gap + pad, label_y, "B", scale, ink, back);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_by_side_keeps_both_pictures() {
        let a = RgbImage::from_pixel(100, 80, Rgb([200, 0, 0]));
        let b = RgbImage::from_pixel(100, 80, Rgb([0, 0, 200]));
        let s = side_by_side(&a, &b, 42);
        assert_eq!(s.dimensions(), (202, 80));
        assert_eq!(s.get_pixel(50, 40), &Rgb([200, 0, 0]));
        assert_eq!(s.get_pixel(150, 40), &Rgb([0, 0, 200]));
        assert_eq!(s.get_pixel(101, 40), &Rgb([0, 0, 0]));
        // The label area in the corner has ink.
        assert!((0..20).any(|x| (0..10).any(|y| s.get_pixel(x, y) == &Rgb([255, 255, 255]))));
    }
}

//! Writing an animation's frames: to a video through ffmpeg (found at run time) with the
//! speech audio muxed in, or, when ffmpeg is absent or a folder is asked for, to a PNG
//! frame sequence with the audio beside it as WAV.
//!
//! Contract: frame i is rendered on worker i mod n (each redrawing only what changed since
//! its previous frame) while the calling thread streams frames to the encoder in order; the
//! bytes do not depend on the scheduling or the number of workers. Workers hand the encoder
//! BT.709 YUV 4:2:0 from a pool of buffers that catch up on the rectangles redrawn since
//! they were last used. Nothing here prints; progress goes to a callback.

use crate::character::{Character, Framing};
use crate::error::{Error, Result};
use oris_media::{Audio, FrameSequence, PixelFormat, VideoEncoder, VideoSpec, Yuv420};
use oris_render::{Camera, RenderOptions, Renderer, View};
use oris_speech::timeline::Animation;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

const VIDEO_EXTENSIONS: [&str; 4] = ["mp4", "mov", "mkv", "m4v"];

/// Whether `out` names a video file (by its extension, any case), not a folder of frames.
fn is_video_path(out: &Path) -> bool {
    out.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| VIDEO_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Extensions of other video formats: a path ending in one is refused, not taken for a
/// folder of frames of that name (oris writes H.264 and AAC into the containers above, or
/// PNG frames into a folder).
const OTHER_VIDEO_EXTENSIONS: [&str; 12] = [
    "avi", "webm", "gif", "wmv", "flv", "mpg", "mpeg", "ts", "ogv", "3gp", "mxf", "apng",
];

/// Whether the performance can be written to `out`: a video file (.mp4, .mov, .mkv, .m4v)
/// or a folder of PNG frames; an extension of another video or of an image format
/// (.png, .jpg, .tif, .webp, ...) is an error naming the path (`-o
/// out.avi` once made a folder of frames called out.avi).
pub fn check_output_path(out: &Path) -> Result<()> {
    let Some(ext) = out.extension().and_then(|e| e.to_str()) else {
        return Ok(());
    };
    let ext = ext.to_ascii_lowercase();
    let video = OTHER_VIDEO_EXTENSIONS.contains(&ext.as_str());
    let still = ext == "png" || crate::error::OTHER_IMAGE_EXTENSIONS.contains(&ext.as_str());
    if !(video || still) {
        return Ok(());
    }
    Err(Error::input(format!(
        "{}: oris writes the video as {} (H.264 and AAC), or PNG frames into a folder (a \
         name without an extension), not as .{ext}{}",
        out.display(),
        VIDEO_EXTENSIONS.map(|e| format!(".{e}")).join(", "),
        if video {
            "; convert it with ffmpeg"
        } else {
            "; `oris pose` renders one still"
        }
    )))
}

/// fps as a rational the encoder takes (integers exactly; 29.97 as 30000/1001).
pub fn fps_rational(fps: f64) -> (u32, u32) {
    if (fps - fps.round()).abs() < 1e-9 {
        (fps.round() as u32, 1)
    } else {
        ((fps * 1001.0).round() as u32, 1001)
    }
}

/// Where the time went (seconds; deformation and rendering summed over the workers).
#[derive(Clone, Copy, Default, Debug)]
pub struct Split {
    /// Evaluating poses into vertex positions.
    pub deform: f64,
    /// Rendering (and converting to YUV).
    pub render: f64,
    /// Waiting for the encoder or the PNG writer.
    pub encode: f64,
}

/// x264 settings.
#[derive(Clone, Debug)]
pub struct Quality {
    /// x264 preset (ultrafast .. veryslow): faster presets make larger files.
    pub preset: String,
    /// x264 quality, 0 (lossless) .. 51.
    pub crf: u8,
    /// `-x264-params` over the preset (empty for none).
    pub params: String,
}

impl Default for Quality {
    fn default() -> Quality {
        Quality {
            preset: "veryfast".into(),
            crf: oris_media::DEFAULT_CRF,
            params: oris_media::DEFAULT_X264_PARAMS.into(),
        }
    }
}

enum Encoder {
    // (boxed: the encoder's buffers make it far larger than a folder of frames)
    Video(Box<VideoEncoder>),
    Frames(FrameSequence),
}

/// How a performance is drawn: picture size, view, framing, anti-aliasing, x264 settings.
#[derive(Clone, Debug)]
pub struct VideoSettings {
    /// Pixels.
    pub width: u32,
    /// Pixels.
    pub height: u32,
    /// The camera's view.
    pub view: View,
    /// The whole face or the mouth.
    pub framing: Framing,
    /// Anti-aliasing samples per pixel along each axis (1..4).
    pub supersample: u32,
    /// x264 settings (videos only).
    pub quality: Quality,
}

impl Default for VideoSettings {
    fn default() -> VideoSettings {
        VideoSettings {
            width: 1280,
            height: 720,
            view: View::Front,
            framing: Framing::Face,
            supersample: 2,
            quality: Quality::default(),
        }
    }
}

/// The most anti-aliasing samples a frame may take (width x height x supersample²): 8K at 2x2.
pub const MAX_SAMPLES: u64 = 7680 * 4320 * 4;

impl VideoSettings {
    /// Refuse a picture size and supersampling that would not fit in memory.
    pub fn check(&self) -> Result<()> {
        let ss = self.supersample.clamp(1, 4) as u64;
        let samples = self.width as u64 * self.height as u64 * ss * ss;
        if self.width == 0 || self.height == 0 || samples > MAX_SAMPLES {
            return Err(Error::input(format!(
                "{}x{} with {ss}x{ss} supersampling is {samples} samples a frame; at most {MAX_SAMPLES} (8K at 2x2)",
                self.width, self.height
            )));
        }
        Ok(())
    }
}

/// What a video write did.
#[derive(Clone, Debug)]
pub struct VideoReport {
    /// The file (or PNG folder) written.
    pub output: PathBuf,
    /// Frames written.
    pub frames: usize,
    /// Render workers used.
    pub workers: usize,
    /// Where the time went.
    pub split: Split,
    /// ffmpeg was asked for but missing: PNG frames and a WAV went to `output` instead.
    pub ffmpeg_missing: bool,
}

/// The camera and render settings of a character's videos, made once and used for as many
/// animations as needed (one per stimulus of the perceptual test, say).
pub struct VideoJob<'a> {
    character: &'a Character,
    camera: Camera,
    ropts: RenderOptions,
    quality: Quality,
    cancel: Option<&'a AtomicBool>,
}

impl<'a> VideoJob<'a> {
    /// Frame the character's face as the settings say.
    pub fn new(character: &'a Character, settings: &VideoSettings) -> VideoJob<'a> {
        // (sizes are checked by `VideoSettings::check`)
        let camera = character.camera(
            settings.view,
            settings.width as f32 / settings.height as f32,
            settings.framing,
        );
        let ropts = RenderOptions {
            supersample: settings.supersample.clamp(1, 4),
            ..character.render_options(settings.width, settings.height)
        };
        VideoJob {
            character,
            camera,
            ropts,
            quality: settings.quality.clone(),
            cancel: None,
        }
    }

    /// Stop between frames, removing the unfinished output, once `flag` is set (by a
    /// signal handler, say): the write then fails with [`Error::Interrupted`].
    pub fn cancel_on(mut self, flag: &'a AtomicBool) -> VideoJob<'a> {
        self.cancel = Some(flag);
        self
    }

    /// Render `anim` to `out`: a video (.mp4, .mov, .mkv, .m4v) with `audio` muxed in, or a
    /// folder of PNG frames with the audio beside them as WAV (also when ffmpeg is missing).
    /// `progress` is called with the number of frames written so far.
    pub fn write(
        &self,
        out: &Path,
        anim: &Animation,
        audio: Option<(&Audio, &Path)>,
        progress: &mut dyn FnMut(usize),
    ) -> Result<VideoReport> {
        write(out, anim, self, audio, None, progress)
    }

    /// [`write`](Self::write) into an encoder started beforehand by [`start_early`] for the
    /// same output, settings, frame rate and audio path (one made for others is stopped
    /// and a matching one started).
    pub fn write_started(
        &self,
        out: &Path,
        anim: &Animation,
        audio: Option<(&Audio, &Path)>,
        started: VideoEncoder,
        progress: &mut dyn FnMut(usize),
    ) -> Result<VideoReport> {
        write(out, anim, self, audio, Some(started), progress)
    }
}

/// The encoder's spec for a video of these settings at `fps` with the audio at `audio`.
fn video_spec(w: u32, h: u32, fps: f64, quality: &Quality, audio: Option<&Path>) -> VideoSpec {
    let (num, den) = fps_rational(fps);
    let mut spec = VideoSpec::new(w, h, num, den);
    spec.preset = quality.preset.clone();
    spec.crf = quality.crf;
    spec.x264_params = quality.params.clone();
    spec.input = PixelFormat::Yuv420p;
    if let Some(a) = audio {
        spec = spec.with_audio(a);
    }
    spec
}

/// Starts ffmpeg for a video of `out` (with `settings`, at `fps`, the audio to be written
/// to `audio` at about `expected_rate` Hz) before the speech and the animation exist, so
/// that its start-up overlaps them ([`VideoEncoder::start_early`]); hand it to
/// [`VideoJob::write_started`] or [`crate::Video::started`]. `None` when `out` is not a
/// video or the encoder cannot start now: the write then starts one itself (and reports
/// why it cannot).
pub fn start_early(
    out: &Path,
    settings: &VideoSettings,
    fps: f64,
    audio: &Path,
    expected_rate: u32,
) -> Option<VideoEncoder> {
    if !is_video_path(out) || settings.check().is_err() || !(fps.is_finite() && fps > 0.0) {
        return None;
    }
    let spec = video_spec(
        settings.width,
        settings.height,
        fps,
        &settings.quality,
        Some(audio),
    );
    VideoEncoder::start_early(spec, out, expected_rate).ok()
}

fn write(
    out: &Path,
    anim: &Animation,
    job: &VideoJob,
    audio: Option<(&Audio, &Path)>,
    started: Option<VideoEncoder>,
    progress: &mut dyn FnMut(usize),
) -> Result<VideoReport> {
    let (face, rig, field) = (
        &job.character.face,
        &job.character.rig,
        &job.character.field,
    );
    let (camera, ropts, quality) = (&job.camera, &job.ropts, &job.quality);
    check_output_path(out)?;
    let audio_path = audio.map(|(_, p)| p);
    let audio = audio.map(|(a, _)| a);
    let mut ffmpeg_missing = false;
    let wants_video = is_video_path(out);
    let (w, h) = (ropts.width, ropts.height);
    let mut encoder = if wants_video {
        let spec = video_spec(w, h, anim.fps, quality, audio_path);
        // an encoder started early for this very video, or a fresh one
        let start = match started {
            Some(e) if e.spec() == &spec && e.output() == out => Ok(e),
            other => {
                drop(other); // stops an early ffmpeg made for another video
                VideoEncoder::start(spec, out)
            }
        };
        match start {
            Ok(enc) => Encoder::Video(Box::new(enc)),
            Err(oris_media::MediaError::FfmpegMissing { .. }) => {
                ffmpeg_missing = true;
                Encoder::Frames(FrameSequence::create(&frames_dir(out), w, h)?)
            }
            // a setting the user gave (size, crf, preset, x264 options) is refused
            Err(oris_media::MediaError::Invalid(m)) => return Err(Error::Input(m)),
            Err(e) => return Err(e.into()),
        }
    } else {
        Encoder::Frames(FrameSequence::create(out, w, h)?)
    };
    let to_yuv = matches!(encoder, Encoder::Video(_));
    let mut split = Split::default();
    // Frames are rendered by one worker per core (frame i by worker i % n) while this thread
    // hands them to the encoder in order; each frame depends only on its pose, so the output
    // is the same whatever the scheduling.
    let workers = oris_mesh::threads().clamp(1, 8);
    let frames = anim.poses.len();
    let mut result: Result<()> = Ok(());
    std::thread::scope(|scope| {
        let mut receivers = Vec::new();
        let mut recycle = Vec::new();
        for k in 0..workers {
            let (tx, rx) = std::sync::mpsc::sync_channel::<(Frame, f64, f64)>(2);
            receivers.push(rx);
            // Written frames go back to their worker: buffers are reused (no fresh pages,
            // and a YUV frame only catches up on what was redrawn since it was sent).
            let (back, spare) = std::sync::mpsc::channel::<Frame>();
            recycle.push(back);
            scope.spawn(move || {
                let mut positions = Vec::new();
                // Each worker draws every n-th frame, redrawing only what changed since
                // its previous one (the bytes are those of a full render).
                let mut renderer = Renderer::new();
                let mut yuv = YuvFrames::new(w, h);
                for i in (k..frames).step_by(workers) {
                    let t0 = Instant::now();
                    field.evaluate_into(rig, &anim.poses[i], &mut positions);
                    let t1 = Instant::now();
                    renderer.render_next(&face.mesh, &positions, camera, ropts);
                    let rgb = renderer.last_frame();
                    let frame = if to_yuv {
                        // The encoder takes YUV 4:2:0, converted where frames were redrawn.
                        match yuv.next(&spare, rgb, renderer.redrawn()) {
                            Some(f) => f,
                            None => return, // the writer stopped on an error
                        }
                    } else {
                        let mut bytes = match spare.try_recv() {
                            Ok(Frame::Rgb(b)) => b,
                            _ => Vec::new(),
                        };
                        bytes.clear();
                        bytes.extend_from_slice(rgb);
                        Frame::Rgb(bytes)
                    };
                    if tx
                        .send((frame, (t1 - t0).as_secs_f64(), t1.elapsed().as_secs_f64()))
                        .is_err()
                    {
                        return; // the writer stopped on an error
                    }
                }
            });
        }
        for i in 0..frames {
            if job.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                result = Err(Error::Interrupted);
                break;
            }
            let Ok((frame, d, r)) = receivers[i % workers].recv() else {
                break;
            };
            split.deform += d;
            split.render += r;
            let t = Instant::now();
            // the encoder's pipe takes the frame's pages and gives back a frame ffmpeg has
            // read (this one, or the one before when the pages were spliced)
            let pushed = match &mut encoder {
                Encoder::Video(e) => e.push_spliced(Owned(frame, i % workers)),
                Encoder::Frames(f) => f
                    .push_frame(frame.bytes())
                    .map(|()| Some(Owned(frame, i % workers))),
            };
            split.encode += t.elapsed().as_secs_f64();
            match pushed {
                Err(e) => {
                    result = Err(e.into());
                    break;
                }
                Ok(Some(Owned(back, k))) => {
                    let _ = recycle[k].send(back); // the worker may have finished
                }
                Ok(None) => {}
            }
            progress(i + 1);
        }
        drop(receivers);
    });
    result?;
    let t = Instant::now();
    let done = match encoder {
        Encoder::Video(e) => e.finish()?.output,
        Encoder::Frames(f) => {
            let dir = f.dir().to_path_buf();
            f.finish(audio)?;
            dir
        }
    };
    split.encode += t.elapsed().as_secs_f64();
    Ok(VideoReport {
        output: done,
        frames,
        workers,
        split,
        ffmpeg_missing,
    })
}

/// A frame on its way to the sink: RGB for PNG frames, YUV 4:2:0 for the encoder (with
/// the number of the worker's frame it holds).
enum Frame {
    Rgb(Vec<u8>),
    Yuv(Yuv420, usize),
}

/// A frame and the worker whose buffer it is, on its way to the encoder and back.
struct Owned(Frame, usize);

impl AsRef<[u8]> for Owned {
    fn as_ref(&self) -> &[u8] {
        self.0.bytes()
    }
}

impl Frame {
    fn bytes(&self) -> &[u8] {
        match self {
            Frame::Rgb(b) => b,
            Frame::Yuv(y, _) => y.as_bytes(),
        }
    }
}

/// A worker's YUV frames: at most `POOL` buffers in flight; one that comes back holding an
/// older frame of this worker is brought up to date by converting the rectangles redrawn
/// since (merged where their rows overlap), the rest of it being unchanged.
struct YuvFrames {
    w: u32,
    h: u32,
    made: usize,
    /// This worker's frames so far, and the rectangles the last few redrew.
    count: usize,
    history: std::collections::VecDeque<Vec<[u32; 4]>>,
}

impl YuvFrames {
    const POOL: usize = 3;
    const HISTORY: usize = 4;

    fn new(w: u32, h: u32) -> YuvFrames {
        YuvFrames {
            w,
            h,
            made: 0,
            count: 0,
            history: Default::default(),
        }
    }

    /// The next frame (RGB `rgb`, redrawn in `rects` since this worker's last) in YUV;
    /// `None` when the writer has stopped.
    fn next(
        &mut self,
        spare: &std::sync::mpsc::Receiver<Frame>,
        rgb: &[u8],
        rects: Vec<[u32; 4]>,
    ) -> Option<Frame> {
        self.count += 1;
        self.history.push_back(rects);
        if self.history.len() > Self::HISTORY {
            self.history.pop_front();
        }
        let back = match spare.try_recv() {
            Ok(f) => Some(f),
            Err(_) if self.made < Self::POOL => None,
            Err(_) => Some(spare.recv().ok()?),
        };
        let (mut yuv, held) = match back {
            Some(Frame::Yuv(y, held)) => (y, Some(held)),
            _ => {
                self.made += 1;
                (Yuv420::new(self.w, self.h), None)
            }
        };
        let behind = held.map_or(usize::MAX, |h| self.count - h);
        if behind > self.history.len() {
            yuv.update(rgb, [0, 0, self.w, self.h]);
        } else {
            let start = self.history.len() - behind;
            let mut rects: Vec<[u32; 4]> =
                self.history.iter().skip(start).flatten().copied().collect();
            rects.sort_unstable_by_key(|r| r[1]);
            let mut merged: Vec<[u32; 4]> = Vec::new();
            for r in rects {
                match merged.last_mut() {
                    Some(m) if r[1] < m[3] => {
                        *m = [m[0].min(r[0]), m[1], m[2].max(r[2]), m[3].max(r[3])];
                    }
                    _ => merged.push(r),
                }
            }
            for r in merged {
                yuv.update(rgb, r);
            }
        }
        Some(Frame::Yuv(yuv, self.count))
    }
}

fn frames_dir(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("animation");
    out.with_file_name(format!("{stem}_frames"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frames that change in a moving rectangle, converted through a pool whose buffers
    /// come back late, early or never: every frame's YUV equals a full conversion.
    #[test]
    fn pooled_yuv_frames_equal_full_conversions() {
        let (w, h) = (64u32, 40u32);
        let mut rgb = vec![90u8; (w * h * 3) as usize];
        let mut pool = YuvFrames::new(w, h);
        let (back, spare) = std::sync::mpsc::channel::<Frame>();
        let mut in_flight = std::collections::VecDeque::new();
        for f in 0..40u32 {
            // this frame redraws a 9 x 7 rectangle that wanders (and sometimes two)
            let mut rects = vec![[
                (f * 5) % 50,
                (f * 3) % 30,
                (f * 5) % 50 + 9,
                (f * 3) % 30 + 7,
            ]];
            if f % 7 == 3 {
                rects.push([1, 33, 63, 40]);
            }
            for r in &rects {
                for y in r[1]..r[3] {
                    for x in r[0]..r[2] {
                        let i = ((y * w + x) * 3) as usize;
                        rgb[i..i + 3].copy_from_slice(&[
                            (f * 37) as u8,
                            (x * 4) as u8,
                            (y * 6) as u8,
                        ]);
                    }
                }
            }
            let frame = pool.next(&spare, &rgb, rects).unwrap();
            assert_eq!(
                frame.bytes(),
                Yuv420::from_rgb(&rgb, w, h).as_bytes(),
                "frame {f}"
            );
            in_flight.push_back(frame);
            // the writer returns buffers in order, at once or up to two frames later (a
            // third buffer in flight would make the next call wait for the writer)
            while in_flight.len() > f as usize % 3 {
                back.send(in_flight.pop_front().unwrap()).unwrap();
            }
        }
        assert!(pool.made <= YuvFrames::POOL);
    }
}

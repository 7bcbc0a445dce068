//! `oris animate` and `oris demo`: a transcription (and audio) in, talking video, muscle
//! curves and the lip-trajectory plot out.

use crate::curves;
use crate::face_args::{parse_size, write_png, FaceArgs};
use crate::input_error;
use crate::plot;
use crate::pose_cmd::{framed_camera, parse_view};
use crate::posture_args::{Library as PostureLibrary, LibraryArgs};
use anyhow::{Context, Result};
use clap::Args;
use oris_speech::expression::Posture;
use oris_face::measure::measure;
use oris_speech::phoneme::{Alphabet, Alphabets, Inventory};
use oris_speech::speech::{resolve_phones, Label, Phone};
use oris_speech::timeline::{
    animate, Animation, AnimationOptions, Coarticulation, EmotionTrack, EyeOptions, Library, Mode,
};
use oris_speech::viseme::BlendMode;
use oris_face::{Face, PoseField, Rig};
use oris_render::RenderOptions;
use std::path::{Path, PathBuf};

pub const DEMO_TRANSCRIPT: &str = include_str!("../assets/demo_one_five_zero_zero_six.json");

#[derive(Args)]
pub struct AnimateArgs {
    /// The time-aligned transcription (TextGrid, HTK .lab, TIMIT .phn, Audacity, Rhubarb, pocketsphinx/Gentle JSON, native JSON/TOML, ...).
    #[arg(long, short = 't')]
    pub transcript: PathBuf,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args)]
pub struct DemoArgs {
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args)]
pub struct CommonArgs {
    /// The speech audio (WAV, FLAC, OGG, MP3): sets the duration and is muxed into the video.
    #[arg(long, short = 'a')]
    pub audio: Option<PathBuf>,
    /// Force the transcription format (see oris-transcript's README for names).
    #[arg(long)]
    pub format: Option<String>,
    /// The phone alphabet of the transcription (default: detected).
    #[arg(long)]
    pub alphabet: Option<String>,
    /// An emotion track, NAME[:WEIGHT][@START-END[/ONSET[/OFFSET]]] (repeatable, may overlap;
    /// seconds; ramps default to 0.25 s; without @ the whole utterance).
    #[arg(
        long = "emotion",
        short = 'e',
        value_name = "NAME[:W][@S-E[/ON[/OFF]]]"
    )]
    pub emotions: Vec<String>,
    /// An action-unit track, e.g. "1+2:0.5" or "12:0.6@1-2/0.2" (repeatable).
    #[arg(long = "au", value_name = "AUS[@S-E[/ON[/OFF]]]")]
    pub aus: Vec<String>,
    /// Emotion tracks from a TOML file of [[track]] tables (emotion or aus, weight, start, end, onset, offset).
    #[arg(long = "emotion-tracks", value_name = "FILE")]
    pub emotion_tracks: Option<PathBuf>,
    /// linear, coarticulated (default) or dynamic.
    #[arg(long, default_value = "coarticulated")]
    pub mode: String,
    /// speech-aware (default) or weighted.
    #[arg(long, default_value = "speech-aware")]
    pub blend: String,
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Seconds, when there is no audio (default: the end of the transcription).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed of the blinks and saccades.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long)]
    pub no_blinks: bool,
    #[arg(long)]
    pub no_saccades: bool,
    /// Video (.mp4, .mov, .mkv) or a directory for PNG frames.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Muscle curves per frame (.csv or .json).
    #[arg(long)]
    pub curves: Option<PathBuf>,
    /// Lip trajectory plot (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    #[arg(long, default_value = "front")]
    pub view: String,
    #[arg(long, default_value = "face")]
    pub frame: String,
    /// Anti-aliasing samples per pixel along each axis.
    #[arg(long, default_value_t = 2)]
    pub supersample: u32,
    /// x264 preset (ultrafast .. veryslow): faster presets make larger files.
    #[arg(long, default_value = "veryfast")]
    pub preset: String,
    /// x264 quality, 0 (lossless) .. 51; 18-23 look clean.
    #[arg(long, default_value_t = 20)]
    pub crf: u8,
    /// More x264 options over the preset, `key=value:key=value` ("" for none). The
    /// default (full-pixel diamond motion search, no 8x8 transform, no weighted
    /// prediction) encodes a rendered face 30% faster for files about 15% larger.
    #[arg(long, default_value = oris_media::DEFAULT_X264_PARAMS)]
    pub x264_params: String,
    /// No progress bar or messages.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    #[command(flatten)]
    pub library: LibraryArgs,
    #[command(flatten)]
    pub face: FaceArgs,
}

/// Parse a track's time span "S-E[/ONSET[/OFFSET]]" (seconds); None: the whole utterance.
fn span(spec: &str, text: Option<&str>) -> Result<(f64, f64, f64, f64)> {
    let Some(text) = text else {
        return Ok((0.0, f64::INFINITY, 0.0, 0.0));
    };
    let bad = |what: &str| {
        input_error(format!(
            "'{spec}': {what} (expected @START-END[/ONSET[/OFFSET]] in seconds)"
        ))
    };
    let mut parts = text.split('/');
    let (a, b) = parts
        .next()
        .unwrap_or("")
        .split_once('-')
        .ok_or_else(|| bad("no START-END"))?;
    let num = |v: &str, what: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x >= 0.0)
            .ok_or_else(|| bad(&format!("bad {what} '{v}'")))
    };
    let (a, b) = (num(a, "start")?, num(b, "end")?);
    if b <= a {
        return Err(bad("END must be after START"));
    }
    let default_ramp = 0.25f64.min((b - a) / 3.0);
    let onset = parts
        .next()
        .map(|v| num(v, "onset"))
        .transpose()?
        .unwrap_or(default_ramp);
    let offset = parts
        .next()
        .map(|v| num(v, "offset"))
        .transpose()?
        .unwrap_or(onset);
    if onset + offset > b - a + 1e-9 {
        return Err(bad("onset + offset is longer than the track"));
    }
    Ok((a, b, onset, offset))
}

/// An emotion track NAME[:WEIGHT][@S-E[/ON[/OFF]]].
fn emotion_track(spec: &str, lib: &PostureLibrary) -> Result<EmotionTrack> {
    let (head, when) = match spec.split_once('@') {
        Some((h, s)) => (h, Some(s)),
        None => (spec, None),
    };
    let (name, weight) = match head.split_once(':') {
        Some((n, w)) => (
            n,
            w.parse::<f32>()
                .map_err(|_| input_error(format!("--emotion '{spec}': '{w}' is not a weight")))?,
        ),
        None => (head, 1.0),
    };
    if !(0.0..=1.0).contains(&weight) {
        return Err(input_error(format!(
            "--emotion '{spec}': weight must be 0 to 1"
        )));
    }
    let posture = lib
        .expressions
        .emotion(name, 1.0)
        .map_err(|e| input_error(format!("--emotion '{spec}': {e}")))?;
    let (start, end, onset, offset) = span(spec, when)?;
    Ok(EmotionTrack {
        posture,
        weight,
        start,
        end,
        onset,
        offset,
    })
}

/// An action-unit track AUS[@S-E[/ON[/OFF]]], e.g. "1+2:0.6@0.5-1.5".
fn au_track(spec: &str, lib: &PostureLibrary) -> Result<EmotionTrack> {
    let (aus, when) = match spec.split_once('@') {
        Some((h, s)) => (h, Some(s)),
        None => (spec, None),
    };
    let posture: Posture = lib
        .expressions
        .parse_aus(aus)
        .map_err(|e| input_error(format!("--au '{spec}': {e}")))?;
    let (start, end, onset, offset) = span(spec, when)?;
    Ok(EmotionTrack {
        posture,
        weight: 1.0,
        start,
        end,
        onset,
        offset,
    })
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackSpec {
    #[serde(default)]
    emotion: Option<String>,
    #[serde(default)]
    aus: Option<String>,
    #[serde(default = "one")]
    weight: f32,
    #[serde(default)]
    start: f64,
    #[serde(default)]
    end: Option<f64>,
    #[serde(default)]
    onset: f64,
    #[serde(default)]
    offset: f64,
}

fn one() -> f32 {
    1.0
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackFile {
    track: Vec<TrackSpec>,
}

/// Emotion tracks from a TOML file of `[[track]]` tables (emotion or aus, weight, start, end,
/// onset, offset; seconds).
fn track_file(path: &Path, lib: &PostureLibrary) -> Result<Vec<EmotionTrack>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("{}: cannot read: {e}", path.display())))?;
    let name = path.display().to_string();
    let f: TrackFile = toml::from_str(&text).map_err(|e| {
        input_error(format!(
            "{name}: {}",
            oris_face::datafile::toml_message(&text, &e)
        ))
    })?;
    f.track
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let what = format!("{name}: track {}", i + 1);
            let mut posture = Posture::default();
            if let Some(e) = &t.emotion {
                posture.add_posture(
                    &lib.expressions
                        .emotion(e, 1.0)
                        .map_err(|r| input_error(format!("{what}: {r}")))?,
                );
            }
            if let Some(a) = &t.aus {
                posture.add_posture(
                    &lib.expressions
                        .parse_aus(a)
                        .map_err(|r| input_error(format!("{what}: {r}")))?,
                );
            }
            let end = t.end.unwrap_or(f64::INFINITY);
            if t.emotion.is_none() && t.aus.is_none() {
                return Err(input_error(format!("{what}: give `emotion` or `aus`")));
            }
            // (written so that NaN fails every test)
            let ordered = t.start >= 0.0 && end > t.start;
            if !(0.0..=1.0).contains(&t.weight) || !ordered || t.onset < 0.0 || t.offset < 0.0 {
                return Err(input_error(format!(
                    "{what}: need weight 0..1, 0 <= start < end, onset and offset >= 0"
                )));
            }
            Ok(EmotionTrack {
                posture,
                weight: t.weight,
                start: t.start,
                end,
                onset: t.onset,
                offset: t.offset,
            })
        })
        .collect()
}

fn labels_of(
    bytes: &[u8],
    name: &str,
    format: Option<&str>,
) -> Result<(Vec<Label>, Option<Alphabet>, f64)> {
    let mut opts = oris_transcript::ParseOptions::default();
    if let Some(f) = format {
        opts.format = Some(
            oris_transcript::Format::from_name(f)
                .ok_or_else(|| input_error(format!("unknown --format '{f}'")))?,
        );
    }
    let t = oris_transcript::parse(bytes, name, &opts).map_err(|e| input_error(e.to_string()))?;
    let tier = t
        .phone_tier()
        .ok_or_else(|| input_error(format!("{name}: no phone tier found")))?;
    let hint = match tier.kind {
        oris_transcript::TierKind::MouthShapes => Some(Alphabet::Rhubarb),
        _ => t.alphabet.as_deref().and_then(|a| a.parse().ok()),
    };
    let end = tier.segments.iter().map(|s| s.end).fold(0.0, f64::max);
    let labels = tier
        .segments
        .iter()
        .map(|s| Label {
            start: s.start,
            end: s.end,
            text: s.label.clone(),
            location: format!("{name}:{}", s.line),
        })
        .collect();
    Ok((labels, hint, end))
}

pub fn run_animate(a: AnimateArgs) -> Result<()> {
    let bytes = std::fs::read(&a.transcript)
        .map_err(|e| input_error(format!("{}: cannot read: {e}", a.transcript.display())))?;
    run(
        &bytes,
        &a.transcript.display().to_string(),
        a.common,
        "animation.mp4",
    )
}

pub fn run_demo(a: DemoArgs) -> Result<()> {
    let mut c = a.common;
    if c.emotions.is_empty() && c.aus.is_empty() {
        c.emotions.push("happiness:0.7".into());
    }
    if c.plot.is_none() && c.output.is_none() && c.curves.is_none() {
        // with no outputs named: the video (frames without ffmpeg) and the lip plot
        c.output = Some("demo.mp4".into());
        c.plot = Some("demo_lips.svg".into());
    }
    run(
        DEMO_TRANSCRIPT.as_bytes(),
        "<embedded demo: one five zero zero six>",
        c,
        "demo.mp4",
    )
}

fn run(bytes: &[u8], name: &str, c: CommonArgs, default_output: &str) -> Result<()> {
    let view = parse_view(&c.view)?;
    let mode: Mode = c.mode.parse().map_err(input_error)?;
    let blend: BlendMode = c.blend.parse().map_err(input_error)?;
    let (face, rig) = c.face.load()?;
    let lib = c.library.load(&rig)?;
    let audio = match &c.audio {
        Some(p) => Some(oris_media::read_audio(p).map_err(|e| input_error(e.to_string()))?),
        None => None,
    };
    let (labels, hint, end) = labels_of(bytes, name, c.format.as_deref())?;
    let alphabet = match &c.alphabet {
        Some(s) => Some(
            s.parse::<Alphabet>()
                .map_err(|e| input_error(format!("--alphabet: {e}")))?,
        ),
        None => hint,
    };
    let duration = match (&audio, c.duration) {
        (Some(au), _) => au.duration(),
        (None, Some(d)) if d.is_finite() && d > 0.0 => d,
        (None, Some(d)) => return Err(input_error(format!("--duration {d} must be positive"))),
        (None, None) => end,
    };
    let inventory = Inventory::dectalk();
    let (phones, used) = resolve_phones(
        &labels,
        alphabet,
        Alphabets::dectalk(),
        inventory,
        Some(duration),
    )
    .map_err(|e| input_error(e.to_string()))?;
    let mut tracks: Vec<EmotionTrack> = c
        .emotions
        .iter()
        .map(|s| emotion_track(s, &lib))
        .collect::<Result<_>>()?;
    for au in &c.aus {
        tracks.push(au_track(au, &lib)?);
    }
    if let Some(p) = &c.emotion_tracks {
        tracks.extend(track_file(p, &lib)?);
    }
    let co = Coarticulation::embedded();
    let tl = Library {
        visemes: &lib.visemes,
        rules: &lib.rules,
        inventory,
        coarticulation: &co,
    };
    let eyes = EyeOptions {
        blinks: !c.no_blinks,
        saccades: !c.no_saccades,
        ..EyeOptions::default()
    };
    let opts = AnimationOptions {
        fps: c.fps,
        duration,
        mode,
        blend,
        eyes,
        seed: c.seed,
    };
    let anim = animate(&rig, &tl, &phones, &tracks, &opts).map_err(input_error)?;
    if !c.quiet {
        eprintln!(
            "oris: {name}: {} phones ({}), {:.2} s, {} frames at {} fps, {} mode",
            phones.len(),
            used,
            duration,
            anim.poses.len(),
            c.fps,
            c.mode
        );
    }
    if let Some(p) = &c.curves {
        let text = match p.extension().and_then(|e| e.to_str()) {
            Some("json") => curves::json(&rig, &anim),
            Some("csv") => curves::csv(&rig, &anim),
            _ => {
                return Err(input_error(format!(
                    "{}: --curves must end in .csv or .json",
                    p.display()
                )))
            }
        };
        curves::write_atomic(p, &text)?;
    }
    let field = PoseField::new(&face, &rig);
    if let Some(p) = &c.plot {
        write_plot(p, &face, &rig, &field, &anim, &phones, duration, name)?;
    }
    let output = match (&c.output, &c.curves, &c.plot) {
        (Some(o), _, _) => Some(o.clone()),
        (None, None, None) => Some(PathBuf::from(default_output)),
        _ => None,
    };
    if let Some(out) = output {
        let camera = framed_camera(&face, view, c.size.0 as f32 / c.size.1 as f32, &c.frame)?;
        let ropts = RenderOptions {
            supersample: c.supersample.clamp(1, 4),
            ..RenderOptions::new(c.size.0, c.size.1)
        };
        let job = crate::video::Job {
            face: &face,
            rig: &rig,
            field: &field,
            camera: &camera,
            ropts: &ropts,
            audio: audio.as_ref(),
            audio_path: c.audio.as_deref(),
            quiet: c.quiet,
            quality: crate::video::Quality {
                preset: c.preset.clone(),
                crf: c.crf,
                params: c.x264_params.clone(),
            },
        };
        crate::video::write(&out, &anim, &job)?;
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn write_plot(
    path: &Path,
    face: &Face,
    rig: &Rig,
    field: &PoseField,
    anim: &Animation,
    phones: &[Phone],
    duration: f64,
    name: &str,
) -> Result<()> {
    let mut track = plot::LipTrack {
        times: anim.times.clone(),
        opening: vec![],
        width: vec![],
        phones: vec![],
        duration,
    };
    let mut buf = Vec::new();
    for p in &anim.poses {
        field.evaluate_into(rig, p, &mut buf);
        let m = measure(face, rig, &buf);
        track.opening.push(m.lip_opening);
        track.width.push(m.lip_width);
    }
    track.phones = phones
        .iter()
        .filter(|p| p.code != "_")
        .map(|p| (p.start, p.end, p.code.clone()))
        .collect();
    let short = Path::new(name)
        .file_name()
        .and_then(|f| f.to_str())
        .unwrap_or(name);
    let title = format!("oris: lip trajectory of {short}");
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => curves::write_atomic(path, &plot::svg(&track, &title)),
        Some("png") => write_png(&plot::png(&track, &title), path),
        _ => Err(input_error(format!(
            "{}: --plot must end in .svg or .png",
            path.display()
        ))),
    }
    .with_context(|| "writing the plot")
}

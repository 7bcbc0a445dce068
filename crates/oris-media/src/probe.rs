//! What `ffprobe` says about a media file, parsed from its JSON output.
//!
//! Contract: runs the `ffprobe` found by [`crate::tools`] on one file and gives its
//! container and streams ([`Probe`]) as plain values; it never decodes media itself.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Deserialize;

use crate::tools::{locate, FFMPEG_ENV, FFPROBE_ENV};
use crate::MediaError;

/// The container and its streams.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// The file probed.
    pub path: PathBuf,
    /// ffprobe's format name, e.g. "mov,mp4,m4a,3gp,3g2,mj2".
    pub format_name: String,
    /// Container duration in seconds.
    pub duration: Option<f64>,
    /// File size in bytes.
    pub size: Option<u64>,
    /// Every stream, in file order.
    pub streams: Vec<StreamInfo>,
}

/// One stream of a [`Probe`].
#[derive(Debug, Clone, PartialEq)]
pub struct StreamInfo {
    /// Stream index in the file.
    pub index: u32,
    /// "video", "audio", "subtitle", "data", ...
    pub codec_type: String,
    /// Codec short name, e.g. "h264", "aac".
    pub codec: String,
    /// Video width in pixels.
    pub width: Option<u32>,
    /// Video height in pixels.
    pub height: Option<u32>,
    /// Nominal frame rate as a fraction (`r_frame_rate`), when not 0/0.
    pub frame_rate: Option<(u32, u32)>,
    /// Frame (or, for audio, packet) count the container announces.
    pub frames: Option<u64>,
    /// First presentation time in seconds.
    pub start_time: Option<f64>,
    /// Stream duration in seconds.
    pub duration: Option<f64>,
    /// Audio sample rate.
    pub sample_rate: Option<u32>,
    /// Audio channel count.
    pub channels: Option<u16>,
}

impl StreamInfo {
    /// The frame rate as a number.
    pub fn fps(&self) -> Option<f64> {
        self.frame_rate.map(|(n, d)| n as f64 / d as f64)
    }
}

impl Probe {
    /// The first video stream.
    pub fn video(&self) -> Option<&StreamInfo> {
        self.streams.iter().find(|s| s.codec_type == "video")
    }

    /// The first audio stream.
    pub fn audio(&self) -> Option<&StreamInfo> {
        self.streams.iter().find(|s| s.codec_type == "audio")
    }
}

#[derive(Deserialize)]
struct RawProbe {
    #[serde(default)]
    streams: Vec<RawStream>,
    format: Option<RawFormat>,
}

#[derive(Deserialize)]
struct RawFormat {
    format_name: Option<String>,
    duration: Option<String>,
    size: Option<String>,
}

#[derive(Deserialize)]
struct RawStream {
    index: u32,
    codec_type: Option<String>,
    codec_name: Option<String>,
    width: Option<u32>,
    height: Option<u32>,
    r_frame_rate: Option<String>,
    nb_frames: Option<String>,
    start_time: Option<String>,
    duration: Option<String>,
    sample_rate: Option<String>,
    channels: Option<u16>,
}

/// Runs `ffprobe -show_format -show_streams` on `path`.
pub fn probe(path: &Path) -> Result<Probe, MediaError> {
    let ffprobe = locate(FFPROBE_ENV, "ffprobe", Some(FFMPEG_ENV))
        .map_err(|env_value| MediaError::FfprobeMissing { env_value })?;
    if !path.exists() {
        return Err(MediaError::io(
            path,
            "probe",
            std::io::ErrorKind::NotFound.into(),
        ));
    }
    let out = Command::new(&ffprobe)
        .args([
            "-v",
            "error",
            "-print_format",
            "json",
            "-show_format",
            "-show_streams",
        ])
        .arg(path)
        .output()
        .map_err(|e| MediaError::io(&ffprobe, "run", e))?;
    let tail = |bytes: &[u8]| {
        let text = String::from_utf8_lossy(bytes);
        let lines: Vec<&str> = text.lines().collect();
        lines[lines.len().saturating_sub(20)..].join("\n")
    };
    let fail = |reason: String, stderr: &[u8]| MediaError::Tool {
        program: "ffprobe",
        path: path.to_path_buf(),
        reason,
        stderr_tail: tail(stderr),
    };
    if !out.status.success() {
        return Err(fail(
            format!("ffprobe exited with {}", out.status),
            &out.stderr,
        ));
    }
    parse(path, &out.stdout).map_err(|reason| fail(reason, &out.stderr))
}

fn parse(path: &Path, json: &[u8]) -> Result<Probe, String> {
    let raw: RawProbe =
        serde_json::from_slice(json).map_err(|e| format!("unreadable JSON: {e}"))?;
    let format = raw.format.ok_or("no format section")?;
    let num = |s: &Option<String>| s.as_deref().and_then(|v| v.trim().parse::<f64>().ok());
    let streams = raw
        .streams
        .into_iter()
        .map(|s| StreamInfo {
            index: s.index,
            codec_type: s.codec_type.unwrap_or_default(),
            codec: s.codec_name.unwrap_or_default(),
            width: s.width,
            height: s.height,
            frame_rate: s.r_frame_rate.as_deref().and_then(fraction),
            frames: s.nb_frames.as_deref().and_then(|v| v.parse().ok()),
            start_time: num(&s.start_time),
            duration: num(&s.duration),
            sample_rate: s.sample_rate.as_deref().and_then(|v| v.parse().ok()),
            channels: s.channels,
        })
        .collect();
    Ok(Probe {
        path: path.to_path_buf(),
        format_name: format.format_name.unwrap_or_default(),
        duration: num(&format.duration),
        size: format.size.as_deref().and_then(|v| v.parse().ok()),
        streams,
    })
}

fn fraction(s: &str) -> Option<(u32, u32)> {
    let (n, d) = s.split_once('/')?;
    let (n, d) = (n.parse().ok()?, d.parse().ok()?);
    (n > 0 && d > 0).then_some((n, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_ffprobe_json() {
        let json = br#"{"streams":[
            {"index":0,"codec_name":"h264","codec_type":"video","width":64,"height":48,
             "r_frame_rate":"30/1","start_time":"0.000000","duration":"2.000000","nb_frames":"60"},
            {"index":1,"codec_name":"aac","codec_type":"audio","sample_rate":"48000","channels":1,
             "r_frame_rate":"0/0","start_time":"0.000000","duration":"1.194625","nb_frames":"57"}],
            "format":{"format_name":"mov,mp4,m4a,3gp,3g2,mj2","duration":"2.000000","size":"12345"}}"#;
        let p = parse(Path::new("x.mp4"), json).unwrap();
        let v = p.video().unwrap();
        assert_eq!(
            (v.codec.as_str(), v.width, v.height, v.frames),
            ("h264", Some(64), Some(48), Some(60))
        );
        assert_eq!(v.fps(), Some(30.0));
        let a = p.audio().unwrap();
        assert_eq!(
            (a.sample_rate, a.channels, a.frame_rate),
            (Some(48000), Some(1), None)
        );
        assert_eq!(a.duration, Some(1.194625));
        assert_eq!((p.duration, p.size), (Some(2.0), Some(12345)));
        assert!(parse(Path::new("x"), b"{not json")
            .unwrap_err()
            .contains("JSON"));
        assert!(parse(Path::new("x"), b"{\"streams\":[]}").is_err());
    }
}

//! Reading audio: containers detected from their first bytes, decoded with `symphonia`.
//!
//! Crate choice: `symphonia` 0.5 (pure Rust, no system libraries, so the product builds
//! anywhere) with default features off and only these on:
//! * `wav` + `pcm` — RIFF/WAVE with PCM 8/16/24/32-bit integer, 32/64-bit float and
//!   `WAVE_FORMAT_EXTENSIBLE` (hound would have covered WAV too, but not 64-bit float, and
//!   one decoding path for every format keeps the error handling in one place);
//! * `flac` — native FLAC streams;
//! * `ogg` + `vorbis` — OGG/Vorbis;
//! * `mp3` — MPEG-1/2 layer III, read with gapless trimming so the encoder delay and
//!   padding announced in the LAME/Xing header are removed;
//! * `isomp4` + `aac` — AAC-LC in MP4/M4A/MOV (phones' voice memos, oris's own videos),
//!   trimmed by the file's edit list ([`crate::mp4`]: symphonia 0.5 reads it but does not
//!   apply it, so the encoder's priming came first and every time was late by it).
//!
//! Left out on purpose: `mkv`, `alac`, `adpcm`, HE-AAC (no speech input of the project uses
//! them; they are refused with an error naming the container or codec). Symphonia 0.6
//! needs Rust 1.85, above the workspace's 1.80.
//!
//! Bad files never panic: the container is checked before decoding, a decode that stops
//! before the frame count the header announces is reported as truncated, and a panic
//! inside the decoder is caught and turned into [`MediaError::Decode`].

use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use symphonia::core::audio::SampleBuffer;
use symphonia::core::codecs::{DecoderOptions, CODEC_TYPE_NULL};
use symphonia::core::errors::Error as SymError;
use symphonia::core::formats::FormatOptions;
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::MetadataOptions;
use symphonia::core::probe::Hint;

use crate::MediaError;

/// Decoded audio: interleaved samples in `-1.0..=1.0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Audio {
    /// Frames per second.
    pub sample_rate: u32,
    /// Interleaved channels per frame.
    pub channels: u16,
    /// `frames * channels` samples, channel-interleaved, nominally in `-1.0..=1.0`.
    pub samples: Vec<f32>,
}

impl Audio {
    /// Number of frames (samples per channel).
    pub fn frames(&self) -> usize {
        if self.channels == 0 {
            0
        } else {
            self.samples.len() / self.channels as usize
        }
    }

    /// Length in seconds (`frames / sample_rate`; 0 for a zero rate).
    pub fn duration(&self) -> f64 {
        if self.sample_rate == 0 {
            0.0
        } else {
            self.frames() as f64 / self.sample_rate as f64
        }
    }

    /// The channels averaged into one.
    pub fn mono(&self) -> Vec<f32> {
        let ch = self.channels.max(1) as usize;
        if ch == 1 {
            return self.samples.clone();
        }
        self.samples
            .chunks_exact(ch)
            .map(|f| f.iter().sum::<f32>() / ch as f32)
            .collect()
    }
}

/// The audio containers [`read_audio`] recognises from content.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    /// RIFF/WAVE.
    Wav,
    /// Native FLAC (`fLaC`).
    Flac,
    /// OGG (Vorbis inside).
    Ogg,
    /// MPEG audio layer III, with or without an ID3v2 tag in front.
    Mp3,
    /// ISO base media (MP4, M4A, MOV: `ftyp` at byte 4) with AAC-LC audio: phones' voice
    /// memos, and oris's own videos.
    Mp4,
}

impl Container {
    /// Recognises the container from the first bytes of a file, whatever its name.
    /// `Err` carries a description of what was found instead.
    pub fn detect(bytes: &[u8]) -> Result<Container, String> {
        let at = |i: usize, m: &[u8]| bytes.len() >= i + m.len() && &bytes[i..i + m.len()] == m;
        if at(0, b"RIFF") && at(8, b"WAVE") {
            return Ok(Container::Wav);
        }
        if at(0, b"fLaC") {
            return Ok(Container::Flac);
        }
        if at(0, b"OggS") {
            if bytes.windows(8).take(512).any(|w| w == b"OpusHead") {
                return Err(
                    "OGG/Opus (no Opus decoder is built in; convert to WAV/FLAC/Vorbis)".into(),
                );
            }
            return Ok(Container::Ogg);
        }
        if at(0, b"ID3") || is_mpeg_audio_sync(bytes) {
            return Ok(Container::Mp3);
        }
        if at(4, b"ftyp") {
            return Ok(Container::Mp4);
        }
        let what = if at(0, b"RF64") || at(0, b"BW64") {
            "RF64/BW64 (64-bit WAV)"
        } else if at(0, b"RIFX") {
            "big-endian RIFX WAV"
        } else if at(0, b"RIFF") {
            "a RIFF file that is not WAVE"
        } else if at(0, b"FORM") {
            "AIFF"
        } else if at(0, &[0x1A, 0x45, 0xDF, 0xA3]) {
            "Matroska/WebM"
        } else if bytes.len() < 4 {
            "too few bytes for any header"
        } else {
            "no known audio header (raw PCM needs read_raw_pcm)"
        };
        Err(format!(
            "{what}; expected WAV, FLAC, OGG/Vorbis, MP3 or MP4/M4A (AAC)"
        ))
    }

    fn extension(self) -> &'static str {
        match self {
            Container::Wav => "wav",
            Container::Flac => "flac",
            Container::Ogg => "ogg",
            Container::Mp3 => "mp3",
            Container::Mp4 => "m4a",
        }
    }
}

fn is_mpeg_audio_sync(b: &[u8]) -> bool {
    // 11 sync bits, a valid version, layer III, a bitrate index that is neither free nor bad.
    b.len() >= 4
        && b[0] == 0xFF
        && b[1] & 0xE0 == 0xE0
        && b[1] & 0x18 != 0x08
        && b[1] & 0x06 == 0x02
        && b[2] & 0xF0 != 0xF0
        && b[2] & 0x0C != 0x0C
}

/// Reads and decodes a whole audio file; the container is detected from its content. The
/// file is decoded as it is read (only its samples are held, not its bytes too), and a path
/// that is no regular file (a FIFO, `/dev/zero`) is refused before it is opened.
pub fn read_audio(path: &Path) -> Result<Audio, MediaError> {
    collected(|sink| decode_file(path, Some(MAX_SAMPLE_VALUES), sink))
}

/// The whole of a decoding that gives its samples to a sink, held as one [`Audio`].
fn collected(
    decoding: impl FnOnce(&mut AudioSink) -> Result<AudioInfo, MediaError>,
) -> Result<Audio, MediaError> {
    let mut samples: Vec<f32> = Vec::new();
    let info = decoding(&mut |chunk, _, _| {
        samples.extend_from_slice(chunk);
        Ok(())
    })?;
    Ok(Audio {
        sample_rate: info.sample_rate,
        channels: info.channels,
        samples,
    })
}

/// A FIFO, device or socket at `path` is refused: opening a FIFO blocks until someone
/// writes to it, and `/dev/zero` never ends. Other paths (folders, missing files) fail
/// when opened, with the system's reason.
fn check_regular(path: &Path) -> Result<(), MediaError> {
    match crate::special_file(path) {
        None => Ok(()),
        Some(kind) => Err(MediaError::NotAFile {
            path: path.into(),
            kind,
        }),
    }
}

/// Decodes a whole audio file's bytes (`path` names it in messages); the container is
/// detected from the content.
pub fn decode_audio(bytes: Vec<u8>, path: &Path) -> Result<Audio, MediaError> {
    if bytes.is_empty() {
        return Err(MediaError::Empty {
            path: path.into(),
            detail: "the file has 0 bytes".into(),
        });
    }
    let container = checked_container(&bytes, path)?;
    let edit = match container {
        Container::Mp4 => mp4_edit(&mut Cursor::new(&bytes), path)?,
        _ => None,
    };
    let mss = MediaSourceStream::new(Box::new(Cursor::new(bytes)), Default::default());
    collected(|sink| {
        guarded(path, || {
            decode(path, container, mss, Some(MAX_SAMPLE_VALUES), edit, sink)
        })
    })
}

/// What [`stream_audio`] gives each decoded packet to: its interleaved samples, the channel
/// count and the sample rate; an error stops the decoding and is returned.
pub type AudioSink<'a> = dyn FnMut(&[f32], u16, u32) -> Result<(), MediaError> + 'a;

/// What [`stream_audio`] read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AudioInfo {
    /// Frames per second.
    pub sample_rate: u32,
    /// Interleaved channels per frame.
    pub channels: u16,
    /// Frames (samples per channel) decoded.
    pub frames: u64,
}

/// Decodes an audio file chunk by chunk without holding it: `sink` gets each decoded
/// packet's interleaved samples (nominally in -1..=1) with the channel count and rate, in
/// order. The checks are [`read_audio`]'s (a NaN sample, a damaged or truncated stream, an
/// impossible rate are errors naming the file), but there is no length limit: memory stays
/// one packet however long the audio. A damaged stream is reported after the packets before
/// the damage were given to `sink`.
pub fn stream_audio(path: &Path, sink: &mut AudioSink) -> Result<AudioInfo, MediaError> {
    decode_file(path, None, sink)
}

/// A file decoded packet by packet into `sink`, at most `limit` sample values.
fn decode_file(
    path: &Path,
    limit: Option<u64>,
    sink: &mut AudioSink,
) -> Result<AudioInfo, MediaError> {
    use std::io::Read;
    check_regular(path)?;
    let open = || std::fs::File::open(path).map_err(|e| MediaError::io(path, "read", e));
    let mut head = Vec::with_capacity(1 << 16);
    open()?
        .take(1 << 16)
        .read_to_end(&mut head)
        .map_err(|e| MediaError::io(path, "read", e))?;
    if head.is_empty() {
        return Err(MediaError::Empty {
            path: path.into(),
            detail: "the file has 0 bytes".into(),
        });
    }
    let container = checked_container(&head, path)?;
    let edit = match container {
        Container::Mp4 => mp4_edit(&mut open()?, path)?,
        _ => None,
    };
    let mss = MediaSourceStream::new(Box::new(open()?), Default::default());
    guarded(path, || decode(path, container, mss, limit, edit, sink))
}

/// An MP4's edit list, once its boxes are known to be safe for the reader
/// ([`crate::mp4::damage`]).
fn mp4_edit(
    r: &mut (impl std::io::Read + std::io::Seek),
    path: &Path,
) -> Result<Option<crate::mp4::Edit>, MediaError> {
    if let Some(reason) = crate::mp4::damage(r) {
        return Err(MediaError::Decode {
            path: path.into(),
            reason: format!("a damaged MP4: {reason}"),
        });
    }
    Ok(crate::mp4::sound_edit(r))
}

/// The container of a file from its first bytes, with a WAV's rate checked before a decoder
/// sees it (the decoder panics on some impossible headers, a 0 Hz WAV).
fn checked_container(head: &[u8], path: &Path) -> Result<Container, MediaError> {
    let container = Container::detect(head).map_err(|reason| MediaError::UnsupportedFormat {
        path: path.into(),
        reason,
    })?;
    if container == Container::Wav {
        match wav_sample_rate(head) {
            Some(Ok(rate)) => check_rate(path, rate)?,
            Some(Err(reason)) => {
                return Err(MediaError::Decode {
                    path: path.into(),
                    reason,
                })
            }
            None => {}
        }
    }
    Ok(container)
}

/// `f` with a decoder's panic turned into an error naming the file.
fn guarded<T>(path: &Path, f: impl FnOnce() -> Result<T, MediaError>) -> Result<T, MediaError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(MediaError::Decode {
                path: path.into(),
                reason: format!("decoder panicked: {what}"),
            })
        }
    }
}

/// The sample rate a file's header announces, without decoding it (`None` if unreadable).
pub(crate) fn header_sample_rate(path: &Path) -> Option<u32> {
    let file = std::fs::File::open(path).ok()?;
    let mss = MediaSourceStream::new(Box::new(file), Default::default());
    catch_unwind(AssertUnwindSafe(|| {
        let probed = symphonia::default::get_probe()
            .format(
                &Hint::new(),
                mss,
                &FormatOptions::default(),
                &MetadataOptions::default(),
            )
            .ok()?;
        probed.format.default_track()?.codec_params.sample_rate
    }))
    .ok()
    .flatten()
}

/// The most sample values (frames times channels) oris decodes from one file: 1.44 GB of
/// f32, an hour of 48 kHz stereo or 6.25 hours of 16 kHz mono. Longer audio is refused
/// before its samples are allocated (from the header's length where it has one, else as
/// soon as decoding passes the limit).
pub const MAX_SAMPLE_VALUES: u64 = 360_000_000;
/// The sample rates oris reads (Hz): telephone audio to studio rates.
pub const MIN_SAMPLE_RATE: u32 = 4_000;
/// See [`MIN_SAMPLE_RATE`].
pub const MAX_SAMPLE_RATE: u32 = 384_000;

/// The sample rate in a WAV file's `fmt ` chunk, if the chunks can be walked to it; an error
/// when the chunk is too short to hold one (its rate would be read from the next chunk).
fn wav_sample_rate(bytes: &[u8]) -> Option<Result<u32, String>> {
    if bytes.len() < 12 || &bytes[8..12] != b"WAVE" {
        return None;
    }
    let mut at = 12usize;
    while at + 8 <= bytes.len() {
        let id = &bytes[at..at + 4];
        let size = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().ok()?) as usize;
        if id == b"fmt " {
            if size < 16 {
                return Some(Err(format!(
                    "its 'fmt ' chunk has {size} bytes, too few for a WAV format (16 at least)"
                )));
            }
            let body = bytes.get(at + 8..at + 16)?;
            return Some(Ok(u32::from_le_bytes(body[4..8].try_into().ok()?)));
        }
        at = at.checked_add(8)?.checked_add(size + (size & 1))?;
    }
    None
}

fn check_rate(path: &Path, sample_rate: u32) -> Result<(), MediaError> {
    if (MIN_SAMPLE_RATE..=MAX_SAMPLE_RATE).contains(&sample_rate) {
        return Ok(());
    }
    Err(MediaError::UnsupportedFormat {
        path: path.into(),
        reason: format!(
            "a sample rate of {sample_rate} Hz (oris reads {MIN_SAMPLE_RATE} to {MAX_SAMPLE_RATE} Hz)"
        ),
    })
}

fn too_long(path: &Path, values: u64, rate: Option<u32>, channels: usize) -> MediaError {
    let seconds = rate
        .filter(|r| *r > 0)
        .map(|r| values as f64 / channels.max(1) as f64 / r as f64);
    MediaError::TooLong {
        path: path.into(),
        detail: format!(
            "{}{values} sample values, beyond oris's limit of {MAX_SAMPLE_VALUES} (an hour of 48 kHz stereo, 6.25 hours of 16 kHz mono); split it, or downmix and resample it (e.g. ffmpeg -ac 1 -ar 16000)",
            seconds.map(|s| format!("{:.1} hours, ", s / 3600.0)).unwrap_or_default()
        ),
    }
}

/// Decodes `mss` packet by packet into `sink` (samples, channels, rate); `limit`: the most
/// sample values allowed (refused from the header's length where it has one, else as soon as
/// decoding passes it).
fn decode(
    path: &Path,
    container: Container,
    mss: MediaSourceStream,
    limit: Option<u64>,
    edit: Option<crate::mp4::Edit>,
    sink: &mut AudioSink,
) -> Result<AudioInfo, MediaError> {
    let decode_err = |reason: String| MediaError::Decode {
        path: path.into(),
        reason,
    };
    let sym_err = |what: &str, e: SymError| match e {
        SymError::Unsupported(s) => MediaError::UnsupportedFormat {
            path: path.into(),
            reason: format!("{} {what}: {s}", container.extension()),
        },
        SymError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            MediaError::Truncated {
                path: path.into(),
                detail: format!("the file ends early (while reading its {what})"),
            }
        }
        other => decode_err(format!("{what}: {other}")),
    };

    let mut hint = Hint::new();
    hint.with_extension(container.extension());
    let opts = FormatOptions {
        enable_gapless: true,
        ..Default::default()
    };
    let probed = symphonia::default::get_probe()
        .format(&hint, mss, &opts, &MetadataOptions::default())
        .map_err(|e| sym_err("header", e))?;
    let mut format = probed.format;
    let track = format
        .tracks()
        .iter()
        .find(|t| t.codec_params.codec != CODEC_TYPE_NULL)
        .ok_or_else(|| decode_err("no audio track".into()))?
        .clone();
    let mut decoder = symphonia::default::get_codecs()
        .make(&track.codec_params, &DecoderOptions::default())
        .map_err(|e| sym_err("codec", e))?;

    let announced_channels = track.codec_params.channels.map_or(1, |c| c.count());
    let limit_values = limit.unwrap_or(u64::MAX);
    if let Some(n) = track.codec_params.n_frames {
        let values = n.saturating_mul(announced_channels as u64);
        if values > limit_values {
            return Err(too_long(
                path,
                values,
                track.codec_params.sample_rate,
                announced_channels,
            ));
        }
    }
    let mut values: u64 = 0;
    let mut rate = track.codec_params.sample_rate;
    let mut rate_checked = false;
    let mut channels: Option<usize> = None;
    let mut buf: Option<SampleBuffer<f32>> = None;
    let (mut packets, mut bad_packets, mut first_bad) = (0u64, 0u64, None::<String>);
    let mut ended_early = false;
    let mut delivered: u64 = 0;
    loop {
        let packet = match format.next_packet() {
            Ok(p) => p,
            Err(SymError::IoError(e)) if e.kind() == std::io::ErrorKind::UnexpectedEof => break,
            Err(SymError::ResetRequired) => break,
            Err(SymError::IoError(e)) => {
                ended_early = true;
                first_bad.get_or_insert_with(|| e.to_string());
                break;
            }
            Err(e) => {
                ended_early = true;
                first_bad.get_or_insert_with(|| e.to_string());
                break;
            }
        };
        if packet.track_id() != track.id {
            continue;
        }
        packets += 1;
        match decoder.decode(&packet) {
            Ok(decoded) => {
                let spec = *decoded.spec();
                let ch = spec.channels.count();
                match channels {
                    None => channels = Some(ch),
                    Some(c) if c != ch => {
                        return Err(decode_err(format!(
                            "channel count changes from {c} to {ch}"
                        )))
                    }
                    _ => {}
                }
                rate.get_or_insert(spec.rate);
                let need = decoded.capacity() as u64;
                if !matches!(&buf, Some(b) if b.capacity() as u64 >= need) {
                    buf = Some(SampleBuffer::new(need, spec));
                }
                let b = buf.as_mut().expect("sample buffer just made");
                b.copy_interleaved_ref(decoded);
                let chunk = b.samples();
                if values + chunk.len() as u64 > limit_values {
                    return Err(too_long(path, values + chunk.len() as u64, rate, ch));
                }
                let sample_rate = rate
                    .filter(|&r| r > 0)
                    .ok_or_else(|| decode_err("no sample rate".into()))?;
                if !rate_checked {
                    check_rate(path, sample_rate)?;
                    rate_checked = true;
                }
                if let Some(k) = chunk.iter().position(|x| !x.is_finite()) {
                    let i = values as usize + k;
                    return Err(decode_err(format!(
                        "sample {} (channel {} at {:.3} s) is not a number; the file holds NaN or infinite samples",
                        i / ch.max(1) + 1,
                        i % ch.max(1) + 1,
                        (i / ch.max(1)) as f64 / sample_rate as f64
                    )));
                }
                // an MP4's edit list: the encoder's priming and padding are not the audio
                let first = values / ch.max(1) as u64;
                let (skip, keep) = edit.map_or((0, None), |e| e.frames_at(sample_rate));
                let lo = skip
                    .saturating_sub(first)
                    .min((chunk.len() / ch.max(1)) as u64);
                let hi = keep.map_or(u64::MAX, |k| (skip + k).saturating_sub(first));
                let hi = hi.min((chunk.len() / ch.max(1)) as u64).max(lo);
                if hi > lo {
                    sink(
                        &chunk[lo as usize * ch..hi as usize * ch],
                        ch as u16,
                        sample_rate,
                    )?;
                    delivered += hi - lo;
                }
                values += chunk.len() as u64;
            }
            Err(SymError::DecodeError(msg)) => {
                bad_packets += 1;
                first_bad.get_or_insert_with(|| msg.to_string());
            }
            Err(SymError::IoError(e)) => {
                bad_packets += 1;
                first_bad.get_or_insert_with(|| e.to_string());
            }
            Err(e) => return Err(sym_err("packet", e)),
        }
    }

    let channels = channels
        .or_else(|| track.codec_params.channels.map(|c| c.count()))
        .unwrap_or(1);
    let frames = values / channels.max(1) as u64;
    if let Some(expected) = track.codec_params.n_frames {
        // Lossless containers must deliver every announced frame; lossy ones may differ by
        // up to one packet of encoder delay/padding bookkeeping.
        let slack = match container {
            Container::Wav | Container::Flac => 0,
            Container::Ogg | Container::Mp3 => 2304,
            // AAC's priming (1,024 frames by default) and its last frame's padding
            Container::Mp4 => 4096,
        };
        if frames + slack < expected {
            return Err(MediaError::Truncated {
                path: path.into(),
                detail: format!(
                    "the header announces {expected} frames, only {frames} could be decoded (the rest is missing or damaged{})",
                    first_bad.map(|m| format!(": {m}")).unwrap_or_default()
                ),
            });
        }
    }
    if bad_packets > 0 || ended_early {
        let what = match (bad_packets, ended_early) {
            (0, _) if packets == 0 => "the stream ends in error before any audio".to_string(),
            (0, _) => format!("the stream ends in error after {packets} packets"),
            (_, false) => format!("{bad_packets} of {packets} packets are corrupt"),
            (_, true) => format!(
                "{bad_packets} of {packets} packets are corrupt and the stream ends in error"
            ),
        };
        return Err(decode_err(format!(
            "{what}: {}",
            first_bad.unwrap_or_default()
        )));
    }
    let frames = delivered;
    if frames == 0 {
        return Err(MediaError::Empty {
            path: path.into(),
            detail: "no audio samples".into(),
        });
    }
    let sample_rate = rate
        .filter(|&r| r > 0)
        .ok_or_else(|| decode_err("no sample rate".into()))?;
    check_rate(path, sample_rate)?;
    let channels =
        u16::try_from(channels).map_err(|_| decode_err(format!("{channels} channels")))?;
    Ok(AudioInfo {
        sample_rate,
        channels,
        frames,
    })
}

/// Sample layouts of headerless PCM for [`read_raw_pcm`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RawFormat {
    /// Unsigned 8-bit (128 = silence).
    U8,
    /// Signed 16-bit little-endian (`s16le`, e.g. goforward.raw).
    S16Le,
    /// Signed 16-bit big-endian.
    S16Be,
    /// Signed 24-bit little-endian, packed in 3 bytes.
    S24Le,
    /// Signed 32-bit little-endian.
    S32Le,
    /// IEEE float 32-bit little-endian.
    F32Le,
    /// IEEE float 64-bit little-endian.
    F64Le,
}

impl RawFormat {
    /// Bytes per sample.
    pub fn bytes(self) -> usize {
        match self {
            RawFormat::U8 => 1,
            RawFormat::S16Le | RawFormat::S16Be => 2,
            RawFormat::S24Le => 3,
            RawFormat::S32Le | RawFormat::F32Le => 4,
            RawFormat::F64Le => 8,
        }
    }

    fn sample(self, b: &[u8]) -> f32 {
        match self {
            RawFormat::U8 => (b[0] as f32 - 128.0) / 128.0,
            RawFormat::S16Le => i16::from_le_bytes([b[0], b[1]]) as f32 / 32768.0,
            RawFormat::S16Be => i16::from_be_bytes([b[0], b[1]]) as f32 / 32768.0,
            RawFormat::S24Le => {
                (i32::from_le_bytes([0, b[0], b[1], b[2]]) >> 8) as f32 / 8_388_608.0
            }
            RawFormat::S32Le => {
                i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / 2_147_483_648.0
            }
            RawFormat::F32Le => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            RawFormat::F64Le => {
                f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
            }
        }
    }
}

/// Reads headerless interleaved PCM whose layout the caller knows.
pub fn read_raw_pcm(
    path: &Path,
    sample_rate: u32,
    channels: u16,
    format: RawFormat,
) -> Result<Audio, MediaError> {
    if sample_rate == 0 || channels == 0 {
        return Err(MediaError::Invalid(format!(
            "{}: raw PCM needs a sample rate and channel count above 0 (got {sample_rate} Hz, {channels} channels)",
            path.display()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| MediaError::io(path, "read", e))?;
    if bytes.is_empty() {
        return Err(MediaError::Empty {
            path: path.into(),
            detail: "the file has 0 bytes".into(),
        });
    }
    let frame = format.bytes() * channels as usize;
    if bytes.len() % frame != 0 {
        return Err(MediaError::Truncated {
            path: path.into(),
            detail: format!(
                "{} bytes is not a whole number of {frame}-byte frames ({format:?}, {channels} channels): {} trailing bytes",
                bytes.len(),
                bytes.len() % frame
            ),
        });
    }
    let samples = bytes
        .chunks_exact(format.bytes())
        .map(|b| format.sample(b))
        .collect();
    Ok(Audio {
        sample_rate,
        channels,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_containers_from_magic_bytes() {
        assert_eq!(
            Container::detect(b"RIFF\0\0\0\0WAVEfmt "),
            Ok(Container::Wav)
        );
        assert_eq!(Container::detect(b"fLaC\0\0\0\x22"), Ok(Container::Flac));
        assert_eq!(Container::detect(b"OggS\0\x02rest"), Ok(Container::Ogg));
        assert_eq!(
            Container::detect(b"ID3\x04\0\0\0\0\0\0"),
            Ok(Container::Mp3)
        );
        assert_eq!(
            Container::detect(&[0xFF, 0xFB, 0x90, 0x64]),
            Ok(Container::Mp3)
        );
        assert!(Container::detect(b"RF64\0\0\0\0WAVE")
            .unwrap_err()
            .contains("RF64"));
        assert_eq!(Container::detect(b"\0\0\0\x20ftypM4A "), Ok(Container::Mp4));
        assert!(Container::detect(b"hello world")
            .unwrap_err()
            .contains("no known audio header"));
    }

    #[test]
    fn audio_duration_and_mono() {
        let a = Audio {
            sample_rate: 4,
            channels: 2,
            samples: vec![1.0, 0.0, 0.5, 0.5, -1.0, 1.0],
        };
        assert_eq!(a.frames(), 3);
        assert!((a.duration() - 0.75).abs() < 1e-12);
        assert_eq!(a.mono(), vec![0.5, 0.5, 0.0]);
    }

    #[test]
    fn raw_formats_decode_full_scale() {
        assert_eq!(RawFormat::S16Le.sample(&[0x00, 0x80]), -1.0);
        assert_eq!(RawFormat::S16Be.sample(&[0x40, 0x00]), 0.5);
        assert_eq!(RawFormat::S24Le.sample(&[0, 0, 0x80]), -1.0);
        assert_eq!(RawFormat::U8.sample(&[128]), 0.0);
        assert_eq!(RawFormat::F32Le.sample(&0.25f32.to_le_bytes()), 0.25);
        assert_eq!(RawFormat::F64Le.sample(&(-0.5f64).to_le_bytes()), -0.5);
    }
}

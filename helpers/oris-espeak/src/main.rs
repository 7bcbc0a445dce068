// oris-espeak: speaks text with espeak-ng's library and prints the timed phonemes.
// Copyright (C) the oris authors
//
// This program is free software: you can redistribute it and/or modify it under the
// terms of the GNU General Public License as published by the Free Software Foundation,
// either version 3 of the License, or (at your option) any later version.
//
// This program is distributed in the hope that it will be useful, but WITHOUT ANY
// WARRANTY; without even the implied warranty of MERCHANTABILITY or FITNESS FOR A
// PARTICULAR PURPOSE. See the GNU General Public License for more details.
//
// You should have received a copy of the GNU General Public License along with this
// program. If not, see <https://www.gnu.org/licenses/>.

//! `oris-espeak [--voice NAME] [--rate WPM] [--ipa] [--trace] --wav OUT.wav [--] TEXT`
//! (`--trace` prints espeak's raw events on stderr; `--espeak-names-only` is internal, the
//! child that `--ipa` runs.)
//!
//! Links libespeak-ng (GPL-3.0-or-later), which is why this is a program of its own: the
//! permissively licensed oris crates run it and read its JSON, never link it.
//!
//! It writes OUT.wav (16-bit mono PCM at the library's sample rate) and prints one JSON
//! object on stdout:
//!
//! ```text
//! {"sample_rate": 22050, "samples": N, "voice": "en-us",
//!  "phonemes": [{"name": "h", "start": 264, "end": 1384}, ...],
//!  "words": [{"start": 0, "text_position": 1, "length": 5}, ...],
//!  "sentences": [{"start": 0, "text_position": 1}, ...],
//!  "clause_ends": [{"start": 9000, "text_position": 12}, ...]}
//! ```
//!
//! With `--ipa`, `name` is espeak's IPA name, and each phoneme also has `"espeak"`, its
//! own name (espeak-ng 1.51 gives pauses an empty IPA name; the text is spoken twice for
//! this, once with each kind of name (the second time in a child process), and the two
//! must agree sample for sample).
//!
//! All times are sample indices into the WAV's data. Each phoneme ends where the next one
//! starts; the last ends at `samples`; the first starts where espeak puts it, after a short
//! lead-in of silence (about 12 ms), not at 0. Phoneme names are espeak's own (or IPA with
//! `--ipa`), pauses included ("_:", "_", ...). `text_position` is espeak's 1-based
//! character (not byte) offset into TEXT, `length` the word's length in characters.
//!
//! Exit codes: 0 on success, 2 for a bad argument or an unknown voice, 1 when the library
//! or writing the WAV fails.

use std::ffi::{c_char, c_int, c_short, c_uint, c_void, CStr, CString};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

// ---- espeak-ng 1.51's C API (speak_lib.h), declared by hand --------------------------

const AUDIO_OUTPUT_SYNCHRONOUS: c_int = 2;
const ESPEAK_INITIALIZE_PHONEME_EVENTS: c_int = 0x0001;
const ESPEAK_INITIALIZE_PHONEME_IPA: c_int = 0x0002;
/// Return -1 instead of calling exit() when espeak-ng-data is missing.
const ESPEAK_INITIALIZE_DONT_EXIT: c_int = 0x8000;
const POS_CHARACTER: c_int = 1;
const ESPEAK_CHARS_UTF8: c_uint = 1;
const ESPEAK_RATE: c_int = 1;
const ESPEAK_RATE_MINIMUM: u32 = 80;
const ESPEAK_RATE_MAXIMUM: u32 = 450;
const EE_OK: c_int = 0;

const EVENT_LIST_TERMINATED: c_int = 0;
const EVENT_WORD: c_int = 1;
const EVENT_SENTENCE: c_int = 2;
const EVENT_MARK: c_int = 3;
const EVENT_PLAY: c_int = 4;
const EVENT_END: c_int = 5;
const EVENT_MSG_TERMINATED: c_int = 6;
const EVENT_PHONEME: c_int = 7;
const EVENT_SAMPLERATE: c_int = 8;

/// `espeak_EVENT.id`.
#[repr(C)]
#[derive(Clone, Copy)]
union EventId {
    number: c_int,
    name: *const c_char,
    string: [u8; 8],
}

/// `espeak_EVENT` (40 bytes on x86-64: six ints, a pointer, the 8-byte union).
#[repr(C)]
struct EspeakEvent {
    kind: c_int, // espeak_EVENT_TYPE
    unique_identifier: c_uint,
    text_position: c_int,
    length: c_int,
    audio_position: c_int,
    sample: c_int,
    user_data: *mut c_void,
    id: EventId,
}

type SynthCallback = unsafe extern "C" fn(*mut c_short, c_int, *mut EspeakEvent) -> c_int;

#[link(name = "espeak-ng")]
extern "C" {
    fn espeak_Initialize(
        output: c_int,
        buflength: c_int,
        path: *const c_char,
        options: c_int,
    ) -> c_int;
    fn espeak_SetSynthCallback(callback: Option<SynthCallback>);
    fn espeak_SetVoiceByName(name: *const c_char) -> c_int;
    fn espeak_SetParameter(parameter: c_int, value: c_int, relative: c_int) -> c_int;
    #[allow(clippy::too_many_arguments)]
    fn espeak_Synth(
        text: *const c_void,
        size: usize,
        position: c_uint,
        position_type: c_int,
        end_position: c_uint,
        flags: c_uint,
        unique_identifier: *mut c_uint,
        user_data: *mut c_void,
    ) -> c_int;
    fn espeak_Synchronize() -> c_int;
    fn espeak_Terminate() -> c_int;
}

// ---- what the callback collects ------------------------------------------------------

#[derive(Debug, Clone)]
struct RawEvent {
    kind: c_int,
    text_position: i32,
    length: i32,
    audio_position: i32,
    sample: i32,
    /// Phoneme name (PHONEME events), else empty.
    name: String,
    /// Samples received before the callback call that delivered this event.
    samples_before: usize,
    /// Samples delivered in that same call.
    samples_in_call: usize,
}

#[derive(Default)]
struct Collector {
    samples: Vec<i16>,
    events: Vec<RawEvent>,
    calls: usize,
}

/// One synthesis: the library's sample rate and what the callback collected.
struct Spoken {
    sample_rate: u32,
    samples: Vec<i16>,
    events: Vec<RawEvent>,
    calls: usize,
}

static COLLECTOR: Mutex<Collector> = Mutex::new(Collector {
    samples: Vec::new(),
    events: Vec::new(),
    calls: 0,
});

unsafe extern "C" fn synth_callback(
    wav: *mut c_short,
    numsamples: c_int,
    events: *mut EspeakEvent,
) -> c_int {
    // Never unwind into C.
    let r = std::panic::catch_unwind(|| {
        let mut c = lock_collector();
        c.calls += 1;
        let before = c.samples.len();
        let n = if wav.is_null() || numsamples <= 0 {
            0
        } else {
            numsamples as usize
        };
        if n > 0 {
            // SAFETY: espeak hands `numsamples` valid samples at `wav`.
            let s = unsafe { std::slice::from_raw_parts(wav as *const i16, n) };
            c.samples.extend_from_slice(s);
        }
        if !events.is_null() {
            let mut p = events;
            loop {
                // SAFETY: the list is terminated by an event of type 0.
                let e = unsafe { &*p };
                if e.kind == EVENT_LIST_TERMINATED {
                    break;
                }
                let name = if e.kind == EVENT_PHONEME {
                    // SAFETY: PHONEME events use id.string (8 bytes, NUL padded or full).
                    let b = unsafe { e.id.string };
                    let len = b.iter().position(|&x| x == 0).unwrap_or(8);
                    String::from_utf8_lossy(&b[..len]).into_owned()
                } else {
                    String::new()
                };
                c.events.push(RawEvent {
                    kind: e.kind,
                    text_position: e.text_position,
                    length: e.length,
                    audio_position: e.audio_position,
                    sample: e.sample,
                    name,
                    samples_before: before,
                    samples_in_call: n,
                });
                p = unsafe { p.add(1) };
            }
        }
    });
    if r.is_ok() {
        0 // continue
    } else {
        1 // abort synthesis
    }
}

// ---- arguments -----------------------------------------------------------------------

struct Args {
    voice: String,
    rate: Option<u32>,
    ipa: bool,
    trace: bool,
    /// Internal (what --ipa runs): print espeak's own phoneme names, write no WAV.
    names_only: bool,
    wav: PathBuf,
    text: Option<String>,
}

const USAGE: &str = "usage: oris-espeak [--voice NAME] [--rate WPM] [--ipa] [--trace] --wav OUT.wav [--] TEXT\n\
    (TEXT is read from stdin when absent; --rate is 80..450 words per minute; --voice defaults to en-us)";

fn parse_args(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut voice = None;
    let mut rate = None;
    let mut ipa = false;
    let mut trace = false;
    let mut names_only = false;
    let mut wav = None;
    let mut text: Vec<String> = Vec::new();
    let value = |it: &mut dyn Iterator<Item = String>, flag: &str| {
        it.next().ok_or(format!("{flag} needs a value"))
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "--" => {
                text.extend(&mut it);
                break;
            }
            "--voice" => voice = Some(value(&mut it, "--voice")?),
            "--rate" => {
                let v = value(&mut it, "--rate")?;
                let r: u32 = v
                    .parse()
                    .map_err(|_| format!("--rate {v}: not a whole number of words per minute"))?;
                if !(ESPEAK_RATE_MINIMUM..=ESPEAK_RATE_MAXIMUM).contains(&r) {
                    return Err(format!("--rate {r}: must be {ESPEAK_RATE_MINIMUM}..{ESPEAK_RATE_MAXIMUM} words per minute"));
                }
                rate = Some(r);
            }
            "--wav" => wav = Some(PathBuf::from(value(&mut it, "--wav")?)),
            "--ipa" => ipa = true,
            "--trace" => trace = true,
            "--espeak-names-only" => names_only = true,
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') && s.len() > 1 => return Err(format!("unknown option {s}")),
            _ => text.push(a),
        }
    }
    let wav = match wav {
        Some(w) => w,
        None if names_only => PathBuf::new(),
        None => return Err("--wav OUT.wav is required".into()),
    };
    let voice = voice.unwrap_or_else(|| "en-us".to_string());
    if voice.is_empty() || voice.contains('\0') {
        return Err(format!("--voice {voice:?}: not a voice name"));
    }
    let text = if text.is_empty() {
        None
    } else {
        Some(text.join(" "))
    };
    Ok(Args {
        voice,
        rate,
        ipa: ipa && !names_only,
        trace,
        names_only,
        wav,
        text,
    })
}

// ---- output --------------------------------------------------------------------------

struct Phoneme {
    name: String,
    /// espeak's own name, given with --ipa (where pauses have an empty IPA name).
    espeak: Option<String>,
    start: usize,
    end: usize,
}

fn json_string(s: &str, out: &mut String) {
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
}

/// A sample index from an event, clamped into 0..=n.
fn clamp_sample(s: i32, n: usize) -> usize {
    (s.max(0) as usize).min(n)
}

fn to_json(
    sample_rate: u32,
    samples: usize,
    voice: &str,
    phonemes: &[Phoneme],
    events: &[RawEvent],
) -> String {
    let mut o = String::new();
    o.push_str(&format!(
        "{{\"sample_rate\": {sample_rate}, \"samples\": {samples}, \"voice\": "
    ));
    json_string(voice, &mut o);
    o.push_str(", \"phonemes\": [");
    for (i, p) in phonemes.iter().enumerate() {
        if i > 0 {
            o.push_str(", ");
        }
        o.push_str("{\"name\": ");
        json_string(&p.name, &mut o);
        if let Some(m) = &p.espeak {
            o.push_str(", \"espeak\": ");
            json_string(m, &mut o);
        }
        o.push_str(&format!(", \"start\": {}, \"end\": {}}}", p.start, p.end));
    }
    o.push_str("], \"words\": [");
    let words = events.iter().filter(|e| e.kind == EVENT_WORD);
    for (i, e) in words.enumerate() {
        if i > 0 {
            o.push_str(", ");
        }
        o.push_str(&format!(
            "{{\"start\": {}, \"text_position\": {}, \"length\": {}}}",
            clamp_sample(e.sample, samples),
            e.text_position,
            e.length
        ));
    }
    for (key, kind) in [("sentences", EVENT_SENTENCE), ("clause_ends", EVENT_END)] {
        o.push_str(&format!("], \"{key}\": ["));
        for (i, e) in events.iter().filter(|e| e.kind == kind).enumerate() {
            if i > 0 {
                o.push_str(", ");
            }
            o.push_str(&format!(
                "{{\"start\": {}, \"text_position\": {}}}",
                clamp_sample(e.sample, samples),
                e.text_position
            ));
        }
    }
    o.push_str("]}");
    o
}

/// PHONEME events to spans: each ends where the next starts, the last at `n`. Starts are
/// kept non-decreasing (a start before the previous one is moved up to it).
fn phoneme_spans(events: &[RawEvent], n: usize) -> Vec<Phoneme> {
    let mut out: Vec<Phoneme> = Vec::new();
    let mut last = 0;
    for e in events.iter().filter(|e| e.kind == EVENT_PHONEME) {
        let start = clamp_sample(e.sample, n).max(last);
        last = start;
        if let Some(prev) = out.last_mut() {
            prev.end = start;
        }
        out.push(Phoneme {
            name: e.name.clone(),
            espeak: None,
            start,
            end: n,
        });
    }
    out
}

fn wav_bytes(samples: &[i16], rate: u32) -> Vec<u8> {
    let data_len = (samples.len() * 2) as u32;
    let mut b = Vec::with_capacity(44 + samples.len() * 2);
    b.extend_from_slice(b"RIFF");
    b.extend_from_slice(&(36 + data_len).to_le_bytes());
    b.extend_from_slice(b"WAVE");
    b.extend_from_slice(b"fmt ");
    b.extend_from_slice(&16u32.to_le_bytes()); // fmt chunk size
    b.extend_from_slice(&1u16.to_le_bytes()); // PCM
    b.extend_from_slice(&1u16.to_le_bytes()); // mono
    b.extend_from_slice(&rate.to_le_bytes());
    b.extend_from_slice(&(rate * 2).to_le_bytes()); // byte rate
    b.extend_from_slice(&2u16.to_le_bytes()); // block align
    b.extend_from_slice(&16u16.to_le_bytes()); // bits per sample
    b.extend_from_slice(b"data");
    b.extend_from_slice(&data_len.to_le_bytes());
    for s in samples {
        b.extend_from_slice(&s.to_le_bytes());
    }
    b
}

/// Writes `bytes` to a temporary file beside `path`, then renames it into place.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other("--wav path has no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let r = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

fn kind_name(k: c_int) -> &'static str {
    match k {
        EVENT_WORD => "WORD",
        EVENT_SENTENCE => "SENTENCE",
        EVENT_MARK => "MARK",
        EVENT_PLAY => "PLAY",
        EVENT_END => "END",
        EVENT_MSG_TERMINATED => "MSG_TERMINATED",
        EVENT_PHONEME => "PHONEME",
        EVENT_SAMPLERATE => "SAMPLERATE",
        _ => "?",
    }
}

/// Initializes espeak-ng, speaks `text` with `voice` into the collector, terminates it.
fn synthesize(text: &CStr, voice: &str, wpm: Option<u32>, ipa: bool) -> Result<Spoken, Failure> {
    let cvoice = CString::new(voice.as_bytes()).expect("checked in parse_args");
    let mut options = ESPEAK_INITIALIZE_PHONEME_EVENTS | ESPEAK_INITIALIZE_DONT_EXIT;
    if ipa {
        options |= ESPEAK_INITIALIZE_PHONEME_IPA;
    }
    *lock_collector() = Collector::default();
    // SAFETY: plain calls into the C API in the order speak_lib.h documents, on one thread.
    let rate = unsafe { espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, std::ptr::null(), options) };
    if rate <= 0 {
        return Err(Failure::Library(
            "espeak_Initialize failed (is espeak-ng-data installed?)".into(),
        ));
    }
    let result = (|| {
        unsafe { espeak_SetSynthCallback(Some(synth_callback)) };
        let e = unsafe { espeak_SetVoiceByName(cvoice.as_ptr()) };
        if e != EE_OK {
            return Err(Failure::Usage(format!(
                "--voice {voice}: espeak-ng has no such voice (see `espeak-ng --voices`)"
            )));
        }
        if let Some(wpm) = wpm {
            let e = unsafe { espeak_SetParameter(ESPEAK_RATE, wpm as c_int, 0) };
            if e != EE_OK {
                return Err(Failure::Library(format!(
                    "espeak_SetParameter(espeakRATE, {wpm}) failed ({e})"
                )));
            }
        }
        let bytes = text.to_bytes_with_nul();
        let e = unsafe {
            espeak_Synth(
                bytes.as_ptr() as *const c_void,
                bytes.len(),
                0,
                POS_CHARACTER,
                0,
                ESPEAK_CHARS_UTF8,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        };
        if e != EE_OK {
            return Err(Failure::Library(format!("espeak_Synth failed ({e})")));
        }
        let e = unsafe { espeak_Synchronize() };
        if e != EE_OK {
            return Err(Failure::Library(format!("espeak_Synchronize failed ({e})")));
        }
        Ok(())
    })();
    unsafe { espeak_Terminate() };
    result?;
    let c = std::mem::take(&mut *lock_collector());
    Ok(Spoken {
        sample_rate: rate as u32,
        samples: c.samples,
        events: c.events,
        calls: c.calls,
    })
}

fn lock_collector() -> std::sync::MutexGuard<'static, Collector> {
    match COLLECTOR.lock() {
        Ok(c) => c,
        Err(p) => p.into_inner(),
    }
}

/// espeak's own phoneme names for `text`, from a child `oris-espeak --espeak-names-only`;
/// its timing must match `spoken` exactly.
fn espeak_names(text: &str, args: &Args, spoken: &Spoken) -> Result<Vec<String>, Failure> {
    use std::process::{Command, Stdio};
    let exe = std::env::current_exe()
        .map_err(|e| Failure::Library(format!("finding this program: {e}")))?;
    let mut cmd = Command::new(exe);
    cmd.args(["--espeak-names-only", "--voice", &args.voice]);
    if let Some(r) = args.rate {
        cmd.args(["--rate", &r.to_string()]);
    }
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| {
            Failure::Library(format!(
                "running this program again for espeak's names: {e}"
            ))
        })?;
    let mut stdin = child.stdin.take().expect("piped");
    let text = text.to_owned();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().map_err(|e| {
        Failure::Library(format!(
            "running this program again for espeak's names: {e}"
        ))
    })?;
    let _ = writer.join();
    if !out.status.success() {
        return Err(Failure::Library(format!(
            "getting espeak's own phoneme names failed ({})",
            out.status
        )));
    }
    let bad = || {
        Failure::Library(
            "espeak-ng spoke the text differently with IPA names than with its own names".into(),
        )
    };
    let stdout = String::from_utf8(out.stdout).map_err(|_| bad())?;
    let mut lines = stdout.lines();
    let n: usize = lines
        .next()
        .and_then(|l| l.strip_prefix("samples\t"))
        .and_then(|v| v.parse().ok())
        .ok_or_else(bad)?;
    let ipa: Vec<&RawEvent> = spoken
        .events
        .iter()
        .filter(|e| e.kind == EVENT_PHONEME)
        .collect();
    let mut names = Vec::with_capacity(ipa.len());
    for l in lines {
        let (sample, name) = l.split_once('\t').ok_or_else(bad)?;
        let sample: i32 = sample.parse().map_err(|_| bad())?;
        match ipa.get(names.len()) {
            Some(e) if e.sample == sample => names.push(name.to_string()),
            _ => return Err(bad()),
        }
    }
    if n != spoken.samples.len() || names.len() != ipa.len() {
        return Err(bad());
    }
    Ok(names)
}

// ---- main ----------------------------------------------------------------------------

enum Failure {
    Usage(String),
    Library(String),
}

fn run() -> Result<(), Failure> {
    let mut args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(m) if m.is_empty() => {
            println!("{USAGE}"); // --help
            return Ok(());
        }
        Err(m) => return Err(Failure::Usage(m)),
    };
    let text = match args.text.take() {
        Some(t) => t,
        None => {
            let mut s = String::new();
            std::io::stdin()
                .read_to_string(&mut s)
                .map_err(|e| Failure::Usage(format!("reading TEXT from stdin: {e}")))?;
            s
        }
    };
    if text.trim().is_empty() {
        return Err(Failure::Usage("no TEXT to speak".into()));
    }
    let ctext = CString::new(text.as_bytes())
        .map_err(|_| Failure::Usage("TEXT contains a NUL character".into()))?;
    let spoken = synthesize(&ctext, &args.voice, args.rate, args.ipa)?;
    if args.names_only {
        // The child that --ipa runs (below): espeak's own names, one "sample<TAB>name" a line.
        let mut o = format!("samples\t{}\n", spoken.samples.len());
        for e in spoken.events.iter().filter(|e| e.kind == EVENT_PHONEME) {
            o.push_str(&format!("{}\t{}\n", e.sample, e.name));
        }
        let mut out = std::io::stdout().lock();
        return out
            .write_all(o.as_bytes())
            .and_then(|_| out.flush())
            .map_err(|e| Failure::Library(format!("writing stdout: {e}")));
    }
    // With --ipa, espeak's IPA names of pauses are empty: have the text spoken once more with
    // espeak's own names (synthesis is deterministic), so each phoneme carries both. That is a
    // child process: espeak-ng 1.51 hangs in espeak_Synchronize when initialized a second
    // time in one process (after espeak_Terminate).
    let mnemonics = if args.ipa {
        Some(espeak_names(&text, &args, &spoken)?)
    } else {
        None
    };
    let c = &spoken;
    let rate = spoken.sample_rate;
    let n = c.samples.len();
    if args.trace {
        eprintln!(
            "oris-espeak: sample rate {rate}, {n} samples in {} callback calls",
            c.calls
        );
        for e in &c.events {
            eprintln!(
                "  {:<14} sample {:>6} audio_position {:>5} ms  text_position {:>3} length {:>2} name {:<6?} (callback had {} samples before, {} in call)",
                kind_name(e.kind),
                e.sample,
                e.audio_position,
                e.text_position,
                e.length,
                e.name,
                e.samples_before,
                e.samples_in_call
            );
        }
    }
    let mut phonemes = phoneme_spans(&c.events, n);
    if let Some(m) = mnemonics {
        for (p, m) in phonemes.iter_mut().zip(m) {
            p.espeak = Some(m);
        }
    }
    write_atomically(&args.wav, &wav_bytes(&c.samples, rate))
        .map_err(|e| Failure::Library(format!("writing {}: {e}", args.wav.display())))?;
    let json = to_json(rate, n, &args.voice, &phonemes, &c.events);
    let mut out = std::io::stdout().lock();
    writeln!(out, "{json}")
        .and_then(|_| out.flush())
        .map_err(|e| Failure::Library(format!("writing stdout: {e}")))?;
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(m)) => {
            eprintln!("oris-espeak: {m}");
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
        Err(Failure::Library(m)) => {
            eprintln!("oris-espeak: {m}");
            ExitCode::from(1)
        }
    }
}

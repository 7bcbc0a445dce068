//! `oris align`: a recording and its words in, the words and phones with their times out
//! (forced alignment over the CMU Sphinx en-us acoustic model); and `oris agreement`, the
//! phone-boundary error of one alignment against a reference.

use crate::input_error;
use anyhow::Result;
use clap::Args;
use oris::recording::{
    align_words, recognise_recording, words_to_align, Recording, RecordingOptions,
};
use oris::speech::phoneme::{Alphabet, Alphabets, Inventory};
use oris::transcript::{Format, TierKind};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct AlignArgs {
    /// The recording (WAV, FLAC, OGG, MP3, M4A).
    pub audio: PathBuf,
    /// The words said in it: the text itself, or a file of plain text or word labels
    /// (TextGrid, Audacity, HTK; their times are not used). Without it, the words are
    /// recognised (see --recognise).
    #[arg(long, value_name = "TEXT_OR_FILE")]
    pub text: Option<String>,
    /// Where to write the alignment: .TextGrid (tiers words and phones), .json (oris's
    /// native JSON, with each word's confidence and pronunciation) or .lab (HTK phone labels).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// The CMU Sphinx acoustic model's folder (default: $ORIS_ACOUSTIC_MODEL, else Debian's pocketsphinx-en-us).
    #[arg(long, value_name = "DIR")]
    pub model: Option<PathBuf>,
    /// The language of the words (BCP-47: en-US, de, fr, ...); default: identified from the
    /// text. Other languages than English are aligned by warping onto espeak-ng's speech.
    #[arg(long, value_name = "LANG")]
    pub language: Option<String>,
    /// A reference alignment of the same recording (any transcription format with a phone
    /// tier): print how far this alignment is from it.
    #[arg(long, value_name = "FILE")]
    pub reference: Option<PathBuf>,
    /// Without --text, what to recognise: words (the default: the word trigram model
    /// en-us.lm.bin beside the acoustic model, then the words aligned, each with a
    /// confidence; phones when that model is missing) or phones (a phone loop, no words).
    #[arg(long, value_name = "WHAT", default_value = "words", value_parser = ["words", "phones"])]
    pub recognise: String,
    /// Print nothing but errors.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

#[derive(Args)]
pub struct AgreementArgs {
    /// Pairs of files: a reference alignment (any transcription format with a phone tier),
    /// then the alignment to measure; with several pairs, each is printed and then all
    /// pooled.
    #[arg(required = true, num_args = 2.., value_name = "REFERENCE HYPOTHESIS")]
    pub files: Vec<PathBuf>,
}

/// The text itself, or the text of the file it names (and that file). A single token that
/// can only be a file's name (a transcript's extension, or a path that starts at a folder)
/// and names no file is an error, not one word to align: a mistyped name would otherwise
/// give an alignment of the name's letters and exit 0.
pub fn read_text(arg: &str) -> Result<(String, Option<PathBuf>)> {
    let p = Path::new(arg);
    if !arg.contains('\n') && p.is_file() {
        let t = oris::read_input_text(p)?;
        return Ok((t, Some(p.to_path_buf())));
    }
    // a FIFO or device there is no text of words either (it was aligned as the word
    // "fifo.wav"): refused as every input that is no regular file
    if let Some(kind) = oris::media::special_file(p) {
        return Err(input_error(format!(
            "{arg}: {kind}, not a file (--text takes the words themselves or a file of them)"
        )));
    }
    if names_a_file(arg) {
        let why = if p.exists() {
            "not a file"
        } else {
            "no such file"
        };
        return Err(input_error(format!(
            "{arg}: {why} (--text takes the words themselves or a file of them)"
        )));
    }
    Ok((arg.to_string(), None))
}

/// The extensions of the files `--text` reads: plain text and the word-label formats.
const TEXT_FILE_EXTENSIONS: &[&str] =
    &["txt", "textgrid", "lab", "json", "srt", "vtt", "tsv", "csv"];

/// Whether a `--text` argument can only be meant as a file's name: one token, and either a
/// transcript's extension or a start at a folder (`/`, `./`, `../`, `~/`).
fn names_a_file(arg: &str) -> bool {
    let arg = arg.trim();
    if arg.is_empty() || arg.chars().any(char::is_whitespace) {
        return false;
    }
    let folder = ["/", "./", "../", "~/"].iter().any(|s| arg.starts_with(s));
    let extension = Path::new(arg)
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .is_some_and(|e| TEXT_FILE_EXTENSIONS.contains(&e.as_str()));
    folder || extension
}

enum Out {
    TextGrid,
    Json,
    Lab,
}

fn out_format(p: &Path) -> Result<Out> {
    let ext = p
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    Ok(match ext.as_str() {
        "textgrid" => Out::TextGrid,
        "json" => Out::Json,
        "lab" => Out::Lab,
        _ => {
            return Err(input_error(format!(
                "{}: the alignment is written as .TextGrid, .json or .lab",
                p.display()
            )))
        }
    })
}

pub fn run(a: AlignArgs) -> Result<()> {
    let format = out_format(&a.output)?;
    let text = a.text.as_deref().map(read_text).transpose()?;
    let text_file = text.as_ref().and_then(|t| t.1.clone());
    let mut inputs = vec![a.audio.as_path()];
    inputs.extend(text_file.as_deref());
    inputs.extend(a.reference.as_deref());
    crate::character_args::check_outputs(&inputs, &[a.output.as_path()])?;
    if a.output.is_dir() {
        // refused before the alignment, as an output in a missing folder is
        return Err(oris::Error::Write {
            path: a.output.clone(),
            source: std::io::Error::other("a folder of this name is there"),
        }
        .into());
    }
    let reference = a.reference.as_deref().map(read_phones).transpose()?;
    let name = text_file
        .as_ref()
        .map_or("--text".to_string(), |p| p.display().to_string());
    let options = RecordingOptions {
        model: a.model.clone(),
        language: a.language.clone(),
        recognise: a.recognise.parse().map_err(input_error)?,
    };
    let audio_name = a.audio.display().to_string();
    // without the words: the words (or phones) recognised
    let aligned = match &text {
        Some((text, _)) => align_words(
            Recording::File(&a.audio),
            &words_to_align(text, &name)?,
            &audio_name,
            &options,
        )?,
        None => recognise_recording(Recording::File(&a.audio), &audio_name, &options)?,
    };
    let bytes = match format {
        Out::TextGrid => oris::transcript::write_textgrid(&aligned.transcript(Format::TextGrid)),
        Out::Json => oris::transcript::write_native_json(
            &aligned.transcript_with_confidence(Format::NativeJson),
        ),
        Out::Lab => {
            let t = aligned.transcript(Format::HtkLab);
            oris::transcript::write_htk_lab(
                t.tier_of_kind(TierKind::Phones).expect("a phones tier"),
            )
        }
    };
    oris::write_atomic(&a.output, bytes.as_bytes())?;
    if !a.quiet {
        for n in &aligned.notes {
            eprintln!("oris: {n}");
        }
        let low: Vec<String> = aligned
            .words
            .iter()
            .filter(|w| w.confidence < 0.2)
            .map(|w| format!("{} ({:.2} s, {:.2})", w.text, w.start, w.confidence))
            .collect();
        if !low.is_empty() {
            // the first 20 named: 200 words over an hour of noise made a line of 9,000 characters
            let more = match low.len() {
                n if n > 20 => format!(", and {} more", n - 20),
                _ => String::new(),
            };
            eprintln!(
                "oris: {} word{} fit the audio poorly (confidence under 0.2): {}{more}",
                low.len(),
                if low.len() == 1 { "" } else { "s" },
                low[..low.len().min(20)].join(", ")
            );
        }
        eprintln!(
            "oris: wrote {} ({} words, {} phones, {:.2} s)",
            a.output.display(),
            aligned.words.len(),
            aligned
                .phones
                .iter()
                .filter(|p| !p.label.is_empty())
                .count(),
            aligned.duration
        );
    }
    if let Some(r) = reference {
        let hyp = to_codes(
            aligned
                .phones
                .iter()
                .map(|p| (p.start, p.end, p.label.clone())),
            // ARPAbet from the acoustic model, IPA from the warp onto espeak-ng's speech
            aligned.alphabet,
        );
        print_agreement(&oris::align::compare::compare(&r, &hyp));
    }
    Ok(())
}

/// The phone tier of a transcription file as intervals of inventory codes, so that
/// alignments in different alphabets (ARPAbet, IPA) compare.
fn read_phones(p: &Path) -> Result<Vec<oris::align::compare::Interval>> {
    let bytes = oris::read_input(p)?;
    let (labels, alphabet, _) = oris::labels_of(&bytes, &p.display().to_string(), None)?;
    Ok(to_codes(
        labels.into_iter().map(|l| (l.start, l.end, l.text)),
        alphabet.unwrap_or(Alphabet::Arpabet),
    ))
}

/// Labels of `alphabet` as inventory codes (a label of several codes shares its time).
fn to_codes(
    labels: impl Iterator<Item = (f64, f64, String)>,
    alphabet: Alphabet,
) -> Vec<oris::align::compare::Interval> {
    let alphabets = Alphabets::dectalk();
    let mut out = Vec::new();
    for (start, end, text) in labels {
        let codes: Vec<String> = match alphabets.resolve(alphabet, &text) {
            Ok(c) if !c.is_empty() => c.into_iter().map(str::to_string).collect(),
            _ => vec![text],
        };
        let step = (end - start) / codes.len() as f64;
        for (k, c) in codes.into_iter().enumerate() {
            let label = if Inventory::dectalk().get(&c).is_some_and(|p| p.is_silence()) {
                String::new()
            } else {
                c
            };
            out.push(oris::align::compare::Interval {
                start: start + step * k as f64,
                end: start + step * (k + 1) as f64,
                label,
            });
        }
    }
    out
}

fn print_agreement(g: &oris::align::compare::Agreement) {
    let phones = format!(
        "phones {} matched {} ({:.1}%)",
        g.reference_phones,
        g.matched,
        100.0 * g.matched as f64 / g.reference_phones.max(1) as f64
    );
    // nothing matched, or no p, b or m: said so, not printed as NaN
    let boundaries = if g.median().is_finite() {
        format!(
            "boundary error median {:.1} ms, p90 {:.1} ms, within 20 ms {:.1}%",
            1000.0 * g.median(),
            1000.0 * g.p90(),
            100.0 * g.within(0.02)
        )
    } else {
        "no boundaries matched".to_string()
    };
    let onsets = match g.bilabial_onset_errors.len() {
        0 => "no p/b/m onsets matched".to_string(),
        n => format!(
            "p/b/m onsets {n} within 40 ms {:.1}%",
            100.0 * g.bilabials_within(0.04)
        ),
    };
    println!("{phones}; {boundaries}; {onsets}");
}

pub fn run_agreement(a: AgreementArgs) -> Result<()> {
    if !a.files.chunks_exact(2).remainder().is_empty() {
        return Err(input_error(
            "oris agreement takes pairs of files: REFERENCE HYPOTHESIS [REFERENCE HYPOTHESIS ...]",
        ));
    }
    let mut all = Vec::new();
    for pair in a.files.chunks(2) {
        let g = oris::align::compare::compare(&read_phones(&pair[0])?, &read_phones(&pair[1])?);
        if a.files.len() > 2 {
            print!("{}: ", pair[1].display());
        }
        print_agreement(&g);
        all.push(g);
    }
    if all.len() > 1 {
        print!("pooled: ");
        print_agreement(&oris::align::compare::Agreement::pool(&all));
    }
    Ok(())
}

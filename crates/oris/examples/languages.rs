//! A contact sheet of six languages: one sentence each, spoken by flite (English) or
//! espeak-ng (through the oris-espeak helper), the mouth at the first bilabial and at the
//! widest vowel of each, to see that every language reaches the face.
//!
//! ```sh
//! cargo run --release -p oris --example languages -- languages.png
//! ```

use oris::render::{contact_sheet, render, RenderOptions, View};
use oris::{
    Character, EspeakSynth, Flite, Framing, Performance, PerformanceOptions, Speech, Synthesizer,
    TextOptions,
};

const SENTENCES: [(&str, &str); 6] = [
    ("en-US", "My mother bought a big map of Boston."),
    ("de", "Meine Mutter kauft Brot am Markt."),
    ("fr", "Ma maman aime beaucoup la musique."),
    ("es", "Mi mamá bebe poco vino blanco."),
    ("ja", "ママはまいばんパンをたべます"),
    ("zh", "妈妈买了面包和牛奶"),
];

fn main() -> Result<(), oris::Error> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "languages.png".into());
    let character = Character::embedded();
    let flite = Flite::find()?;
    let espeak = EspeakSynth::find()?;
    let dir = tempfile::tempdir().map_err(|e| oris::Error::Write {
        path: std::env::temp_dir(),
        source: e,
    })?;
    let camera = character.camera(View::Front, 1.0, Framing::Mouth);
    let opts = RenderOptions::new(240, 240);
    let mut tiles = Vec::new();
    for (lang, text) in SENTENCES {
        let english = oris::synth::is_english(lang);
        let synth: &dyn Synthesizer = if english { &flite } else { &espeak };
        let voice = (!english).then(|| oris::espeak::voice_for(lang));
        let options = TextOptions { voice, rate: None };
        let wav = dir.path().join(format!("{lang}.wav"));
        let (speech, tracks) =
            Speech::from_text(text, &options, synth, &character.expressions, &wav)?;
        let p = Performance::new(&character, &speech, &tracks, &PerformanceOptions::default())?;
        let lips = oris::plot::LipTrack::of(&character, &p);
        let frame_at = |t: f64| ((t * p.animation.fps).round() as usize).min(p.frames() - 1);
        let bilabial = speech
            .phones
            .iter()
            .find(|ph| ["p", "b", "m"].contains(&ph.code.as_str()));
        let widest = (0..p.frames())
            .max_by(|&a, &b| lips.opening[a].total_cmp(&lips.opening[b]))
            .unwrap_or(0);
        let mut picks = vec![];
        if let Some(b) = bilabial {
            picks.push((
                frame_at(b.centre()),
                format!("{lang} /{}/ {:.2}s", b.code, b.centre()),
            ));
        }
        let code = speech
            .phones
            .iter()
            .find(|ph| ph.start <= p.animation.times[widest] && p.animation.times[widest] < ph.end)
            .map_or("?", |ph| ph.code.as_str());
        picks.push((
            widest,
            format!("{lang} /{code}/ {:.2}s", p.animation.times[widest]),
        ));
        for (f, label) in picks {
            let positions = character
                .field
                .evaluate(&character.rig, &p.animation.poses[f]);
            tiles.push((
                render(&character.face.mesh, &positions, &camera, &opts),
                label,
            ));
        }
        println!(
            "{lang}: {} phones ({}), {:.2} s",
            speech.phones.len(),
            synth.name(),
            speech.duration
        );
    }
    let sheet = contact_sheet(
        &tiles,
        4,
        Some("oris: six languages, at the first bilabial and the widest vowel"),
    );
    oris::write_png(&sheet, std::path::Path::new(&out))?;
    println!("{out}");
    Ok(())
}

//! Transcriptions to phones through the library: words through the lexicon, split by
//! durations; spoken noise under a word; mouth cues with numbers written as strings.

use oris::{Speech, TranscriptOptions};

fn speech(text: &str, name: &str) -> Speech {
    Speech::from_transcript(text.as_bytes(), name, None, &TranscriptOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn codes(s: &Speech) -> Vec<&str> {
    s.phones
        .iter()
        .map(|p| p.code.as_str())
        .filter(|c| *c != "_")
        .collect()
}

#[test]
fn spring_is_a_word_pronounced_s_p_r_ih_ng_by_durations() {
    let s = speech("utt 1 0.10 0.50 spring 1.00\n", "w.ctm");
    // CMUdict: S P R IH1 NG (NG is DECtalk's nx)
    assert_eq!(codes(&s), ["s", "p", "r", "ih", "nx"]);
    assert_eq!(s.words.len(), 1);
    assert_eq!(s.words[0].text, "spring");
    let speech_phones: Vec<_> = s.phones.iter().filter(|p| p.code != "_").collect();
    assert!((speech_phones[0].start - 0.10).abs() < 1e-9);
    assert!((speech_phones[4].end - 0.60).abs() < 1e-9);
    // shares follow the phonemes' durations: the vowel outlasts the stop
    let d = |c: &str| {
        speech_phones
            .iter()
            .find(|p| p.code == c)
            .unwrap()
            .duration()
    };
    assert!(d("ih") > 1.2 * d("p"), "ih {} p {}", d("ih"), d("p"));
    assert!(
        s.notes.iter().any(|n| n.contains("it holds words")),
        "{:?}",
        s.notes
    );
}

#[test]
fn spoken_noise_takes_the_phones_of_the_word_said_there() {
    let tg = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n1\n<exists>\n2\n\
        \"IntervalTier\"\n\"words\"\n0\n1\n3\n0\n0.2\n\"\"\n0.2\n0.7\n\"pizza\"\n0.7\n1\n\"\"\n\
        \"IntervalTier\"\n\"phones\"\n0\n1\n3\n0\n0.2\n\"sil\"\n0.2\n0.7\n\"spn\"\n0.7\n1\n\"sil\"\n";
    let s = speech(tg, "spn.TextGrid");
    // pizza: P IY1 T S AH0 -> p iy t s ax, over the spn interval
    assert_eq!(codes(&s), ["p", "iy", "t", "s", "ax"]);
    let first = s.phones.iter().find(|p| p.code == "p").unwrap();
    assert!((first.start - 0.2).abs() < 1e-9);
    assert!(s
        .notes
        .iter()
        .any(|n| n.contains("spoken noise under 'pizza'")));
}

#[test]
fn rhubarb_json_with_numbers_as_strings_animates() {
    let j = r#"{"metadata":{"soundFile":"a.wav","duration":"1.00"},"mouthCues":[
        {"start":"0.00","end":"0.40","value":"X"},{"start":"0.40","end":"0.70","value":"B"},
        {"start":"0.70","end":"1.00","value":"A"}]}"#;
    let s = speech(j, "cues.json");
    assert_eq!(s.alphabet.to_string(), "rhubarb");
    // B is the clenched-teeth shape (s), A the closed one (m)
    assert_eq!(codes(&s), ["s", "m"]);
    assert!((s.duration - 1.0).abs() < 1e-9);
}

#[test]
fn a_sentence_in_one_interval_is_words() {
    let tg = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n2\n<exists>\n1\n\
        \"IntervalTier\"\n\"utt\"\n0\n2\n1\n0\n2\n\"the cat sat\"\n";
    let s = speech(tg, "sentence.TextGrid");
    // DH AH0 K AE1 T S AE1 T: eight phones, not 11 IPA letters
    assert_eq!(codes(&s), ["dh", "ax", "k", "ae", "t", "s", "ae", "t"]);
}

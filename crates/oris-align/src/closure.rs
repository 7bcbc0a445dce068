//! A bilabial stop's closure heard as a pause: the silence is given back to the stop.
//!
//! Contract: [`closures_into_stops`] takes an [`Alignment`] and, wherever a silence of at
//! most `max_frames` frames lies between a phone of a word and a word that starts with one
//! of `stops`, removes the silence and starts that stop (and its word) where the silence
//! started; the stop's and the word's scores become the means over their longer span (the
//! silence's frames scored as they were on the path), and the word's confidence follows
//! its score by [`crate::align::confidence`]. Nothing else changes: phones still cover every
//! frame in order, silence after a pause, at the start or at the end is left alone, and a
//! noise filler is never taken for a closure. Why: the voiceless closure of "p" (and the
//! often voiceless one of "b") is as quiet as a pause, so the model's optional silence
//! between words takes it, and the stop is left its last three frames; but the lips close
//! where the sound stops, at the start of that silence (docs/alignment.md, "Closures").

use crate::align::{confidence, Alignment};

/// The stops whose closure the lips make, by the model's phone names: a silence before
/// them is their closure. (Not M: its closure is voiced, a hum, so a silence before it is
/// a pause; not T, D, K, G: the tongue makes their closure, and the references label it
/// as silence as often as not, docs/alignment.md.)
pub const BILABIAL_STOPS: [&str; 2] = ["P", "B"];

/// The longest silence taken for a closure: 10 frames (100 ms). A voiceless stop's
/// closure in running speech lasts about 50-100 ms (the bilabial's the longest); a
/// longer silence is a pause, after which the lips close for the stop on their own
/// time.
pub const MAX_CLOSURE_FRAMES: usize = 10;

/// Gives each silence of at most `max_frames` frames that lies right before a word
/// starting with one of `stops` (base phone ids) back to that stop; `silence` is the
/// model's silence phone.
pub fn closures_into_stops(a: &mut Alignment, stops: &[u16], silence: u16, max_frames: usize) {
    let mut i = 1;
    while i + 1 < a.phones.len() {
        let (before, pause, stop) = (&a.phones[i - 1], &a.phones[i], &a.phones[i + 1]);
        let is_closure = before.word.is_some()
            && pause.word.is_none()
            && pause.phone == silence
            && pause.end - pause.start <= max_frames
            && stop.word.is_some_and(|w| w.position == 0)
            && stops.contains(&stop.phone);
        if !is_closure {
            i += 1;
            continue;
        }
        let pause = a.phones.remove(i);
        let frames = (pause.end - pause.start) as f32;
        let stop = &mut a.phones[i];
        let old_start = stop.start;
        let len = (stop.end - stop.start) as f32;
        stop.score = (stop.score * len + pause.score * frames) / (len + frames);
        stop.start = pause.start;
        let word = stop.word.map(|w| w.word);
        if let Some(w) = a
            .words
            .iter_mut()
            .find(|w| Some(w.word) == word && w.start == old_start)
        {
            let len = (w.end - w.start) as f32;
            w.score = (w.score * len + pause.score * frames) / (len + frames);
            w.start = pause.start;
            w.confidence = confidence(w.score);
        }
        i += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::align::{PhoneOfWord, TimedPhone, TimedWord};

    const SIL: u16 = 0;
    const P: u16 = 1;
    const AY: u16 = 2;
    const M: u16 = 3;
    const NOISE: u16 = 4;

    fn phone(
        phone: u16,
        word: Option<usize>,
        position: usize,
        start: usize,
        end: usize,
    ) -> TimedPhone {
        TimedPhone {
            phone,
            word: word.map(|word| PhoneOfWord {
                word,
                variant: 0,
                position,
            }),
            start,
            end,
            score: if phone == SIL { -1.0 } else { -2.0 },
        }
    }

    fn word(word: usize, start: usize, end: usize) -> TimedWord {
        TimedWord {
            word,
            variant: 0,
            start,
            end,
            score: -2.0,
            confidence: confidence(-2.0),
        }
    }

    /// "I p(ie), I m(y)": silence, a word, a short and a long silence before p, noise and
    /// silence before m
    fn alignment(pause: usize) -> Alignment {
        let p_at = 20 + pause;
        Alignment {
            phones: vec![
                phone(SIL, None, 0, 0, 10),
                phone(AY, Some(0), 0, 10, 20),
                phone(SIL, None, 0, 20, p_at),
                phone(P, Some(1), 0, p_at, p_at + 3),
                phone(AY, Some(1), 1, p_at + 3, p_at + 13),
                phone(NOISE, None, 0, p_at + 13, p_at + 16),
                phone(M, Some(2), 0, p_at + 16, p_at + 20),
                phone(SIL, None, 0, p_at + 20, p_at + 25),
            ],
            words: vec![
                word(0, 10, 20),
                word(1, p_at, p_at + 13),
                word(2, p_at + 16, p_at + 20),
            ],
            frames: p_at + 25,
        }
    }

    #[test]
    fn a_short_silence_before_p_is_its_closure_and_a_pause_is_not() {
        let mut a = alignment(7);
        closures_into_stops(&mut a, &[P], SIL, MAX_CLOSURE_FRAMES);
        // the silence went to the p, whose word starts where the sound stopped
        let kinds: Vec<u16> = a.phones.iter().map(|p| p.phone).collect();
        assert_eq!(kinds, [SIL, AY, P, AY, NOISE, M, SIL]);
        assert_eq!((a.phones[2].start, a.phones[2].end), (20, 30));
        assert_eq!((a.words[1].start, a.words[1].end), (20, 40));
        // means over the longer spans: 7 frames at -1, 3 at -2; 7 at -1, 13 at -2
        assert!((a.phones[2].score - (-7.0 - 6.0) / 10.0).abs() < 1e-6);
        assert!((a.words[1].score - (-7.0 - 26.0) / 20.0).abs() < 1e-6);
        assert_eq!(a.words[1].confidence, confidence(a.words[1].score));
        // gap-free still
        for w in a.phones.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
        // the other words, the noise before m and the silences at the ends are as they were
        let before = alignment(7);
        assert_eq!(a.words[0], before.words[0]);
        assert_eq!(a.words[2], before.words[2]);
        assert_eq!(a.phones[4..], before.phones[5..]);

        // a pause longer than a closure stays a pause
        let mut a = alignment(MAX_CLOSURE_FRAMES + 1);
        closures_into_stops(&mut a, &[P], SIL, MAX_CLOSURE_FRAMES);
        assert_eq!(a, alignment(MAX_CLOSURE_FRAMES + 1));
        // the list decides which stops: with the noise before m made a silence and only m
        // listed, the m takes its silence and the p does not
        let mut a = alignment(5);
        a.phones[5].phone = SIL;
        let b = a.clone();
        closures_into_stops(&mut a, &[M], SIL, MAX_CLOSURE_FRAMES);
        assert_eq!(a.phones.len(), b.phones.len() - 1);
        assert_eq!(a.phones[2], b.phones[2]);
        assert_eq!(
            (a.phones[5].phone, a.phones[5].start),
            (M, b.phones[5].start)
        );
        let mut a = b.clone();
        closures_into_stops(&mut a, &[], SIL, MAX_CLOSURE_FRAMES);
        assert_eq!(a, b);
    }
}

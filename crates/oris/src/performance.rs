//! A performance: the character's poses per frame for one piece of speech, with emotion
//! tracks and the eyes' blinks and saccades.
//!
//! Contract: same character, speech, tracks and options (seed included), same poses, byte
//! for byte. A performance knows its speech's phones and name but not where they came from;
//! sinks read it and nothing else of the speech.

use crate::character::Character;
use crate::error::Result;
use crate::source::Speech;
use oris_speech::speech::Phone;
use oris_speech::timeline::{animate, Animation, AnimationOptions, EmotionTrack, EyeOptions, Mode};
use oris_speech::viseme::BlendMode;

/// How a performance is made from speech.
#[derive(Clone, Copy, Debug)]
pub struct PerformanceOptions {
    /// Frames per second.
    pub fps: f64,
    /// Coarticulation: linear (the paper's), coarticulated (dominance) or dynamic.
    pub mode: Mode,
    /// How emotion and viseme combine: speech-aware (default) or weighted (the paper's).
    pub blend: BlendMode,
    /// Blinks and saccades.
    pub eyes: EyeOptions,
    /// Seed of the blinks and saccades.
    pub seed: u64,
}

impl Default for PerformanceOptions {
    fn default() -> PerformanceOptions {
        PerformanceOptions {
            fps: 30.0,
            mode: Mode::Coarticulated,
            blend: BlendMode::SpeechAware,
            eyes: EyeOptions::default(),
            seed: 1,
        }
    }
}

/// Poses per frame, with the phones they were made from.
#[derive(Clone, Debug)]
pub struct Performance {
    /// Frame times and one pose per frame.
    pub animation: Animation,
    /// The speech's phones (inventory codes; "_" is silence).
    pub phones: Vec<Phone>,
    /// Seconds.
    pub duration: f64,
    /// The speech's name, for titles and messages.
    pub name: String,
    /// How it was made.
    pub options: PerformanceOptions,
    /// Whether emotion tracks shaped it.
    pub emotional: bool,
}

impl Performance {
    /// The character performs the speech with these emotion tracks.
    pub fn new(
        character: &Character,
        speech: &Speech,
        tracks: &[EmotionTrack],
        options: &PerformanceOptions,
    ) -> Result<Performance> {
        Performance::of_phones(
            character,
            &speech.phones,
            speech.duration,
            &speech.name,
            tracks,
            options,
        )
    }

    fn of_phones(
        character: &Character,
        phones: &[Phone],
        duration: f64,
        name: &str,
        tracks: &[EmotionTrack],
        options: &PerformanceOptions,
    ) -> Result<Performance> {
        let opts = AnimationOptions {
            fps: options.fps,
            duration,
            mode: options.mode,
            blend: options.blend,
            eyes: options.eyes,
            seed: options.seed,
        };
        // a bad frame rate is said as such, not as speech shorter than a frame
        if !(options.fps.is_finite() && options.fps > 0.0 && options.fps <= 1000.0) {
            return Err(oris_speech::Error::FrameRate(options.fps).into());
        }
        if (duration * options.fps).round() < 1.0 {
            return Err(crate::Error::input(format!(
                "{name}: {duration:.4} s is shorter than one frame at {} fps",
                options.fps
            )));
        }
        let animation = animate(
            &character.rig,
            &character.timeline_library(),
            phones,
            tracks,
            &opts,
        )?;
        Ok(Performance {
            animation,
            phones: phones.to_vec(),
            duration,
            name: name.to_string(),
            options: *options,
            emotional: !tracks.is_empty(),
        })
    }

    /// The same speech with the same options and eyes but no emotion: what a viseme basis
    /// (which has no emotion shapes) should be fitted to.
    pub fn speech_only(&self, character: &Character) -> Result<Performance> {
        Performance::of_phones(
            character,
            &self.phones,
            self.duration,
            &self.name,
            &[],
            &self.options,
        )
    }

    /// Frames.
    pub fn frames(&self) -> usize {
        self.animation.poses.len()
    }
}

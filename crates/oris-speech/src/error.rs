//! The errors of the speech layer's APIs: names that the rig or the tables do not know,
//! numbers out of range, strings that do not parse. Each message names what was wrong.

/// What went wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A posture names a control the rig does not have (nor a left/right pair of that stem).
    #[error("unknown control '{0}'")]
    UnknownControl(String),
    /// A viseme names a keep class the blend rules do not define.
    #[error("unknown keep class '{0}'")]
    UnknownKeepClass(String),
    /// Something is wrong with one viseme.
    #[error("viseme '{code}': {reason}")]
    Viseme {
        /// The viseme's code.
        code: String,
        /// What is wrong.
        reason: Box<Error>,
    },
    /// A phone has no viseme in the table.
    #[error("no viseme for phoneme /{0}/")]
    NoViseme(String),
    /// The frame rate is not in 0..1000.
    #[error("frame rate {0} must be above 0 and at most 1000 frames a second")]
    FrameRate(f64),
    /// The duration is not 0 to 24 hours.
    #[error("duration {0} must be 0 to 24 hours in seconds")]
    Duration(f64),
    /// More frames than an animation may hold.
    #[error("{frames} frames ({duration} s at {fps} fps) are more than the {max} an animation may hold; lower --fps or split the speech")]
    TooManyFrames {
        /// Frames asked for.
        frames: u64,
        /// Seconds.
        duration: f64,
        /// Frames per second.
        fps: f64,
        /// The limit.
        max: u64,
    },
    /// No emotion of that name.
    #[error("unknown emotion '{name}' (known: {known})")]
    UnknownEmotion {
        /// The name asked for.
        name: String,
        /// The names there are, comma-separated.
        known: String,
    },
    /// An emotion's intensity is not in 0..1.
    #[error("emotion '{name}': intensity {value} must be 0 to 1")]
    Intensity {
        /// The emotion.
        name: String,
        /// The intensity given.
        value: f32,
    },
    /// An item of an action-unit string does not parse, or names an undefined unit.
    #[error("{0}")]
    ActionUnits(String),
    /// Not a coarticulation mode.
    #[error("unknown mode '{0}': choose linear, coarticulated or dynamic")]
    UnknownMode(String),
    /// Not a blend mode.
    #[error("unknown blend '{0}': choose speech-aware or weighted")]
    UnknownBlend(String),
}

//! Phonemes: the DECtalk US inventory with visible articulation targets, and the phonetic
//! alphabets that name its phonemes.
//!
//! Contract: this module takes phoneme *labels* (a DECtalk code, a CMUdict/ARPAbet label with or
//! without stress digits, an IPA or (X-)SAMPA string, a TIMIT phone, a Rhubarb or Oculus viseme)
//! and gives DECtalk inventory codes ([`Alphabets::resolve`], [`Alphabets::detect`]); for each
//! code the [`Inventory`] gives what DECtalk and phonetics know about the phoneme: its one-character
//! symbol, example word, DECtalk's inherent and minimum durations, its class, and the visible
//! articulation target as ranks (jaw, lip opening, width, protrusion, tongue pose; a start and an
//! end target for diphthongs), the contact that must be made, and how strongly it dominates its
//! neighbours. Both tables are TOML data (`assets/phonemes/`), embedded, and replaceable by a
//! user file of the same format. It does not know about muscles, faces, time alignment, audio or
//! files on disk: turning ranks into muscle contractions and timing them is for other modules.

/// Enums whose values are written as lowercase names in the data files.
macro_rules! named_enum {
    ($(#[$m:meta])* pub enum $name:ident { $($(#[$vm:meta])* $var:ident = $s:literal,)+ }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        pub enum $name {
            $($(#[$vm])* #[serde(rename = $s)] $var,)+
        }

        impl $name {
            /// Every value, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$var,)+];

            /// The name used in the data files.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$var => $s,)+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                $name::ALL
                    .iter()
                    .copied()
                    .find(|v| v.as_str() == s)
                    .ok_or_else(|| {
                        let names: Vec<&str> = $name::ALL.iter().map(|v| v.as_str()).collect();
                        format!(
                            "unknown {} '{}' (one of: {})",
                            stringify!($name),
                            s,
                            names.join(", ")
                        )
                    })
            }
        }
    };
}

mod alphabet;
mod inventory;

pub use alphabet::{Alphabet, Alphabets, UnknownAlphabet, UnknownSymbol, DEFAULT_ALPHABETS};
pub use inventory::{
    Articulation, Contact, Dominance, Durations, Inventory, Phoneme, PhonemeClass, Table2Class,
    Tongue, DEFAULT_INVENTORY, PAUSE, SILENCE,
};

/// A phoneme data file (inventory or alphabets) that cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{source_name}: {message}")]
pub struct PhonemeFileError {
    /// The name the caller gave the text (a file name, or "embedded inventory.toml").
    pub source_name: String,
    /// What is wrong, with the TOML line when known.
    pub message: String,
}

impl PhonemeFileError {
    fn new(source_name: &str, message: impl Into<String>) -> Self {
        PhonemeFileError {
            source_name: source_name.to_string(),
            message: message.into(),
        }
    }

    fn toml(source_name: &str, text: &str, e: &toml::de::Error) -> Self {
        let reason = e.message().trim().to_string();
        let message = match e.span() {
            Some(span) => {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                format!("line {line}: {reason}")
            }
            None => reason,
        };
        Self::new(source_name, message)
    }
}

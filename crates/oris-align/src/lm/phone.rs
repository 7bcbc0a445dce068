//! The phone language model: an [`NgramModel`] over phone names bound to an acoustic model's
//! CI phones, as pocketsphinx's allphone search reads `en-us-phone.lm.bin`.
//!
//! Contract: [`PhoneLm::load`] reads the model ([`super::DEBIAN_PHONE_LM`] on Debian) and
//! maps each CI phone to its word (fillers and phones the model lacks to `SIL`);
//! [`PhoneLm::log_prob`] scores a phone after phones. The n-gram lookups are the model's own,
//! reached through `Deref`.

use std::path::Path;

use super::{NgramModel, DEBIAN_PHONE_LM};
use crate::model::{Mdef, ModelError};

/// An n-gram language model over phone names, bound to an acoustic model's CI phones; the
/// model's own lookups are reached through it (`Deref`).
#[derive(Clone, Debug)]
pub struct PhoneLm {
    lm: NgramModel,
    /// Each CI phone's word (fillers and phones the model lacks as `SIL`, as pocketsphinx's
    /// allphone search maps them); `u32::MAX` when neither is there.
    ci_word: Vec<u32>,
}

impl std::ops::Deref for PhoneLm {
    type Target = NgramModel;
    fn deref(&self) -> &NgramModel {
        &self.lm
    }
}

impl PhoneLm {
    /// Reads the model in `path` for the CI phones of `mdef`.
    pub fn load(path: &Path, mdef: &Mdef) -> Result<PhoneLm, ModelError> {
        Ok(PhoneLm::bind(NgramModel::load(path)?, mdef))
    }

    /// Reads Debian's en-us phone model ([`DEBIAN_PHONE_LM`]).
    pub fn load_debian(mdef: &Mdef) -> Result<PhoneLm, ModelError> {
        PhoneLm::load(Path::new(DEBIAN_PHONE_LM), mdef)
    }

    /// Reads the model from the bytes of `file` (see the module contract).
    pub fn parse(file: &Path, data: &[u8], mdef: &Mdef) -> Result<PhoneLm, ModelError> {
        Ok(PhoneLm::bind(NgramModel::parse(file, data)?, mdef))
    }

    /// The model with each of `mdef`'s CI phones bound to its word.
    fn bind(lm: NgramModel, mdef: &Mdef) -> PhoneLm {
        let sil_word = mdef
            .silence()
            .and_then(|s| lm.word(&mdef.ci_phones()[s as usize]));
        let ci_word = mdef
            .ci_phones()
            .iter()
            .enumerate()
            .map(|(ci, name)| {
                let own = lm.word(name);
                let filler = mdef.is_filler(ci as u16);
                match (own, filler) {
                    (Some(w), false) => w,
                    _ => own.or(sil_word).unwrap_or(u32::MAX),
                }
            })
            .collect();
        PhoneLm { lm, ci_word }
    }

    /// The word a CI phone is scored as: its own name, or `SIL` for fillers (`+NSN+`,
    /// `+SPN+`) and phones the model lacks, as pocketsphinx's allphone search does; `None`
    /// when neither is there or `ci` is not a phone of the acoustic model it was read for.
    pub fn ci_word(&self, ci: u16) -> Option<u32> {
        self.ci_word
            .get(usize::from(ci))
            .copied()
            .filter(|&w| w != u32::MAX)
    }

    /// The natural-log probability of CI phone `phone` after the CI phones `history` (oldest
    /// first), the phones scored as [`PhoneLm::ci_word`] says: a trigram model uses the last
    /// two phones. A phone with no word gives `-inf`; one in the history ends it there.
    pub fn log_prob(&self, history: &[u16], phone: u16) -> f32 {
        let Some(w) = self.ci_word(phone) else {
            return f32::NEG_INFINITY;
        };
        let mut h: Vec<u32> = Vec::with_capacity(history.len());
        for &p in history.iter().rev().take(self.order - 1) {
            match self.ci_word(p) {
                Some(x) => h.push(x),
                None => break,
            }
        }
        h.reverse();
        self.word_log_prob(&h, w)
    }
}

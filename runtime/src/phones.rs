//! The phone inventory: the 39 ARPAbet phones of CMUdict without stress marks, plus `sil`
//! (silence) and `sp` (short pause) — 41 symbols, the text branch's one-hot alphabet.
//!
//! The index of a phone is part of the model format: ARPAbet phones in alphabetical order
//! (`aa` = 0 … `zh` = 38), then `sil` = 39 and `sp` = 40.
//!
//! ```
//! use speechface::phones::Phone;
//! let p = Phone::parse("AH").unwrap();
//! assert_eq!((p.name(), p.index()), ("ah", 2));
//! assert_eq!(Phone::parse("sil"), Some(Phone::SIL));
//! assert_eq!(Phone::parse("AH0"), None); // stress marks belong to the label mappings
//! ```

use core::fmt;

/// Number of symbols in the inventory.
pub const PHONE_COUNT: usize = 41;

/// The symbols, by index.
pub const PHONE_NAMES: [&str; PHONE_COUNT] = [
    "aa", "ae", "ah", "ao", "aw", "ay", "b", "ch", "d", "dh", "eh", "er", "ey", "f", "g", "hh",
    "ih", "iy", "jh", "k", "l", "m", "n", "ng", "ow", "oy", "p", "r", "s", "sh", "t", "th", "uh",
    "uw", "v", "w", "y", "z", "zh", "sil", "sp",
];

/// One symbol of the inventory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Phone(u8);

impl Phone {
    /// Silence (utterance edges, long pauses).
    pub const SIL: Phone = Phone(39);
    /// Short pause between words.
    pub const SP: Phone = Phone(40);

    /// The phone with index `index`, if there is one.
    pub const fn from_index(index: usize) -> Option<Phone> {
        if index < PHONE_COUNT {
            Some(Phone(index as u8))
        } else {
            None
        }
    }

    /// Its index, `0..PHONE_COUNT`.
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    /// Its name, lower case (`"aa"`, …, `"sil"`, `"sp"`).
    pub fn name(self) -> &'static str {
        PHONE_NAMES.get(self.index()).copied().unwrap_or("?")
    }

    /// The phone named `name`, ignoring ASCII case; `None` for anything else (stress digits
    /// included: mapping aligner output is the host tools' job).
    pub fn parse(name: &str) -> Option<Phone> {
        PHONE_NAMES
            .iter()
            .position(|n| n.eq_ignore_ascii_case(name))
            .and_then(Phone::from_index)
    }

    /// Whether it is silence or a pause.
    pub const fn is_silence(self) -> bool {
        self.0 == Self::SIL.0 || self.0 == Self::SP.0
    }

    /// Whether it closes the lips: `p`, `b`, `m`.
    pub fn is_bilabial(self) -> bool {
        matches!(self.name(), "p" | "b" | "m")
    }

    /// Every phone, by index.
    pub fn all() -> impl Iterator<Item = Phone> {
        (0..PHONE_COUNT as u8).map(Phone)
    }
}

impl fmt::Display for Phone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inventory_is_39_arpabet_plus_sil_and_sp() {
        assert_eq!(PHONE_NAMES.len(), 41);
        let mut sorted = PHONE_NAMES[..39].to_vec();
        sorted.sort();
        assert_eq!(
            sorted,
            PHONE_NAMES[..39],
            "ARPAbet part in alphabetical order"
        );
        for (i, n) in PHONE_NAMES.iter().enumerate() {
            let p = Phone::parse(n).unwrap();
            assert_eq!(p.index(), i);
            assert_eq!(Phone::parse(&n.to_uppercase()), Some(p));
            assert_eq!(p.to_string(), *n);
        }
        assert_eq!(Phone::all().count(), 41);
        assert!(Phone::from_index(41).is_none());
        assert!(
            Phone::parse("ax").is_none()
                && Phone::parse("").is_none()
                && Phone::parse("pau").is_none()
        );
        assert_eq!(Phone::all().filter(|p| p.is_bilabial()).count(), 3);
        assert_eq!(
            Phone::all().filter(|p| p.is_silence()).collect::<Vec<_>>(),
            [Phone::SIL, Phone::SP]
        );
    }
}

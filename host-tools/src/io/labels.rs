//! Phone labels as real aligners and synthesisers write them, mapped into the runtime's
//! 41-symbol inventory ([`speechface::phones`]).
//!
//! | source | file | phone names |
//! |---|---|---|
//! | Montreal Forced Aligner | Praat TextGrid, tier `phones` | ARPAbet with stress digits (`AH0`), `sil`, `sp`, `spn`, empty = silence |
//! | HTK / HTS | `.lab`: `start end label`, 100 ns units; full-context labels (`a^b-PHONE+c=d…`) or plain | lower-case ARPAbet, `pau`, `sil` |
//! | pocketsphinx | TSV `start end PHONE [word]`, seconds | upper-case ARPAbet, `SIL`, fillers `+NSN+` … |
//! | Festival | `utt.save.segs`: `end 100 phone`, seconds | radio phone set (ARPAbet plus `ax`, `axr`, `dx`, `el`, `em`, `en`, `nx`, `hv`, `ix`, `ux`), `pau`, `h#` |
//! | espeak-ng | phoneme mnemonics (`tS`, `aI`, `3:` …) | see [`map_espeak`] |
//!
//! Pauses (`pau`, empty intervals, fillers, `spn`) become `sil` at the edges of an utterance and
//! `sp` inside it; explicit `sil` and `sp` stay as they are.

use std::path::{Path, PathBuf};

use speechface::phones::Phone;

use crate::Error;

/// A labelled stretch of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhoneSegment {
    /// Start, in seconds.
    pub start: f64,
    /// End, in seconds.
    pub end: f64,
    /// The phone.
    pub phone: Phone,
}

/// A word with its time span (GRID `.align` files).
#[derive(Debug, Clone, PartialEq)]
pub struct WordSegment {
    /// Start, in seconds.
    pub start: f64,
    /// End, in seconds.
    pub end: f64,
    /// The word as written in the file.
    pub word: String,
}

/// What a label maps to before pauses are resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mapped {
    /// A phone of the inventory.
    Phone(Phone),
    /// A pause or non-speech event: `sil` at the utterance's edges, `sp` inside.
    Pause,
}

/// An error in a label file: which file, which line, what was wrong, and what to do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}: {message}", path.display())]
pub struct LabelError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line number (0 when the problem is the whole file).
    pub line: usize,
    /// What was wrong, and the fix.
    pub message: String,
}

/// Maps an ARPAbet-family label (MFA, HTK/HTS, pocketsphinx, Festival; any case, stress digits
/// allowed) into the inventory.
pub fn map_arpabet(label: &str) -> Option<Mapped> {
    let l = label.trim();
    if l.is_empty() {
        return Some(Mapped::Pause);
    }
    let lower = l.to_ascii_lowercase();
    match lower.as_str() {
        "sil" | "silence" => return Some(Mapped::Phone(Phone::SIL)),
        "sp" => return Some(Mapped::Phone(Phone::SP)),
        // pocketsphinx marks silences and utterance edges as words: `<sil>`, `<s>`, `</s>`.
        "pau" | "h#" | "spn" | "brth" | "#" | "<eps>" | "sil_s" | "<sil>" | "<s>" | "</s>" => {
            return Some(Mapped::Pause);
        }
        _ => {}
    }
    if lower.starts_with('+') && lower.ends_with('+') && lower.len() > 2 {
        return Some(Mapped::Pause); // pocketsphinx fillers: +NSN+, +SPN+, +BREATH+ …
    }
    let base = lower.trim_end_matches(['0', '1', '2']);
    let name = match base {
        "ax" | "ix" => "ah",
        "axr" => "er",
        "dx" => "d",
        "el" => "l",
        "em" => "m",
        "en" | "nx" => "n",
        "hv" => "hh",
        "ux" => "uw",
        other => other,
    };
    Phone::parse(name).map(Mapped::Phone)
}

/// Maps an espeak-ng English phoneme mnemonic (stress and length marks `'` `,` `%` `=` stripped)
/// into the inventory; `_` pauses map to [`Mapped::Pause`].
pub fn map_espeak(label: &str) -> Option<Mapped> {
    let l = label.trim().trim_start_matches(['\'', ',', '%', '=']);
    if l.is_empty() || l.starts_with('_') {
        return Some(Mapped::Pause);
    }
    let name = match l {
        "a" | "a#" | "aa" => "ae",
        "A:" | "A@" | "A" | "0" | "0#" => "aa",
        "aI" | "aI@" | "aI3" => "ay",
        "aU" | "aU@" => "aw",
        "@" | "@2" | "@5" | "a2" | "V" => "ah",
        "@L" => "l",
        "3:" | "3" | "@r" => "er",
        "E" | "E2" | "e" | "e@" => "eh",
        "eI" => "ey",
        "I" | "I2" | "I#" | "i@" | "i@3" => "ih",
        "i" | "i:" => "iy",
        "O:" | "O@" | "O" | "o@" => "ao",
        "OI" => "oy",
        "oU" | "o" | "oU#" => "ow",
        "U" | "U@" => "uh",
        "u:" | "u" => "uw",
        "b" => "b",
        "d" | "d#" => "d",
        "D" => "dh",
        "dZ" => "jh",
        "f" => "f",
        "g" => "g",
        "h" => "hh",
        "j" => "y",
        "k" => "k",
        "l" | "l/2" => "l",
        "m" => "m",
        "n" => "n",
        "N" => "ng",
        "p" => "p",
        "r" | "r-" | "*" => "r",
        "s" => "s",
        "S" => "sh",
        "t" | "t#" | "?" => "t",
        "T" => "th",
        "tS" => "ch",
        "v" => "v",
        "w" => "w",
        "z" => "z",
        "Z" => "zh",
        _ => return None,
    };
    Phone::parse(name).map(Mapped::Phone)
}

/// Turns mapped segments into phone segments: pauses become `sil` when first or last, `sp` inside.
pub fn resolve_pauses(segments: &[(f64, f64, Mapped)]) -> Vec<PhoneSegment> {
    let last = segments.len().saturating_sub(1);
    segments
        .iter()
        .enumerate()
        .map(|(i, &(start, end, m))| PhoneSegment {
            start,
            end,
            phone: match m {
                Mapped::Phone(p) => p,
                Mapped::Pause if i == 0 || i == last => Phone::SIL,
                Mapped::Pause => Phone::SP,
            },
        })
        .collect()
}

fn err(path: &Path, line: usize, message: impl Into<String>) -> LabelError {
    LabelError {
        path: path.to_owned(),
        line,
        message: message.into(),
    }
}

fn unknown(path: &Path, line: usize, label: &str) -> LabelError {
    err(
        path,
        line,
        format!(
            "unknown phone label {label:?}: expected ARPAbet (39 phones, stress digits allowed), \
             sil, sp or a pause; fix the label or map it in host-tools/src/io/labels.rs"
        ),
    )
}

fn read(path: &Path) -> Result<String, LabelError> {
    std::fs::read_to_string(path).map_err(|e| err(path, 0, format!("cannot read: {e}")))
}

fn number(path: &Path, line: usize, field: &str, what: &str) -> Result<f64, LabelError> {
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(err(path, line, format!("{what} {field:?} is not a number"))),
    }
}

/// Checks that segments are ordered and non-overlapping (a small rounding overlap is tolerated).
fn check_order(path: &Path, segs: &[(usize, f64, f64, Mapped)]) -> Result<(), LabelError> {
    let mut prev_end = f64::NEG_INFINITY;
    for &(line, start, end, _) in segs {
        // Also what keeps NaN from passing the order checks below (every comparison with it is
        // false).
        for (what, t) in [("start", start), ("end", end)] {
            if !(t.is_finite() && (0.0..=1e9).contains(&t)) {
                return Err(err(
                    path,
                    line,
                    format!("{what} time {t} is not a time in seconds from 0 to 1e9"),
                ));
            }
        }
        if end < start {
            return Err(err(
                path,
                line,
                format!("segment ends ({end} s) before it starts ({start} s)"),
            ));
        }
        if start < prev_end - 1e-3 {
            return Err(err(
                path,
                line,
                format!("segment starts at {start} s, before the previous one ends ({prev_end} s)"),
            ));
        }
        prev_end = end;
    }
    if segs.is_empty() {
        return Err(err(path, 0, "no phone segments"));
    }
    Ok(())
}

fn finish(
    path: &Path,
    segs: Vec<(usize, f64, f64, Mapped)>,
) -> Result<Vec<PhoneSegment>, LabelError> {
    check_order(path, &segs)?;
    let plain: Vec<_> = segs.into_iter().map(|(_, s, e, m)| (s, e, m)).collect();
    Ok(resolve_pauses(&plain))
}

/// Reads an HTK/HTS `.lab` file: `start end label` per line, times in 100 ns units; a
/// full-context label's phone is the text between `-` and `+`.
pub fn read_htk_lab(path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    parse_htk_lab(&read(path)?, path)
}

/// [`read_htk_lab`] on the file's text (`path` names it in errors).
pub fn parse_htk_lab(text: &str, path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    parse_start_end_label(
        text,
        path,
        1e7,
        full_context_phone,
        "expected `start end label` (times in 100 ns units)",
    )
}

/// Parses `start end label …` lines (times divided by `units_per_second`; blank and `#` lines
/// skipped), the phone being `phone_of(label)`.
fn parse_start_end_label(
    text: &str,
    path: &Path,
    units_per_second: f64,
    phone_of: fn(&str) -> &str,
    usage: &str,
) -> Result<Vec<PhoneSegment>, LabelError> {
    let mut segs = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let fields: Vec<&str> = raw.split_whitespace().collect();
        match fields.as_slice() {
            [] => continue,
            [first, ..] if first.starts_with('#') => continue,
            [start, end, label, ..] => {
                let start = number(path, line, start, "start time")? / units_per_second;
                let end = number(path, line, end, "end time")? / units_per_second;
                let phone = phone_of(label);
                let mapped = map_arpabet(phone).ok_or_else(|| unknown(path, line, phone))?;
                segs.push((line, start, end, mapped));
            }
            _ => return Err(err(path, line, usage)),
        }
    }
    finish(path, segs)
}

/// The phone of an HTS full-context label (`x^y-PHONE+z=…`), or the label itself.
fn full_context_phone(label: &str) -> &str {
    match (label.find('-'), label.find('+')) {
        (Some(a), Some(b)) if a < b => &label[a + 1..b],
        _ => label,
    }
}

/// Reads a pocketsphinx-style TSV: `start end PHONE [word …]` per line, times in seconds.
pub fn read_tsv(path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    parse_tsv(&read(path)?, path)
}

/// [`read_tsv`] on the file's text (`path` names it in errors).
pub fn parse_tsv(text: &str, path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    parse_start_end_label(
        text,
        path,
        1.0,
        |l| l,
        "expected `start end PHONE [word]` (seconds)",
    )
}

/// Reads Festival's `utt.save.segs` output: a header ending in a `#` line, then `end 100 phone`
/// per line (end times in seconds; each segment starts where the previous ended).
pub fn read_festival_segs(path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    parse_festival_segs(&read(path)?, path)
}

/// [`read_festival_segs`] on the file's text (`path` names it in errors).
pub fn parse_festival_segs(text: &str, path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    let mut segs = Vec::new();
    let mut in_body = !text.lines().any(|l| l.trim() == "#");
    let mut start = 0.0;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        if !in_body {
            in_body = raw.trim() == "#";
            continue;
        }
        let fields: Vec<&str> = raw.split_whitespace().collect();
        match fields.as_slice() {
            [] => continue,
            [end, _, label, ..] => {
                let end = number(path, line, end, "end time")?;
                let mapped = map_arpabet(label).ok_or_else(|| unknown(path, line, label))?;
                segs.push((line, start, end, mapped));
                start = end;
            }
            _ => return Err(err(path, line, "expected `end 100 phone`")),
        }
    }
    finish(path, segs)
}

/// Reads the phone tier of a Praat TextGrid (long or short text format): the tier named
/// `phones` (MFA), or else `phone`, or else the only interval tier.
pub fn read_textgrid(path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    parse_textgrid_phones(&read(path)?, path)
}

/// [`read_textgrid`] on the file's text (`path` names it in errors).
pub fn parse_textgrid_phones(text: &str, path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    let tiers = parse_textgrid(text).map_err(|m| err(path, 0, format!("not a TextGrid: {m}")))?;
    let pick = tiers
        .iter()
        .position(|t| t.name.eq_ignore_ascii_case("phones"))
        .or_else(|| {
            tiers
                .iter()
                .position(|t| t.name.eq_ignore_ascii_case("phone"))
        })
        .or_else(|| (tiers.len() == 1).then_some(0))
        .ok_or_else(|| {
            let names: Vec<&str> = tiers.iter().map(|t| t.name.as_str()).collect();
            err(
                path,
                0,
                format!(
                    "no tier named \"phones\" (tiers: {names:?}); run MFA with its default output"
                ),
            )
        })?;
    let mut segs = Vec::new();
    for &(line, start, end, ref label) in &tiers[pick].intervals {
        let mapped = map_arpabet(label).ok_or_else(|| unknown(path, line, label))?;
        segs.push((line, start, end, mapped));
    }
    finish(path, segs)
}

struct Tier {
    name: String,
    /// (line of the label, start, end, label)
    intervals: Vec<(usize, f64, f64, String)>,
}

enum Token {
    Num(f64),
    Str(String),
}

/// Tokens of a TextGrid: quoted strings and free-standing numbers, each with its line; keys
/// (`xmin =`), indices (`[3]:`) and flags (`<exists>`) are skipped, which makes the long and
/// short text formats the same token sequence.
fn textgrid_tokens(text: &str) -> Vec<(usize, Token)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut chars = line.char_indices().peekable();
        while let Some((pos, c)) = chars.next() {
            if c == '"' {
                let mut s = String::new();
                while let Some((_, c)) = chars.next() {
                    if c == '"' {
                        if chars.peek().is_some_and(|&(_, n)| n == '"') {
                            chars.next();
                            s.push('"');
                        } else {
                            break;
                        }
                    } else {
                        s.push(c);
                    }
                }
                out.push((i + 1, Token::Str(s)));
            } else if c == '[' {
                for (_, c) in chars.by_ref() {
                    if c == ']' {
                        break;
                    }
                }
            } else if c.is_ascii_digit() || c == '-' || c == '.' {
                let prev_is_word = line[..pos]
                    .chars()
                    .last()
                    .is_some_and(|p| p.is_alphanumeric() || p == '_');
                let mut end = pos + c.len_utf8();
                while let Some(&(p, n)) = chars.peek() {
                    if n.is_ascii_alphanumeric() || n == '.' || n == '-' || n == '+' {
                        end = p + n.len_utf8();
                        chars.next();
                    } else {
                        break;
                    }
                }
                if !prev_is_word && let Ok(v) = line[pos..end].parse::<f64>() {
                    out.push((i + 1, Token::Num(v)));
                }
            }
        }
    }
    out
}

fn parse_textgrid(text: &str) -> Result<Vec<Tier>, String> {
    let tokens = textgrid_tokens(text);
    let mut it = tokens.into_iter();
    let next_str = |it: &mut std::vec::IntoIter<(usize, Token)>, what: &str| match it.next() {
        Some((_, Token::Str(s))) => Ok(s),
        _ => Err(format!("expected {what}")),
    };
    let num = |it: &mut std::vec::IntoIter<(usize, Token)>, what: &str| match it.next() {
        Some((line, Token::Num(v))) => Ok((line, v)),
        _ => Err(format!("expected {what}")),
    };
    if next_str(&mut it, "\"ooTextFile\"")? != "ooTextFile"
        || next_str(&mut it, "\"TextGrid\"")? != "TextGrid"
    {
        return Err(
            "missing the `File type = \"ooTextFile\"` / `Object class = \"TextGrid\"` header"
                .into(),
        );
    }
    num(&mut it, "xmin")?;
    num(&mut it, "xmax")?;
    let (_, n_tiers) = num(&mut it, "tier count")?;
    let mut tiers = Vec::new();
    for _ in 0..n_tiers as usize {
        let class = next_str(&mut it, "tier class")?;
        let name = next_str(&mut it, "tier name")?;
        num(&mut it, "tier xmin")?;
        num(&mut it, "tier xmax")?;
        let (_, n) = num(&mut it, "interval count")?;
        let mut intervals = Vec::new();
        for _ in 0..n as usize {
            if class == "IntervalTier" {
                let (line, a) = num(&mut it, "interval xmin")?;
                let (_, b) = num(&mut it, "interval xmax")?;
                let label = next_str(&mut it, "interval text")?;
                intervals.push((line, a, b, label));
            } else {
                num(&mut it, "point time")?;
                next_str(&mut it, "point mark")?;
            }
        }
        if class == "IntervalTier" {
            tiers.push(Tier { name, intervals });
        }
    }
    Ok(tiers)
}

/// Reads a GRID word alignment (`.align`): `start end word` per line, times in 25 kHz samples.
pub fn read_grid_align(path: &Path) -> Result<Vec<WordSegment>, LabelError> {
    let text = read(path)?;
    let mut words = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let fields: Vec<&str> = raw.split_whitespace().collect();
        match fields.as_slice() {
            [] => continue,
            [start, end, word] => words.push(WordSegment {
                start: number(path, line, start, "start")? / 25_000.0,
                end: number(path, line, end, "end")? / 25_000.0,
                word: (*word).to_owned(),
            }),
            _ => {
                return Err(err(
                    path,
                    line,
                    "expected `start end word` (times in 25 kHz samples)",
                ));
            }
        }
    }
    if words.is_empty() {
        return Err(err(path, 0, "no words"));
    }
    Ok(words)
}

/// Reads a phone alignment in whichever format its extension says: `.TextGrid`, `.lab` (HTK/HTS),
/// `.segs` (Festival), `.tsv`/`.txt` (pocketsphinx-style).
pub fn read_any(path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    // The extension is checked before the file is read, so a wrong name fails fast.
    format_of(path)?;
    parse_any(&read(path)?, path)
}

/// [`read_any`] on the file's text: `path`'s extension picks the format and names it in errors.
/// Whatever the text, the result is segments or an error, never a panic (fuzzed and
/// mutation-tested).
pub fn parse_any(text: &str, path: &Path) -> Result<Vec<PhoneSegment>, LabelError> {
    match format_of(path)? {
        Format::TextGrid => parse_textgrid_phones(text, path),
        Format::Htk => parse_htk_lab(text, path),
        Format::Festival => parse_festival_segs(text, path),
        Format::Tsv => parse_tsv(text, path),
    }
}

enum Format {
    TextGrid,
    Htk,
    Festival,
    Tsv,
}

fn format_of(path: &Path) -> Result<Format, LabelError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "textgrid" => Ok(Format::TextGrid),
        "lab" => Ok(Format::Htk),
        "segs" => Ok(Format::Festival),
        "tsv" | "txt" => Ok(Format::Tsv),
        _ => Err(err(
            path,
            0,
            "unknown alignment format: use .TextGrid (MFA), .lab (HTK/HTS), .segs (Festival) or .tsv",
        )),
    }
}

/// A clip: audio and its reference phones.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// Name (the WAV's stem).
    pub name: String,
    /// The WAV file.
    pub wav: PathBuf,
    /// The phone alignment.
    pub phones: PathBuf,
}

/// The clips of a folder: every `NAME.wav` with an alignment beside it (`NAME.phones.tsv`,
/// `NAME.tsv`, `NAME.TextGrid`, `NAME.lab` or `NAME_phone.lab`), by name.
pub fn clips_in(dir: &Path) -> Result<Vec<Clip>, Error> {
    let io = |source| Error::Io {
        path: dir.to_owned(),
        source,
    };
    let mut clips = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let wav = entry.map_err(io)?.path();
        if wav.extension().and_then(|e| e.to_str()) != Some("wav") {
            continue;
        }
        let Some(name) = wav.file_stem().and_then(|s| s.to_str()).map(str::to_owned) else {
            continue;
        };
        let phones = [
            format!("{name}.phones.tsv"),
            format!("{name}.tsv"),
            format!("{name}.TextGrid"),
            format!("{name}.lab"),
            format!("{name}_phone.lab"),
        ]
        .into_iter()
        .map(|f| dir.join(f))
        .find(|p| p.is_file());
        if let Some(phones) = phones {
            clips.push(Clip { name, wav, phones });
        }
    }
    clips.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(clips)
}

/// The phone at time `t` (seconds): the segment containing it, `sil` outside every segment.
pub fn phone_at(segments: &[PhoneSegment], t: f64) -> Phone {
    let i = segments.partition_point(|s| s.end <= t);
    match segments.get(i) {
        Some(s) if s.start <= t => s.phone,
        _ => Phone::SIL,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_files::tmp_file as tmp;

    fn names(segs: &[PhoneSegment]) -> Vec<&'static str> {
        segs.iter().map(|s| s.phone.name()).collect()
    }

    #[test]
    fn arpabet_family_maps() {
        let p = |n: &str| Mapped::Phone(Phone::parse(n).unwrap());
        assert_eq!(map_arpabet("AH0"), Some(p("ah")));
        assert_eq!(map_arpabet("ax"), Some(p("ah")));
        assert_eq!(map_arpabet("ER1"), Some(p("er")));
        assert_eq!(map_arpabet("axr"), Some(p("er")));
        assert_eq!(map_arpabet("SIL"), Some(Mapped::Phone(Phone::SIL)));
        assert_eq!(map_arpabet("sp"), Some(Mapped::Phone(Phone::SP)));
        for pause in ["pau", "", "spn", "+NSN+", "+BREATH+", "h#"] {
            assert_eq!(map_arpabet(pause), Some(Mapped::Pause), "{pause}");
        }
        assert_eq!(map_arpabet("<sil>"), Some(Mapped::Pause));
        assert_eq!(map_arpabet("</s>"), Some(Mapped::Pause));
        assert_eq!(map_arpabet("xyz"), None);
        assert_eq!(map_arpabet("AH7"), None);
    }

    #[test]
    fn espeak_mnemonics_map_case_sensitively() {
        let p = |n: &str| Some(Mapped::Phone(Phone::parse(n).unwrap()));
        assert_eq!(map_espeak("S"), p("sh"));
        assert_eq!(map_espeak("s"), p("s"));
        assert_eq!(map_espeak("N"), p("ng"));
        assert_eq!(map_espeak("'aI"), p("ay"));
        assert_eq!(map_espeak("tS"), p("ch"));
        assert_eq!(map_espeak("3:"), p("er"));
        assert_eq!(map_espeak("_:"), Some(Mapped::Pause));
        assert_eq!(map_espeak("Q"), None);
    }

    #[test]
    fn hts_full_context_labels() {
        let p = tmp(
            "a.lab",
            "0 1300000 x^x-sil+hh=iy@x\n1300000 2050000 x^sil-hh+iy=t@1\n2050000 2700000 sil^hh-iy+t=er\n2700000 3000000 iy^t-pau+er\n3000000 3500000 t^pau-ax+er\n3500000 4000000 x^ax-pau+x\n",
        );
        let segs = read_htk_lab(&p).unwrap();
        assert_eq!(names(&segs), ["sil", "hh", "iy", "sp", "ah", "sil"]);
        assert!((segs[1].start - 0.13).abs() < 1e-12 && (segs[1].end - 0.205).abs() < 1e-12);
    }

    #[test]
    fn unknown_labels_name_the_file_and_line() {
        let p = tmp("bad.lab", "0 100 sil\n100 200 qq\n");
        let e = read_htk_lab(&p).unwrap_err();
        assert_eq!(e.line, 2);
        let msg = e.to_string();
        assert!(msg.contains("bad.lab:2") && msg.contains("\"qq\""), "{msg}");
        let p = tmp("bad.tsv", "0.0 0.1 SIL\n0.1 x AH\n");
        assert_eq!(read_tsv(&p).unwrap_err().line, 2);
        let p = tmp("order.tsv", "0.0 0.5 SIL\n0.2 0.6 AH\n");
        assert!(
            read_tsv(&p)
                .unwrap_err()
                .message
                .contains("before the previous one ends")
        );
    }

    #[test]
    fn pocketsphinx_tsv_and_festival_segs() {
        let p = tmp(
            "ps.tsv",
            "0.000\t0.130\tSIL\tsil\n0.130\t0.200\tHH\the\n0.200\t0.270\tIY\the\n0.270\t0.300\t+NSN+\t+nsn+\n0.300\t0.400\tT\tturned\n0.400\t0.500\tSIL\tsil\n",
        );
        assert_eq!(
            names(&read_tsv(&p).unwrap()),
            ["sil", "hh", "iy", "sp", "t", "sil"]
        );
        let p = tmp(
            "f.segs",
            "separator ;\nnfields 1\n#\n0.210 100 pau\n0.290 100 b\n0.370 100 ih\n0.450 100 n\n0.600 100 pau\n",
        );
        let segs = read_festival_segs(&p).unwrap();
        assert_eq!(names(&segs), ["sil", "b", "ih", "n", "sil"]);
        assert!((segs[1].start - 0.21).abs() < 1e-12 && (segs[1].end - 0.29).abs() < 1e-12);
    }

    const LONG_TEXTGRID: &str = r#"File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0
xmax = 0.6
tiers? <exists>
size = 2
item []:
    item [1]:
        class = "IntervalTier"
        name = "words"
        xmin = 0
        xmax = 0.6
        intervals: size = 1
        intervals [1]:
            xmin = 0
            xmax = 0.6
            text = "bin"
    item [2]:
        class = "IntervalTier"
        name = "phones"
        xmin = 0
        xmax = 0.6
        intervals: size = 5
        intervals [1]:
            xmin = 0
            xmax = 0.1
            text = ""
        intervals [2]:
            xmin = 0.1
            xmax = 0.2
            text = "B"
        intervals [3]:
            xmin = 0.2
            xmax = 0.35
            text = "IH1"
        intervals [4]:
            xmin = 0.35
            xmax = 0.5
            text = "N"
        intervals [5]:
            xmin = 0.5
            xmax = 0.6
            text = "sil"
"#;

    #[test]
    fn textgrid_long_and_short_formats() {
        let p = tmp("a.TextGrid", LONG_TEXTGRID);
        let segs = read_textgrid(&p).unwrap();
        assert_eq!(names(&segs), ["sil", "b", "ih", "n", "sil"]);
        assert!((segs[2].start - 0.2).abs() < 1e-12 && (segs[2].end - 0.35).abs() < 1e-12);
        let short = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n0.3\n<exists>\n1\n\"IntervalTier\"\n\"phones\"\n0\n0.3\n2\n0\n0.1\n\"M\"\n0.1\n0.3\n\"AA1\"\n";
        let p = tmp("b.TextGrid", short);
        assert_eq!(names(&read_textgrid(&p).unwrap()), ["m", "aa"]);
        let p = tmp("c.TextGrid", "not a textgrid");
        assert!(
            read_textgrid(&p)
                .unwrap_err()
                .message
                .contains("not a TextGrid")
        );
    }

    #[test]
    fn textgrid_times_that_are_not_times_are_refused_naming_the_line() {
        for bad in ["-nan", "nan", "-inf", "inf", "-0.5", "2e9"] {
            let text = format!(
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n0.3\n<exists>\n1\n\"IntervalTier\"\n\"phones\"\n0\n0.3\n2\n0\n0.1\n\"M\"\n{bad}\n0.3\n\"AA1\"\n"
            );
            let p = tmp("bad.TextGrid", &text);
            let e = read_textgrid(&p).unwrap_err();
            if bad.starts_with(|c: char| c.is_ascii_alphabetic()) {
                // A bare word is no number token at all.
                assert!(e.message.contains("not a TextGrid"), "{bad}: {e}");
            } else {
                assert!(e.line > 0 && e.message.contains("not a time"), "{bad}: {e}");
            }
        }
    }

    #[test]
    fn grid_align_is_in_25k_samples() {
        let p = tmp(
            "bbaf2n.align",
            "0 23750 sil\n23750 29500 bin\n29500 34000 blue\n",
        );
        let w = read_grid_align(&p).unwrap();
        assert_eq!(w.len(), 3);
        assert_eq!(w[1].word, "bin");
        assert!((w[1].start - 0.95).abs() < 1e-12 && (w[1].end - 1.18).abs() < 1e-12);
    }

    #[test]
    fn phone_at_finds_the_segment() {
        let s = resolve_pauses(&[
            (0.1, 0.2, Mapped::Phone(Phone::parse("b").unwrap())),
            (0.2, 0.4, Mapped::Phone(Phone::parse("aa").unwrap())),
        ]);
        assert_eq!(phone_at(&s, 0.05), Phone::SIL);
        assert_eq!(phone_at(&s, 0.1).name(), "b");
        assert_eq!(phone_at(&s, 0.2).name(), "aa");
        assert_eq!(phone_at(&s, 0.39).name(), "aa");
        assert_eq!(phone_at(&s, 0.4), Phone::SIL);
    }
}

//! Small corpora in the real datasets' own layouts, built in a temporary folder from the real
//! fixtures in `tests/data/` (ARCTIC speech and labels, carphone dlib tracks).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::data;

/// A temporary folder for one test, removed (with everything in it) when dropped, also when the
/// test fails. Set `SPEECHFACE_KEEP_TMP=1` to keep it for a look: the folder is
/// `$TMPDIR/speechface-NAME-PID`. It derefs to its [`Path`].
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::env::var_os("SPEECHFACE_KEEP_TMP").is_none_or(|v| v.is_empty() || v == "0") {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Sizes small enough for the training tests to run in seconds: the tiny preset with text
/// 2 × 32, 8 + 8 filters, speech 1 × 32, no dropout.
#[cfg(feature = "train")]
pub fn small_sizes() -> speechface_host::train::model::Sizes {
    let mut s = speechface_host::train::model::Sizes::tiny();
    s.text_hidden = vec![32, 32];
    s.speech_hidden = vec![32];
    s.conv[0].filters = 8;
    s.conv[1].filters = 8;
    s.dropout = 0.0;
    s
}

/// A fresh, empty temporary folder for one test, named after `name` and the process (so that
/// test processes running side by side, as under nextest, do not meet); see [`Scratch`].
pub fn tempdir(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("speechface-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// The carphone dlib-68 rows (header and data lines), as in the file.
pub fn carphone_lines() -> (String, Vec<String>) {
    let text = std::fs::read_to_string(data("carphone_dlib68.csv")).unwrap();
    let mut lines = text.lines().map(str::to_owned);
    let header = lines.next().unwrap();
    (header, lines.collect())
}

/// Writes a dlib-68 CSV of `frames` carphone frames (cycling through the face-found ones), with
/// the rows in `blank` emptied as if no face had been found.
pub fn write_dlib_csv(path: &Path, frames: usize, blank: &[usize]) {
    let (header, rows) = carphone_lines();
    let found: Vec<&String> = rows.iter().filter(|r| !r.contains(",,")).collect();
    let mut text = format!("{header}\n");
    for f in 0..frames {
        if blank.contains(&f) {
            writeln!(text, "{f}{}", ",".repeat(136)).unwrap();
        } else {
            let row = found[f % found.len()];
            let (_, rest) = row.split_once(',').unwrap();
            writeln!(text, "{f},{rest}").unwrap();
        }
    }
    std::fs::write(path, text).unwrap();
}

/// A plain folder: the ARCTIC clip, its real HTS labels, and 78 frames (25 fps, 3.1 s) of real
/// carphone landmarks with a two-frame gap.
pub fn folder_corpus(dir: &Path) {
    std::fs::copy(data("arctic_a0009.wav"), dir.join("arctic_a0009.wav")).unwrap();
    std::fs::copy(data("arctic_a0009_phone.lab"), dir.join("arctic_a0009.lab")).unwrap();
    write_dlib_csv(&dir.join("arctic_a0009.landmarks.csv"), 78, &[40, 41]);
}

fn tone(rate: u32, seconds: f64, f0: f64) -> Vec<i16> {
    (0..(seconds * f64::from(rate)) as usize)
        .map(|n| {
            (6000.0 * (2.0 * std::f64::consts::PI * f0 * n as f64 / f64::from(rate)).sin()) as i16
        })
        .collect()
}

/// GRID's layout: `audio_25k/sN/`, `alignments/sN/`, MFA TextGrids in `phones/sN/`, OpenFace
/// landmark CSVs in `landmarks/sN/`; two speakers, two utterances each, 1.2 s at 25 kHz.
pub fn grid_corpus(root: &Path) {
    for (spk, f0) in [("s1", 120.0), ("s2", 180.0)] {
        for d in ["audio_25k", "alignments", "phones", "landmarks"] {
            std::fs::create_dir_all(root.join(d).join(spk)).unwrap();
        }
        for name in ["bbaf2n", "lgaz8p"] {
            speechface_host::io::wav::write_i16(
                &root.join("audio_25k").join(spk).join(format!("{name}.wav")),
                25_000,
                &tone(25_000, 1.2, f0),
            )
            .unwrap();
            let words = if name == "bbaf2n" {
                ["bin", "blue", "at", "f", "two", "now"]
            } else {
                ["lay", "green", "at", "z", "eight", "please"]
            };
            let mut align = String::from("0 5000 sil\n");
            for (i, w) in words.iter().enumerate() {
                writeln!(align, "{} {} {w}", 5000 + i * 4000, 9000 + i * 4000).unwrap();
            }
            writeln!(align, "29000 30000 sil").unwrap();
            std::fs::write(
                root.join("alignments")
                    .join(spk)
                    .join(format!("{name}.align")),
                align,
            )
            .unwrap();
            let phones = [
                ("", 0.0, 0.2),
                ("B", 0.2, 0.3),
                ("IH1", 0.3, 0.4),
                ("N", 0.4, 0.5),
                ("B", 0.5, 0.6),
                ("L", 0.6, 0.7),
                ("UW1", 0.7, 0.9),
                ("sp", 0.9, 1.0),
                ("AE1", 1.0, 1.1),
                ("", 1.1, 1.2),
            ];
            let mut tg = format!(
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1.2\ntiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        xmax = 1.2\n        intervals: size = {}\n",
                phones.len()
            );
            for (i, (p, a, b)) in phones.iter().enumerate() {
                write!(tg, "        intervals [{}]:\n            xmin = {a}\n            xmax = {b}\n            text = \"{p}\"\n", i + 1).unwrap();
            }
            std::fs::write(
                root.join("phones")
                    .join(spk)
                    .join(format!("{name}.TextGrid")),
                tg,
            )
            .unwrap();
            write_openface_csv(
                &root.join("landmarks").join(spk).join(format!("{name}.csv")),
                30,
            );
        }
    }
}

/// An OpenFace 2.0 CSV of `frames` carphone frames (frame 3 with `success` 0).
pub fn write_openface_csv(path: &Path, frames: usize) {
    let (_, rows) = carphone_lines();
    let mut text = String::from("frame, face_id, timestamp, confidence, success");
    for i in 0..68 {
        write!(text, ", x_{i}").unwrap();
    }
    for i in 0..68 {
        write!(text, ", y_{i}").unwrap();
    }
    text.push('\n');
    for (f, row) in rows.iter().take(frames).enumerate() {
        let v: Vec<&str> = row.split(',').skip(1).collect();
        let ok = if f == 3 { 0 } else { 1 };
        write!(text, "{}, 0, {:.3}, 0.98, {ok}", f + 1, f as f64 / 25.0).unwrap();
        for i in 0..68 {
            write!(text, ", {}", v[2 * i]).unwrap();
        }
        for i in 0..68 {
            write!(text, ", {}", v[2 * i + 1]).unwrap();
        }
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

/// SAVEE's layout: `AudioData/DC/{a01,n01,su02}.wav` at 44.1 kHz, HTK labels in
/// `Annotation/DC/`, 36-point landmarks at 60 fps in `landmarks/DC/`.
pub fn savee_corpus(root: &Path) {
    for d in ["AudioData/DC", "Annotation/DC", "landmarks/DC"] {
        std::fs::create_dir_all(root.join(d)).unwrap();
    }
    let (_, rows) = carphone_lines();
    for name in ["a01", "n01", "su02"] {
        speechface_host::io::wav::write_i16(
            &root.join("AudioData/DC").join(format!("{name}.wav")),
            44_100,
            &tone(44_100, 1.0, 110.0),
        )
        .unwrap();
        std::fs::write(
            root.join("Annotation/DC").join(format!("{name}.lab")),
            "0 2000000 sil\n2000000 3500000 dh\n3500000 5000000 ax\n5000000 7000000 k\n7000000 8000000 aa\n8000000 10000000 sil\n",
        )
        .unwrap();
        let mut text = (0..36)
            .map(|i| format!("x{i},y{i}"))
            .collect::<Vec<_>>()
            .join(",");
        text.push('\n');
        for f in 0..60 {
            let v: Vec<&str> = rows[f % 100].split(',').skip(1).collect();
            let pts: Vec<String> = speechface::landmarks::FROM_DLIB68
                .iter()
                .map(|&i| format!("{},{}", v[2 * i], v[2 * i + 1]))
                .collect();
            writeln!(text, "{}", pts.join(",")).unwrap();
        }
        std::fs::write(root.join("landmarks/DC").join(format!("{name}.csv")), text).unwrap();
    }
}

/// The GRID fixture ([`grid_corpus`]) imported and prepared, with speaker s2 held out for
/// validation and no test speakers.
pub struct PreparedGrid {
    /// The prepared folder (`speechface corpus prepare` output).
    pub prep: PathBuf,
    /// The GRID-layout source folder it was imported from.
    pub src: PathBuf,
    /// The prepared data, as `prepare` returned it.
    pub prepared: speechface_host::data::prepare::Prepared,
    /// Owns `src`, the imported corpus and `prep`; they go when this does.
    _root: Scratch,
}

/// Builds a [`PreparedGrid`] in a temporary folder named after `name`.
pub fn prepared_grid(name: &str) -> PreparedGrid {
    prepared_grid_with(name, None)
}

/// [`prepared_grid`] with windows shortened to a lookahead of `lookahead_ms`
/// (`corpus prepare --lookahead-ms`).
pub fn prepared_grid_with(name: &str, lookahead_ms: Option<f64>) -> PreparedGrid {
    use speechface_host::data::corpus::import::{Format, ImportOptions, import};
    use speechface_host::data::prepare::{PrepareOptions, prepare};
    let root = tempdir(name);
    let [src, corpus, prep] = ["src", "corpus", "prep"].map(|d| root.join(d));
    for d in [&src, &corpus, &prep] {
        std::fs::create_dir_all(d).unwrap();
    }
    grid_corpus(&src);
    import(
        &src,
        Format::Grid,
        &ImportOptions::new(Format::Grid),
        &corpus,
    )
    .unwrap();
    let opts = PrepareOptions {
        val_speakers: Some(1),
        test_speakers: Some(0),
        lookahead_ms,
        ..Default::default()
    };
    let prepared = prepare(&corpus, &prep, &opts).unwrap();
    PreparedGrid {
        prep,
        src,
        prepared,
        _root: root,
    }
}

/// burn's CPU random generator is process-wide: tests of one binary that seed it and draw from
/// it (weight initialisation, dropout) take turns through this lock, as separate `speechface
/// train` processes do; otherwise their draws interleave and the weights change from run to run.
pub fn burn_rng_lock() -> std::sync::MutexGuard<'static, ()> {
    static BURN_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());
    BURN_RNG
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

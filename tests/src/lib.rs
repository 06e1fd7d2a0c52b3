//! Shared helpers of the cross-crate tests: fixture paths, CSV reading, and a float64 reference
//! implementation of the MFSC definition (test-only code, written from the definition and sharing
//! nothing with the runtime but the configuration struct).

pub mod firmware;
pub mod fixtures;
pub mod reference;

use std::path::PathBuf;

/// Path of a fixture in `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
}

/// FNV-1a, 64-bit, over the little-endian bytes of `values`, in order (the golden files' hash).
pub fn fnv1a64(values: impl IntoIterator<Item = f32>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// Compares `got` with the golden file `tests/data/{golden}`, or writes it there when
/// `SPEECHFACE_BLESS` is set; `what` names the output in the failure message.
pub fn check_golden(golden: &str, got: &str, what: &str) {
    check_file(&data(golden), got, what);
}

/// [`check_golden`] for a file anywhere in the repository.
pub fn check_file(path: &std::path::Path, got: &str, what: &str) {
    if std::env::var_os("SPEECHFACE_BLESS").is_some() {
        std::fs::write(path, got).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let want = std::fs::read_to_string(path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (create it with SPEECHFACE_BLESS=1)",
            path.display()
        )
    });
    assert_eq!(
        got,
        want,
        "{}: {what} changed; if deliberate, re-bless (see file header)",
        path.display()
    );
}

/// Reads a headerless CSV of numbers (blank lines and `#` comments skipped).
pub fn read_csv(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect()
}

/// The samples of a fixture WAV as `f64` in `[-1, 1)`, with its rate.
pub fn read_wav_f64(name: &str) -> (u32, Vec<f64>) {
    let audio = speechface_host::io::wav::read(&data(name)).unwrap();
    let x = match &audio.pcm {
        speechface_host::io::wav::Pcm::I16(s) => {
            s.iter().map(|&v| f64::from(v) / 32768.0).collect()
        }
        speechface_host::io::wav::Pcm::F32(s) => s.iter().map(|&v| f64::from(v)).collect(),
    };
    (audio.sample_rate, x)
}

/// Runs the runtime's MFSC over a whole signal, one `Vec` per frame.
pub fn runtime_mfsc(
    config: &speechface::mfsc::MfscConfig,
    samples: speechface::mfsc::Samples<'_>,
) -> Vec<Vec<f32>> {
    let mut out = Vec::new();
    speechface::mfsc::extract(config, samples, |f| out.push(f.bands.to_vec())).unwrap();
    out
}

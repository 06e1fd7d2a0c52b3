//! Shared helpers of the cross-crate tests: fixture paths, CSV reading, and a float64 reference
//! implementation of the MFSC definition (test-only code, written from the definition and sharing
//! nothing with the runtime but the configuration struct).

pub mod fixtures;
pub mod reference;

use std::path::PathBuf;

/// Path of a fixture in `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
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
    let audio = speechface_host::wav::read(&data(name)).unwrap();
    let x = match &audio.pcm {
        speechface_host::wav::Pcm::I16(s) => s.iter().map(|&v| f64::from(v) / 32768.0).collect(),
        speechface_host::wav::Pcm::F32(s) => s.iter().map(|&v| f64::from(v)).collect(),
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

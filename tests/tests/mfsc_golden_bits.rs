//! Golden bit patterns of the runtime's MFSC, computed on the host and pinned: any change to the
//! arithmetic (order of operations, tables, libm) shows up here. The firmware-example checks the
//! same bits on a Cortex-M4F.
//!
//! Regenerate after a deliberate change:
//! `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test mfsc_golden_bits`

use std::fmt::Write as _;

use speechface::mfsc::MfscConfig;
use speechface_host::io::wav;
use speechface_tests::{check_golden, data, fnv1a64, runtime_mfsc};

fn render(wav_name: &str, label: &str, config: &MfscConfig) -> String {
    let audio = wav::read(&data(wav_name)).unwrap();
    let frames = runtime_mfsc(config, audio.samples());
    let mut out = String::new();
    writeln!(
        out,
        "# MFSC bits of tests/data/{wav_name} with MfscConfig::{label}: f32 bits in hex."
    )
    .unwrap();
    writeln!(
        out,
        "# fnv1a64 hashes every frame's values (little-endian bytes, in order)."
    )
    .unwrap();
    writeln!(
        out,
        "# Regenerate: SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test mfsc_golden_bits"
    )
    .unwrap();
    writeln!(out, "frames {}", frames.len()).unwrap();
    writeln!(
        out,
        "fnv1a64 {:016x}",
        fnv1a64(frames.iter().flatten().copied())
    )
    .unwrap();
    let last = frames.len() - 1;
    for j in [0, 1, frames.len() / 2, last] {
        let words: Vec<String> = frames[j]
            .iter()
            .map(|v| format!("{:08x}", v.to_bits()))
            .collect();
        writeln!(out, "frame {j} {}", words.join(" ")).unwrap();
    }
    out
}

fn check(wav_name: &str, label: &str, config: MfscConfig, golden: &str) {
    check_golden(golden, &render(wav_name, label, &config), "MFSC bits");
}

#[test]
fn a0009_grid_16k() {
    check(
        "arctic_a0009.wav",
        "grid(16000)",
        MfscConfig::grid(16_000),
        "mfsc_bits_a0009_grid.txt",
    );
}

#[test]
fn a0007_savee_16k() {
    check(
        "arctic_a0007.wav",
        "savee(16000)",
        MfscConfig::savee(16_000),
        "mfsc_bits_a0007_savee.txt",
    );
}

#[test]
fn a0007_grid_44k1() {
    check(
        "arctic_a0007_44k1.wav",
        "grid(44100)",
        MfscConfig::grid(44_100),
        "mfsc_bits_a0007_44k1_grid.txt",
    );
}

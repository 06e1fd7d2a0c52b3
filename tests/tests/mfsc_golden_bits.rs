//! Golden bit patterns of the runtime's MFSC, computed on the host and pinned: any change to the
//! arithmetic (order of operations, tables, libm) shows up here. The firmware-example checks the
//! same bits on a Cortex-M4F.
//!
//! Regenerate after a deliberate change:
//! `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test mfsc_golden_bits`

use std::fmt::Write as _;

use speechface::mfsc::MfscConfig;
use speechface_host::wav;
use speechface_tests::{data, runtime_mfsc};

/// FNV-1a, 64-bit, over the little-endian bytes of every value of every frame, in order.
pub fn fnv1a64(frames: &[Vec<f32>]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in frames.iter().flatten() {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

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
    writeln!(out, "fnv1a64 {:016x}", fnv1a64(&frames)).unwrap();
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
    let got = render(wav_name, label, &config);
    let path = data(golden);
    if std::env::var_os("SPEECHFACE_BLESS").is_some() {
        std::fs::write(&path, &got).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (create it with SPEECHFACE_BLESS=1)",
            path.display()
        )
    });
    assert_eq!(
        got, want,
        "{golden}: MFSC bits changed; if deliberate, re-bless (see file header)"
    );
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

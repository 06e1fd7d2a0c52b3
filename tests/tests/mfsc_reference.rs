//! The runtime's MFSC against the float64 reference of the same definition: ≤ 1e-3 absolute on
//! every value, on real speech and on edge cases.

use speechface::mfsc::{MfscConfig, Samples};
use speechface_tests::{read_wav_f64, reference, runtime_mfsc};

const TOLERANCE: f64 = 1e-3;

/// Compares every value; returns the largest difference.
fn check(name: &str, config: &MfscConfig, x: &[f64]) -> f64 {
    let ours = if x
        .iter()
        .all(|v| (v * 32768.0).fract() == 0.0 && v.abs() <= 1.0)
    {
        let pcm: Vec<i16> = x
            .iter()
            .map(|v| (v * 32768.0).clamp(-32768.0, 32767.0) as i16)
            .collect();
        runtime_mfsc(config, Samples::I16(&pcm))
    } else {
        let pcm: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        runtime_mfsc(config, Samples::F32(&pcm))
    };
    let want = reference::mfsc(x, config);
    assert_eq!(ours.len(), want.len(), "{name}: frame count");
    let mut worst = (0.0f64, 0, 0);
    for (j, (a, b)) in ours.iter().zip(&want).enumerate() {
        assert_eq!(a.len(), b.len(), "{name}: bands");
        for (m, (&a, &b)) in a.iter().zip(b).enumerate() {
            let d = (f64::from(a) - b).abs();
            if d > worst.0 {
                worst = (d, j, m);
            }
        }
    }
    assert!(
        worst.0 <= TOLERANCE,
        "{name}: |runtime − reference| = {:.2e} at frame {} band {} (> {TOLERANCE})",
        worst.0,
        worst.1,
        worst.2
    );
    eprintln!("{name}: max |runtime − reference| = {:.2e}", worst.0);
    worst.0
}

#[test]
fn real_speech_16k_grid_and_savee() {
    let (rate, x) = read_wav_f64("arctic_a0009.wav");
    assert_eq!(rate, 16_000);
    check("a0009 grid", &MfscConfig::grid(rate), &x);
    check("a0009 savee", &MfscConfig::savee(rate), &x);
    let (rate, x) = read_wav_f64("arctic_a0007.wav");
    check("a0007 grid", &MfscConfig::grid(rate), &x);
    check("a0007 savee", &MfscConfig::savee(rate), &x);
}

#[test]
fn real_speech_44k1() {
    let (rate, x) = read_wav_f64("arctic_a0007_44k1.wav");
    assert_eq!(rate, 44_100);
    check("a0007 44.1k grid", &MfscConfig::grid(rate), &x);
    check("a0007 44.1k savee", &MfscConfig::savee(rate), &x);
}

#[test]
fn non_default_settings() {
    let (rate, x) = read_wav_f64("arctic_a0009.wav");
    let cfg = MfscConfig::grid(rate)
        .with_bands(24)
        .with_window_ms(32.0)
        .with_freq_range(60.0, 7600.0);
    check("a0009 24 bands 32 ms 60-7600 Hz", &cfg, &x);
    check("a0009 80 bands", &MfscConfig::grid(rate).with_bands(80), &x);
}

#[test]
fn edge_cases() {
    let cfg = MfscConfig::grid(16_000);
    check("silence", &cfg, &[0.0; 4000]);
    // Full-scale square wave, 200 Hz.
    let square: Vec<f64> = (0..4000)
        .map(|n| {
            if (n / 40) % 2 == 0 {
                32767.0 / 32768.0
            } else {
                -1.0
            }
        })
        .collect();
    check("full-scale square", &cfg, &square);
    let mut impulse = vec![0.0; 4000];
    impulse[1234] = 0.9;
    check("single impulse", &cfg, &impulse);
    check("DC", &cfg, &[0.5; 4000]);
    check(
        "shorter than a window",
        &cfg,
        &[0.25, -0.5, 0.125, 0.75, -0.25],
    );
    check("one sample", &cfg, &[0.5]);
    // Float input that is not 16-bit: a chirp with noise at 44.1 kHz and at 22.05 kHz.
    for rate in [44_100u32, 22_050, 48_000] {
        let r = f64::from(rate);
        let mut s = 7u64;
        let chirp: Vec<f64> = (0..rate as usize / 2)
            .map(|n| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let t = n as f64 / r;
                0.6 * (2.0 * std::f64::consts::PI * (100.0 + 4000.0 * t) * t).sin()
                    + 0.01 * ((s >> 40) as f64 / (1u64 << 24) as f64 - 0.5)
            })
            .collect();
        check(
            &format!("chirp at {rate} Hz"),
            &MfscConfig::grid(rate),
            &chirp,
        );
    }
}

//! The integer front-end (`MfscFixed`) against the `f32` one on real speech: the issue's
//! accuracy bounds on bands above the 16-bit input's quantisation noise, streaming = batch, the
//! same framing, and the floor.

use speechface::mfsc::{Mfsc, MfscConfig, MfscFixed};

/// Every real clip the repository bundles, as 16-bit samples.
fn clips() -> Vec<(String, Vec<i16>)> {
    let mut out = Vec::new();
    let dir = speechface_tests::data("realspeech");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "wav"))
        .collect();
    names.sort();
    names.push(speechface_tests::data("arctic_a0009.wav"));
    names.push(speechface_tests::data("arctic_a0007.wav"));
    for p in names {
        let audio = speechface_host::io::wav::read(&p).unwrap();
        let speechface_host::io::wav::Pcm::I16(samples) = audio.pcm else {
            panic!("{}: the bundled clips are 16-bit", p.display());
        };
        out.push((
            p.file_name().unwrap().to_string_lossy().into_owned(),
            samples,
        ));
    }
    out
}

fn float_frames(config: &MfscConfig, s: &[i16]) -> Vec<Vec<f32>> {
    let mut m = Mfsc::<512>::new(config).unwrap();
    let mut out = Vec::new();
    m.push_i16(s, |f| out.push(f.bands.to_vec()));
    m.finish(|f| out.push(f.bands.to_vec()));
    out
}

fn fixed_frames(config: &MfscConfig, s: &[i16], chunk: usize) -> Vec<Vec<f32>> {
    let mut m = MfscFixed::<512>::new(config).unwrap();
    let mut out = Vec::new();
    for c in s.chunks(chunk) {
        m.push_i16(c, |f| out.push(f.bands.to_vec()));
    }
    m.finish(|f| out.push(f.bands.to_vec()));
    out
}

/// Per band, `ln` of the mean energy of the 16-bit input's own quantisation noise (uniform,
/// ±½ LSB, white) through the `f32` front-end, plus 10 dB: the floor above which a band carries
/// more than the input's rounding.
fn noise_floor(config: &MfscConfig) -> Vec<f64> {
    let mut seed = 0x2545_F491u32;
    let noise: Vec<f32> = (0..160_000)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            ((seed >> 8) as f32 / (1 << 24) as f32 - 0.5) / 32768.0
        })
        .collect();
    let mut m = Mfsc::<512>::new(config).unwrap();
    let mut sums = vec![0f64; 40];
    let mut frames = 0;
    m.push_f32(&noise, |f| {
        frames += 1;
        for (s, b) in sums.iter_mut().zip(f.bands) {
            *s += f64::from(*b).exp();
        }
    });
    sums.iter()
        .map(|s| (s / frames as f64).ln() + 10f64.ln())
        .collect()
}

/// (mean, max) absolute difference between the two front-ends over the band values above the
/// noise floor, per clip.
fn differences() -> Vec<(String, f64, f64, u64)> {
    let config = MfscConfig::grid(16_000);
    let floor = noise_floor(&config);
    let mut out = Vec::new();
    for (name, s) in clips() {
        let a = float_frames(&config, &s);
        let b = fixed_frames(&config, &s, s.len());
        assert_eq!(a.len(), b.len(), "{name}: the same framing");
        let (mut sum, mut n, mut max) = (0f64, 0u64, 0f64);
        for (fa, fb) in a.iter().zip(&b) {
            for ((x, y), fl) in fa.iter().zip(fb).zip(&floor) {
                if f64::from(*x) > *fl {
                    let d = (f64::from(*x) - f64::from(*y)).abs();
                    sum += d;
                    n += 1;
                    max = max.max(d);
                }
            }
        }
        out.push((name, sum / n as f64, max, n));
    }
    out
}

#[test]
fn on_real_speech_the_integer_front_end_is_within_the_issue_s_bounds_of_the_f32_one() {
    // Issue 16: mean absolute error ≤ 0.05 and max ≤ 0.5 ln units on bands above the noise
    // floor. Measured 2026-12-18: mean 1.2e-4, max 0.032 (0.9e-4 and 0.026 with the first,
    // radix-2 code, before the `SMULWB` arithmetic); the test holds it to ten times less than
    // the bounds so that a loss of precision shows.
    let d = differences();
    assert_eq!(d.len(), 16);
    let (mut sum, mut n, mut max) = (0f64, 0u64, 0f64);
    for (name, mean, m, count) in &d {
        eprintln!("{name}: mean {mean:.5} max {m:.4} over {count} band values");
        assert!(*count > 5_000, "{name}: {count} values above the floor");
        sum += mean * *count as f64;
        n += count;
        max = max.max(*m);
    }
    let mean = sum / n as f64;
    eprintln!("all: mean {mean:.6} max {max:.4}");
    assert!(mean <= 0.005, "mean {mean}");
    assert!(max <= 0.05, "max {max}");
}

#[test]
fn the_integer_front_end_streams_bit_for_bit_like_a_whole_signal() {
    let config = MfscConfig::grid(16_000);
    let (_, s) = clips().into_iter().next().unwrap();
    let whole = fixed_frames(&config, &s, s.len());
    let bits =
        |f: &Vec<Vec<f32>>| -> Vec<u32> { f.iter().flatten().map(|v| v.to_bits()).collect() };
    for chunk in [1, 37, 160, 4096] {
        assert_eq!(
            bits(&fixed_frames(&config, &s, chunk)),
            bits(&whole),
            "chunks of {chunk}"
        );
    }
    // f32 input of the same values gives the same frames.
    let f: Vec<f32> = s.iter().map(|&x| f32::from(x) / 32768.0).collect();
    let mut m = MfscFixed::<512>::new(&config).unwrap();
    let mut out = Vec::new();
    m.push_f32(&f, |fr| out.push(fr.bands.to_vec()));
    m.finish(|fr| out.push(fr.bands.to_vec()));
    assert_eq!(bits(&out), bits(&whole));
}

#[test]
fn silence_and_hostile_samples_give_the_floor_or_finite_values() {
    let config = MfscConfig::grid(16_000);
    let floor = libm::logf(1e-10);
    let frames = fixed_frames(&config, &[0i16; 8000], 8000);
    assert_eq!(frames.len(), 50);
    assert!(
        frames
            .iter()
            .flatten()
            .all(|v| v.to_bits() == floor.to_bits())
    );
    // Full-scale square waves and clipped, NaN and infinite floats.
    let loud: Vec<i16> = (0..16_000)
        .map(|i| {
            if (i / 20) % 2 == 0 {
                i16::MAX
            } else {
                i16::MIN
            }
        })
        .collect();
    assert!(
        fixed_frames(&config, &loud, 160)
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v < 30.0)
    );
    let hostile = [
        f32::NAN,
        f32::INFINITY,
        -1e30,
        3.0,
        -0.999,
        f32::MIN_POSITIVE,
    ];
    let mut m = MfscFixed::<512>::new(&config).unwrap();
    let mut values = Vec::new();
    for _ in 0..3000 {
        m.push_f32(&hostile, |f| values.extend_from_slice(f.bands));
    }
    assert!(!values.is_empty() && values.iter().all(|v| v.is_finite()));
    assert_eq!(m.repairs().non_finite, 6000);
    assert_eq!(m.repairs().clipped, 6000);
}

/// The shipped models with the integer front-end against the `f32` one on every bundled real
/// clip (the multimodal one given the clip's phones): issue 16 asks for at most 0.5 px of
/// landmark deviation.
#[test]
fn the_shipped_models_move_the_landmarks_by_a_fraction_of_a_pixel_with_the_integer_front_end() {
    use speechface::animator::Viewport;
    use speechface_host::convert::runtime::{FrontEnd, animate_front, events};
    let mut worst = 0f32;
    for name in [
        "tiny-audio.sfm",
        "tiny-audio-live.sfm",
        "tiny-multimodal.sfm",
    ] {
        let bytes =
            std::fs::read(speechface_tests::firmware::root().join("models").join(name)).unwrap();
        let model = speechface::model::Model::from_bytes(&bytes).unwrap();
        let (mut sum, mut n, mut max) = (0f64, 0u64, 0f32);
        let dir = speechface_tests::data("realspeech");
        let mut wavs: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "wav"))
            .collect();
        wavs.sort();
        wavs.push(speechface_tests::data("arctic_a0009.wav"));
        for wav in wavs {
            let audio = speechface_host::io::wav::read(&wav).unwrap();
            let ev = if model.arch().uses_phones() {
                let labels = if wav.ends_with("arctic_a0009.wav") {
                    speechface_tests::data("arctic_a0009_phone.lab")
                } else {
                    wav.with_extension("phones.tsv")
                };
                events(&speechface_host::io::labels::read_any(&labels).unwrap())
            } else {
                Vec::new()
            };
            let run = |fe| {
                animate_front(fe, &model, &audio, &ev, Viewport::IDENTITY, 160, |_| {}).unwrap()
            };
            let (a, b) = (run(FrontEnd::F32), run(FrontEnd::Fixed));
            assert_eq!(a.len(), b.len());
            for (fa, fb) in a.iter().zip(&b) {
                for (p, q) in fa.landmarks.iter().zip(&fb.landmarks) {
                    let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                    sum += f64::from(d);
                    n += 1;
                    max = max.max(d);
                }
            }
        }
        eprintln!(
            "{name}: landmark deviation mean {:.5} px, max {max:.4} px",
            sum / n as f64
        );
        worst = worst.max(max);
    }
    // Measured 2026-12-18: 0.0023 px (`tiny-audio.sfm`, f32), 0.020 px (`tiny-multimodal.sfm`)
    // and 0.15 px (`tiny-audio-live.sfm`, int8: one input a hair's breadth from a rounding step
    // lands on the other side; 0.065 px with the first, radix-2 code); held to 0.25 (the issue's
    // bound: 0.5).
    assert!(worst <= 0.25, "{worst} px");
}

//! Training-audio augmentation: what a microphone in a room does to speech, so that a model
//! trained on synthetic voices hears real recordings as it heard its training data.
//!
//! [`augment`] passes one clean utterance through the chain of a real recording, each stage drawn
//! from a seeded generator (the same seed gives the same bits on every machine):
//!
//! 1. **reverb** (probability 0.5): a synthetic room impulse response — the direct path, then
//!    exponentially decaying noise from 2–10 ms on, with RT60 uniform in 0.1–0.8 s and a
//!    direct-to-reverberant ratio uniform in −3…+12 dB;
//! 2. **noise** (0.8): additive noise at an SNR uniform in 0–30 dB against the speech's RMS:
//!    white, pink or brown (a third each), or babble — three to six other utterances of the
//!    training set summed — when a babble pool is given (half of the time);
//! 3. **channel** (0.6): one of a telephone band (300–3400 Hz, fourth order), a cheap
//!    microphone (high-pass 80–300 Hz, low-pass 3.5–7.5 kHz) or a spectral tilt (a low and a
//!    high shelf of ±6 dB);
//! 4. **gain** (always): −30…+6 dB against a speech RMS of 0.05 (−26 dBFS), clipped at full scale;
//! 5. **floor** (always): the recorder's own noise, coloured (power ∝ f^−α, α uniform in
//!    −0.5…1.5), at −90…−55 dBFS RMS, with mains hum (50 or 60 Hz and harmonics) half of the
//!    time: no sample of the result is digital silence;
//!
//! then quantised to 16-bit PCM, as a recording is. Each stage can be switched off ([`Parts`]),
//! which is how the ablation of `docs/training.md` measures what each one is worth.

use std::fmt;
use std::str::FromStr;

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::{Deserialize, Serialize};

use crate::data::synth::rng::Rng;

/// Which stages of the chain run (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Parts {
    /// Room reverberation.
    pub reverb: bool,
    /// Additive noise and babble.
    pub noise: bool,
    /// Channel colour (telephone, cheap microphone, tilt).
    pub channel: bool,
    /// Recording level and clipping.
    pub gain: bool,
    /// The recorder's noise floor (never digital silence).
    pub floor: bool,
}

impl Parts {
    /// Every stage.
    pub const ALL: Parts = Parts {
        reverb: true,
        noise: true,
        channel: true,
        gain: true,
        floor: true,
    };
    /// No stage: the clean audio, quantised.
    pub const NONE: Parts = Parts {
        reverb: false,
        noise: false,
        channel: false,
        gain: false,
        floor: false,
    };
    const NAMES: [&'static str; 5] = ["reverb", "noise", "channel", "gain", "floor"];

    fn flags(&self) -> [bool; 5] {
        [self.reverb, self.noise, self.channel, self.gain, self.floor]
    }

    /// Whether any stage runs.
    pub fn any(&self) -> bool {
        self.flags().iter().any(|&f| f)
    }
}

impl fmt::Display for Parts {
    /// `all`, `none`, or the stages joined by commas (`noise,floor`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if *self == Parts::ALL {
            return f.write_str("all");
        }
        let on: Vec<&str> = Self::NAMES
            .iter()
            .zip(self.flags())
            .filter(|(_, on)| *on)
            .map(|(n, _)| *n)
            .collect();
        f.write_str(if on.is_empty() { "none" } else { "" })?;
        f.write_str(&on.join(","))
    }
}

impl FromStr for Parts {
    type Err = String;

    /// `all`, `none`, a comma-separated list of stages, or `all,-STAGE,…` to leave some out.
    fn from_str(s: &str) -> Result<Parts, String> {
        let mut parts = Parts::NONE;
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let (on, name) = match item.strip_prefix('-') {
                Some(n) => (false, n),
                None => (true, item),
            };
            match name {
                "all" => parts = if on { Parts::ALL } else { Parts::NONE },
                "none" => parts = Parts::NONE,
                "reverb" => parts.reverb = on,
                "noise" => parts.noise = on,
                "channel" => parts.channel = on,
                "gain" => parts.gain = on,
                "floor" => parts.floor = on,
                other => {
                    return Err(format!(
                        "unknown augmentation stage `{other}`: use all, none or a list of {}",
                        Self::NAMES.join(", ")
                    ));
                }
            }
        }
        Ok(parts)
    }
}

/// How `prepare` augments the training split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct AugmentOptions {
    /// Stages of the chain.
    pub parts: Parts,
    /// Augmented copies of each training utterance (they replace the clean one).
    pub copies: usize,
    /// Seed of every random draw.
    pub seed: u64,
}

/// What one call of [`augment`] drew (for reports and tests).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Drawn {
    /// RT60 of the room, s (`None`: no reverb).
    pub rt60: Option<f64>,
    /// SNR of the added noise, dB, and its kind.
    pub noise: Option<(f64, &'static str)>,
    /// Channel colour.
    pub channel: Option<&'static str>,
    /// Gain, dB.
    pub gain_db: f64,
    /// Noise floor, dBFS RMS.
    pub floor_dbfs: Option<f64>,
    /// Samples clipped at full scale.
    pub clipped: usize,
}

/// Reference speech level: the synthetic corpus writes speech at an RMS of 0.05.
const SPEECH_RMS: f64 = 0.05;

/// Passes `clean` (samples in `[-1, 1]` at `rate` Hz) through the chain of a recording and
/// returns 16-bit PCM of the same length. `babble` holds other utterances (at the same rate) to
/// mix as background talkers; it may be empty.
pub fn augment(
    clean: &[f64],
    rate: f64,
    parts: Parts,
    babble: &[Vec<f64>],
    rng: &mut Rng,
) -> (Vec<i16>, Drawn) {
    let mut drawn = Drawn::default();
    let mut x = clean.to_vec();
    // Every draw is made whether or not its stage runs, so switching one stage off leaves the
    // others' draws as they were (the ablation compares like with like).
    let reverb_on = rng.unit() < 0.5;
    let rt60 = rng.uniform(0.1, 0.8);
    let drr_db = rng.uniform(-3.0, 12.0);
    let mut room = rng.fork(1);
    if parts.reverb && reverb_on && !x.is_empty() {
        let h = room_response(rate, rt60, drr_db, &mut room);
        let before = rms(&x);
        x = convolve(&x, &h);
        x.truncate(clean.len());
        scale_to(&mut x, before);
        drawn.rt60 = Some(rt60);
    }

    let noise_on = rng.unit() < 0.8;
    let snr_db = rng.uniform(0.0, 30.0);
    let kind = rng.below(if babble.is_empty() { 3 } else { 6 });
    let mut noise_rng = rng.fork(2);
    if parts.noise && noise_on && !x.is_empty() {
        let (mut n, name) = match kind {
            0 => (coloured_noise(x.len(), 0.0, &mut noise_rng), "white"),
            1 => (coloured_noise(x.len(), 1.0, &mut noise_rng), "pink"),
            2 => (coloured_noise(x.len(), 2.0, &mut noise_rng), "brown"),
            _ => (babble_noise(x.len(), babble, &mut noise_rng), "babble"),
        };
        let target = rms(&x) / 10f64.powf(snr_db / 20.0);
        scale_to(&mut n, target);
        x.iter_mut().zip(&n).for_each(|(a, b)| *a += b);
        drawn.noise = Some((snr_db, name));
    }

    let channel_on = rng.unit() < 0.6;
    let which = rng.below(3);
    let (hp, lp) = (rng.uniform(80.0, 300.0), rng.uniform(3500.0, 7500.0));
    let (low_db, high_db) = (rng.uniform(-6.0, 6.0), rng.uniform(-6.0, 6.0));
    if parts.channel && channel_on {
        let nyq = rate / 2.0 * 0.95;
        let mut chain: Vec<Biquad> = Vec::new();
        let name = match which {
            0 => {
                for _ in 0..2 {
                    chain.push(Biquad::highpass(300.0, rate));
                    chain.push(Biquad::lowpass(3400f64.min(nyq), rate));
                }
                "telephone"
            }
            1 => {
                chain.push(Biquad::highpass(hp, rate));
                chain.push(Biquad::lowpass(lp.min(nyq), rate));
                "cheap microphone"
            }
            _ => {
                chain.push(Biquad::shelf(250.0, low_db, rate, false));
                chain.push(Biquad::shelf(3000f64.min(nyq), high_db, rate, true));
                "tilt"
            }
        };
        for f in &mut chain {
            f.run(&mut x);
        }
        drawn.channel = Some(name);
    }

    let gain_db = rng.uniform(-30.0, 6.0);
    let level = rms(clean).max(1e-12);
    let g = if parts.gain {
        drawn.gain_db = gain_db;
        SPEECH_RMS / level * 10f64.powf(gain_db / 20.0)
    } else {
        1.0
    };
    for v in &mut x {
        *v *= g;
        if v.abs() > 1.0 {
            *v = v.clamp(-1.0, 1.0);
            drawn.clipped += 1;
        }
    }

    let floor_dbfs = rng.uniform(-90.0, -55.0);
    let alpha = rng.uniform(-0.5, 1.5);
    let hum = rng.unit() < 0.5;
    let mains = if rng.unit() < 0.5 { 50.0 } else { 60.0 };
    let mut floor_rng = rng.fork(3);
    if parts.floor && !x.is_empty() {
        let mut n = coloured_noise(x.len(), alpha, &mut floor_rng);
        let target = 10f64.powf(floor_dbfs / 20.0);
        scale_to(&mut n, target);
        if hum {
            let phase = floor_rng.uniform(0.0, std::f64::consts::TAU);
            for (i, v) in n.iter_mut().enumerate() {
                let t = i as f64 / rate;
                for h in 1..=3 {
                    let w = std::f64::consts::TAU * mains * h as f64 * t + phase * h as f64;
                    *v += target * 0.7 / h as f64 * w.sin();
                }
            }
        }
        x.iter_mut().zip(&n).for_each(|(a, b)| *a += b);
        drawn.floor_dbfs = Some(floor_dbfs);
    }

    // 16-bit PCM with triangular dither of one step: the floor survives quantisation.
    let mut dither = rng.fork(4);
    let pcm = x
        .iter()
        .map(|&v| {
            let d = if parts.floor {
                dither.unit() - dither.unit()
            } else {
                0.0
            };
            (v * 32768.0 + d).round().clamp(-32768.0, 32767.0) as i16
        })
        .collect();
    (pcm, drawn)
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn scale_to(x: &mut [f64], target: f64) {
    let r = rms(x);
    if r > 0.0 {
        let g = target / r;
        x.iter_mut().for_each(|v| *v *= g);
    }
}

/// Gaussian noise of `len` samples whose power falls as `f^-alpha` (0 white, 1 pink, 2 brown),
/// shaped in the frequency domain; RMS not normalised.
fn coloured_noise(len: usize, alpha: f64, rng: &mut Rng) -> Vec<f64> {
    if len == 0 {
        return Vec::new();
    }
    let n = len.next_power_of_two().max(2);
    let mut buf: Vec<Complex<f64>> = (0..n).map(|_| Complex::new(rng.normal(), 0.0)).collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut buf);
    for (k, c) in buf.iter_mut().enumerate() {
        let bin = k.min(n - k).max(1) as f64;
        *c *= bin.powf(-alpha / 2.0);
    }
    buf[0] = Complex::new(0.0, 0.0);
    planner.plan_fft_inverse(n).process(&mut buf);
    buf.iter().take(len).map(|c| c.re).collect()
}

/// Three to six other utterances, each from a random offset (wrapping), summed.
fn babble_noise(len: usize, pool: &[Vec<f64>], rng: &mut Rng) -> Vec<f64> {
    let mut out = vec![0.0; len];
    let talkers = 3 + rng.below(4);
    for _ in 0..talkers {
        let Some(u) = pool.get(rng.below(pool.len().max(1))) else {
            break;
        };
        if u.is_empty() {
            continue;
        }
        let start = rng.below(u.len());
        let g = 1.0 / rms(u).max(1e-9);
        for (i, o) in out.iter_mut().enumerate() {
            *o += g * u[(start + i) % u.len()];
        }
    }
    out
}

/// A room impulse response: a unit direct path, then decaying Gaussian noise from a 2–10 ms
/// pre-delay, its energy set by the direct-to-reverberant ratio.
fn room_response(rate: f64, rt60: f64, drr_db: f64, rng: &mut Rng) -> Vec<f64> {
    let len = (rt60 * 1.2 * rate).ceil() as usize + 1;
    let delay = (rng.uniform(0.002, 0.010) * rate) as usize;
    let mut h = vec![0.0; len.max(delay + 2)];
    h[0] = 1.0;
    let decay = 6.908 / (rt60 * rate); // amplitude e^-decay·n reaches -60 dB at RT60
    for (n, v) in h.iter_mut().enumerate().skip(delay.max(1)) {
        *v = rng.normal() * (-decay * n as f64).exp();
    }
    let tail: f64 = h[1..].iter().map(|v| v * v).sum();
    let g = (10f64.powf(-drr_db / 10.0) / tail.max(1e-30)).sqrt();
    h[1..].iter_mut().for_each(|v| *v *= g);
    h
}

/// Linear convolution by FFT.
fn convolve(x: &[f64], h: &[f64]) -> Vec<f64> {
    let len = x.len() + h.len() - 1;
    let n = len.next_power_of_two();
    let mut planner = FftPlanner::new();
    let fwd = planner.plan_fft_forward(n);
    let to = |s: &[f64]| {
        let mut b: Vec<Complex<f64>> = s.iter().map(|&v| Complex::new(v, 0.0)).collect();
        b.resize(n, Complex::new(0.0, 0.0));
        fwd.process(&mut b);
        b
    };
    let (mut a, b) = (to(x), to(h));
    a.iter_mut().zip(&b).for_each(|(p, q)| *p *= q);
    planner.plan_fft_inverse(n).process(&mut a);
    a.iter().take(len).map(|c| c.re / n as f64).collect()
}

/// A second-order section (RBJ's cookbook), direct form I.
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn from(b: [f64; 3], a0: f64, a: [f64; 2]) -> Biquad {
        Biquad {
            b: b.map(|v| v / a0),
            a: a.map(|v| v / a0),
        }
    }

    fn highpass(f: f64, rate: f64) -> Biquad {
        let (c, s) = Self::angle(f, rate);
        let alpha = s / std::f64::consts::SQRT_2;
        Self::from(
            [(1.0 + c) / 2.0, -(1.0 + c), (1.0 + c) / 2.0],
            1.0 + alpha,
            [-2.0 * c, 1.0 - alpha],
        )
    }

    fn lowpass(f: f64, rate: f64) -> Biquad {
        let (c, s) = Self::angle(f, rate);
        let alpha = s / std::f64::consts::SQRT_2;
        Self::from(
            [(1.0 - c) / 2.0, 1.0 - c, (1.0 - c) / 2.0],
            1.0 + alpha,
            [-2.0 * c, 1.0 - alpha],
        )
    }

    /// A low (`high == false`) or high shelf of `db` at `f`, slope 1.
    fn shelf(f: f64, db: f64, rate: f64, high: bool) -> Biquad {
        let big_a = 10f64.powf(db / 40.0);
        let (c, s) = Self::angle(f, rate);
        let alpha = s / std::f64::consts::SQRT_2;
        let k = 2.0 * big_a.sqrt() * alpha;
        let (ap, am) = (big_a + 1.0, big_a - 1.0);
        if high {
            Self::from(
                [
                    big_a * (ap + am * c + k),
                    -2.0 * big_a * (am + ap * c),
                    big_a * (ap + am * c - k),
                ],
                ap - am * c + k,
                [2.0 * (am - ap * c), ap - am * c - k],
            )
        } else {
            Self::from(
                [
                    big_a * (ap - am * c + k),
                    2.0 * big_a * (am - ap * c),
                    big_a * (ap - am * c - k),
                ],
                ap + am * c + k,
                [-2.0 * (am + ap * c), ap + am * c - k],
            )
        }
    }

    fn angle(f: f64, rate: f64) -> (f64, f64) {
        let w = std::f64::consts::TAU * f / rate;
        (w.cos(), w.sin())
    }

    fn run(&mut self, x: &mut [f64]) {
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        for v in x {
            let y =
                self.b[0] * *v + self.b[1] * x1 + self.b[2] * x2 - self.a[0] * y1 - self.a[1] * y2;
            (x2, x1, y2, y1) = (x1, *v, y1, y);
            *v = y;
        }
    }

    /// Magnitude response at `f`, for tests.
    #[cfg(test)]
    fn gain_at(&self, f: f64, rate: f64) -> f64 {
        let w = std::f64::consts::TAU * f / rate;
        let z1 = Complex::from_polar(1.0, -w);
        let z2 = z1 * z1;
        let num = self.b[0] + self.b[1] * z1 + self.b[2] * z2;
        let den = 1.0 + self.a[0] * z1 + self.a[1] * z2;
        (num / den).norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speech(len: usize, rate: f64) -> Vec<f64> {
        // Voiced bursts with gaps of digital silence, as the synthetic corpus has.
        (0..len)
            .map(|n| {
                let t = n as f64 / rate;
                if (t * 2.0).fract() < 0.6 {
                    0.1 * (std::f64::consts::TAU * 140.0 * t).sin()
                        + 0.05 * (std::f64::consts::TAU * 700.0 * t).sin()
                } else {
                    0.0
                }
            })
            .collect()
    }

    #[test]
    fn stages_parse_and_print() {
        assert_eq!("all".parse::<Parts>().unwrap(), Parts::ALL);
        assert_eq!("none".parse::<Parts>().unwrap(), Parts::NONE);
        let p: Parts = "all,-reverb".parse().unwrap();
        assert!(!p.reverb && p.noise && p.floor);
        assert_eq!(p.to_string(), "noise,channel,gain,floor");
        assert_eq!(Parts::NONE.to_string(), "none");
        assert_eq!("floor".parse::<Parts>().unwrap().to_string(), "floor");
        assert!("echo".parse::<Parts>().unwrap_err().contains("echo"));
    }

    #[test]
    fn the_same_seed_gives_the_same_bits_and_another_seed_other_bits() {
        let x = speech(16_000, 16_000.0);
        let pool = vec![speech(8_000, 16_000.0)];
        let run = |seed| augment(&x, 16_000.0, Parts::ALL, &pool, &mut Rng::new(seed)).0;
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn no_stage_gives_the_clean_audio_quantised() {
        let x = speech(4_000, 16_000.0);
        let (pcm, d) = augment(&x, 16_000.0, Parts::NONE, &[], &mut Rng::new(1));
        assert_eq!(d, Drawn::default());
        for (p, v) in pcm.iter().zip(&x) {
            assert_eq!(*p, (v * 32768.0).round() as i16);
        }
    }

    #[test]
    fn the_floor_leaves_no_digital_silence() {
        let x = speech(32_000, 16_000.0);
        for seed in 0..20 {
            let (pcm, d) = augment(&x, 16_000.0, Parts::ALL, &[], &mut Rng::new(seed));
            let floor = d.floor_dbfs.unwrap();
            assert!((-90.0..-55.0).contains(&floor));
            // No run of 20 ms of zeros anywhere (the clean signal has 0.2 s gaps).
            let longest = pcm.split(|&s| s != 0).map(<[i16]>::len).max().unwrap_or(0);
            assert!(
                longest < 320,
                "seed {seed}: {longest} zero samples in a row"
            );
        }
    }

    #[test]
    fn noise_is_added_at_the_drawn_snr() {
        let x = speech(32_000, 16_000.0);
        let parts = Parts {
            noise: true,
            ..Parts::NONE
        };
        let mut checked = 0;
        for seed in 0..30 {
            let (pcm, d) = augment(
                &x,
                16_000.0,
                parts,
                std::slice::from_ref(&x),
                &mut Rng::new(seed),
            );
            let Some((snr, _)) = d.noise else { continue };
            let noise: Vec<f64> = pcm
                .iter()
                .zip(&x)
                .map(|(&p, &v)| f64::from(p) / 32768.0 - v)
                .collect();
            let measured = 20.0 * (rms(&x) / rms(&noise)).log10();
            assert!(
                (measured - snr).abs() < 0.2,
                "seed {seed}: {measured} vs {snr}"
            );
            checked += 1;
        }
        assert!(checked >= 15, "{checked}");
    }

    #[test]
    fn gain_sets_the_level_and_clips_at_full_scale() {
        let x = speech(16_000, 16_000.0);
        let parts = Parts {
            gain: true,
            ..Parts::NONE
        };
        for seed in 0..20 {
            let (pcm, d) = augment(&x, 16_000.0, parts, &[], &mut Rng::new(seed));
            let y: Vec<f64> = pcm.iter().map(|&p| f64::from(p) / 32768.0).collect();
            if d.clipped == 0 {
                let level = 20.0 * (rms(&y) / SPEECH_RMS).log10();
                assert!((level - d.gain_db).abs() < 0.05, "{level} vs {}", d.gain_db);
            } else {
                assert!(y.iter().any(|v| v.abs() >= 0.9999));
            }
        }
    }

    #[test]
    fn reverb_spreads_an_impulse_over_its_rt60() {
        let mut rng = Rng::new(9);
        let rate = 16_000.0;
        let h = room_response(rate, 0.5, 0.0, &mut rng);
        assert_eq!(h[0], 1.0);
        // Direct-to-reverberant ratio 0 dB: the tail holds the direct path's energy.
        let tail: f64 = h[1..].iter().map(|v| v * v).sum();
        assert!((tail - 1.0).abs() < 1e-9);
        // Energy decays 60 dB over RT60: the tail's last 100 ms hold far less than its first.
        let e = |a: f64, b: f64| -> f64 {
            h[(a * rate) as usize..(b * rate) as usize]
                .iter()
                .map(|v| v * v)
                .sum()
        };
        let ratio_db = 10.0 * (e(0.01, 0.11) / e(0.5, 0.6)).log10();
        assert!((ratio_db - 58.0).abs() < 6.0, "{ratio_db}");
        let y = convolve(&[0.0, 1.0, 0.0], &h);
        assert!((y[1] - 1.0).abs() < 1e-9 && (y[100] - h[99]).abs() < 1e-9);
    }

    #[test]
    fn filters_pass_and_stop_where_they_should() {
        let rate = 16_000.0;
        let hp = Biquad::highpass(300.0, rate);
        let lp = Biquad::lowpass(3400.0, rate);
        assert!((hp.gain_at(300.0, rate) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6);
        assert!(hp.gain_at(50.0, rate) < 0.05 && (hp.gain_at(2000.0, rate) - 1.0).abs() < 0.05);
        assert!(lp.gain_at(7000.0, rate) < 0.1 && (lp.gain_at(500.0, rate) - 1.0).abs() < 0.02);
        let low = Biquad::shelf(250.0, 6.0, rate, false);
        let high = Biquad::shelf(3000.0, -6.0, rate, true);
        let db = |g: f64| 20.0 * g.log10();
        assert!((db(low.gain_at(20.0, rate)) - 6.0).abs() < 0.3);
        assert!(db(low.gain_at(4000.0, rate)).abs() < 0.3);
        assert!((db(high.gain_at(7500.0, rate)) + 6.0).abs() < 0.5);
        assert!(db(high.gain_at(100.0, rate)).abs() < 0.3);
    }

    #[test]
    fn noise_colours_have_their_slopes() {
        // Power per octave: white rises 3 dB, pink is flat, brown falls 3 dB.
        let mut rng = Rng::new(5);
        for (alpha, slope) in [(0.0, 3.0), (1.0, 0.0), (2.0, -3.0)] {
            let n = coloured_noise(1 << 16, alpha, &mut rng);
            let mut buf: Vec<Complex<f64>> = n.iter().map(|&v| Complex::new(v, 0.0)).collect();
            FftPlanner::new()
                .plan_fft_forward(buf.len())
                .process(&mut buf);
            let band = |lo: usize| -> f64 { buf[lo..2 * lo].iter().map(|c| c.norm_sqr()).sum() };
            let per_octave = 10.0 * (band(8192) / band(1024)).log10() / 3.0;
            assert!(
                (per_octave - slope).abs() < 0.5,
                "alpha {alpha}: {per_octave}"
            );
        }
    }
}

//! Hostile input, stable Rust: seeded mutations of real inputs for every parser a user's file
//! reaches — the four label formats, the WAV reader, the MFSC front-end and the model loader
//! with the animator after it. Each must give a value or a typed error, never a panic, and what
//! it accepts must hold its invariants (ordered finite times, finite bounded features, finite
//! landmarks). The libFuzzer targets in `runtime/fuzz/` and `host-tools/fuzz/` cover the same
//! paths without a budget; this is their CI-sized twin.

use std::path::Path;

use speechface::animator::{AnimFrame, Animator};
use speechface::mfsc::{self, ENERGY_FLOOR, MfscConfig, Samples};
use speechface::model::Model;
use speechface_host::io::{labels, wav};
use speechface_tests::data;

/// A small deterministic generator (the same LCG as the runtime's tests).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) as u32
    }
    fn below(&mut self, n: usize) -> usize {
        self.next() as usize % n.max(1)
    }
}

/// Fragments that parsers trip on: non-numbers, extremes, quotes, brackets, separators.
const TOKENS: [&str; 22] = [
    "-nan",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "9999999999999999999",
    "-0",
    "0",
    "\"",
    "\"\"",
    "[",
    "]",
    "\n",
    "\t",
    " ",
    "#",
    "<exists>",
    "sil",
    "é",
    "\u{0}",
];

/// One to four edits: replace, insert or delete bytes, insert a token, duplicate or cut a span.
fn mutate(rng: &mut Lcg, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(b.len() + 1);
        match rng.below(6) {
            0 if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] = rng.next() as u8;
            }
            1 => b.insert(at, rng.next() as u8),
            2 if at < b.len() => {
                let n = 1 + rng.below(16);
                b.drain(at..(at + n).min(b.len()));
            }
            3 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                b.splice(at..at, t.bytes());
            }
            4 if at < b.len() => {
                let end = (at + 1 + rng.below(200)).min(b.len());
                let span = b[at..end].to_vec();
                b.splice(at..at, span);
            }
            _ => b.truncate(at),
        }
    }
    b
}

/// Edits that keep a label file well-formed line by line, so the checks after the tokenizer
/// (order, overlap, time range) are what decides: change a digit, swap, drop or repeat a line.
fn mutate_lines(rng: &mut Lcg, seed: &str) -> String {
    let mut lines: Vec<String> = seed.lines().map(str::to_owned).collect();
    for _ in 0..1 + rng.below(3) {
        let n = lines.len();
        let (i, j) = (rng.below(n), rng.below(n));
        match rng.below(4) {
            0 => {
                let digits: Vec<usize> = lines[i]
                    .char_indices()
                    .filter(|(_, c)| c.is_ascii_digit())
                    .map(|(p, _)| p)
                    .collect();
                if !digits.is_empty() {
                    let at = digits[rng.below(digits.len())];
                    let d = char::from(b'0' + rng.below(10) as u8);
                    lines[i].replace_range(at..at + 1, &d.to_string());
                }
            }
            1 => lines.swap(i, j),
            2 if n > 1 => {
                lines.remove(i);
            }
            _ => {
                let l = lines[i].clone();
                lines.insert(j, l);
            }
        }
    }
    lines.join("\n")
}

/// The same segments in each label format, from the bundled ARCTIC a0009 labels.
fn label_seeds() -> Vec<(&'static str, String)> {
    let segs = labels::read_any(&data("arctic_a0009_phone.lab")).unwrap();
    let name = |p: speechface::phones::Phone| p.name().to_ascii_uppercase();
    let mut tsv = String::new();
    let mut lab = String::new();
    let mut segs_text = String::from("#\n");
    let mut tg = format!(
        "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = {}\n\
         tiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n\
         name = \"phones\"\n        xmin = 0\n        xmax = {}\n        intervals: size = {}\n",
        segs.last().unwrap().end,
        segs.last().unwrap().end,
        segs.len()
    );
    for (i, s) in segs.iter().enumerate() {
        tsv += &format!("{:.3}\t{:.3}\t{}\tword\n", s.start, s.end, name(s.phone));
        lab += &format!(
            "{} {} {}\n",
            (s.start * 1e7) as u64,
            (s.end * 1e7) as u64,
            name(s.phone)
        );
        segs_text += &format!("{:.3} 100 {}\n", s.end, s.phone.name());
        tg += &format!(
            "        intervals [{}]:\n            xmin = {}\n            xmax = {}\n            \
             text = \"{}\"\n",
            i + 1,
            s.start,
            s.end,
            name(s.phone)
        );
    }
    vec![
        ("x.tsv", tsv),
        ("x.lab", lab),
        ("x.segs", segs_text),
        ("x.TextGrid", tg),
    ]
}

#[test]
fn mutated_label_files_give_ordered_segments_or_an_error_naming_the_file() {
    let mut rng = Lcg(18);
    for (name, seed) in label_seeds() {
        let path = Path::new(name);
        let good = labels::parse_any(&seed, path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(good.len() > 10, "{name}: the seed parses");
        let (mut accepted, mut refused) = (0, 0);
        for _ in 0..3000 {
            let text = if rng.below(2) == 0 {
                String::from_utf8_lossy(&mutate(&mut rng, seed.as_bytes())).into_owned()
            } else {
                mutate_lines(&mut rng, &seed)
            };
            match labels::parse_any(&text, path) {
                Ok(segs) => {
                    accepted += 1;
                    assert!(!segs.is_empty());
                    let mut prev = 0.0f64;
                    for s in &segs {
                        assert!(
                            s.start.is_finite() && s.end.is_finite() && s.start <= s.end,
                            "{name}: {s:?} from {text:?}"
                        );
                        assert!((0.0..=1e9).contains(&s.start) && s.end <= 1e9);
                        assert!(s.start >= prev - 2e-3, "{name}: order, from {text:?}");
                        prev = s.end;
                    }
                }
                Err(e) => {
                    refused += 1;
                    assert!(e.to_string().contains(name), "{name}: {e}");
                }
            }
        }
        // Both outcomes are reached, so the mutations test the checks, not only the tokenizer.
        println!("labels {name}: 3000 mutations, {accepted} accepted, {refused} refused, 0 panics");
        assert!(
            accepted > 100 && refused > 100,
            "{name}: {accepted} accepted, {refused} refused"
        );
    }
}

/// Valid WAVs in each sample format the reader accepts, from a real clip.
fn wav_seeds() -> Vec<Vec<u8>> {
    let clip = wav::read(&data("arctic_a0009.wav")).unwrap();
    let x: Vec<f64> = clip.to_f64().into_iter().take(4000).collect();
    let mut out = Vec::new();
    for (bits, float) in [(16, false), (8, false), (24, false), (32, true)] {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: 16_000,
            bits_per_sample: bits,
            sample_format: if float {
                hound::SampleFormat::Float
            } else {
                hound::SampleFormat::Int
            },
        };
        let mut cur = std::io::Cursor::new(Vec::new());
        let mut w = hound::WavWriter::new(&mut cur, spec).unwrap();
        for &v in &x {
            match (bits, float) {
                (_, true) => w.write_sample(v as f32).unwrap(),
                (8, _) => w.write_sample((v * 127.0) as i8).unwrap(),
                (16, _) => w.write_sample((v * 32767.0) as i16).unwrap(),
                _ => w.write_sample((v * 8_388_607.0) as i32).unwrap(),
            }
        }
        w.finalize().unwrap();
        out.push(cur.into_inner());
    }
    out
}

/// Checks a frame's bands: finite, from ln(1e-10) to below 24 (the bound of the `model`
/// module's argument).
fn bands_in_bounds(bands: &[f32]) -> bool {
    bands
        .iter()
        .all(|&b| b.is_finite() && b >= ENERGY_FLOOR.ln() - 1e-3 && b < 24.0)
}

#[test]
fn mutated_wav_files_give_audio_or_an_error_naming_the_file() {
    let mut rng = Lcg(7);
    let path = Path::new("hostile.wav");
    for seed in wav_seeds() {
        wav::parse(&seed, path).expect("the seed parses");
        let (mut accepted, mut refused) = (0, 0);
        for i in 0..1500 {
            // Most edits aim at the 44-byte header, where the parser's decisions are.
            let mut b = seed.clone();
            if i % 3 == 0 {
                b = mutate(&mut rng, &b);
            } else {
                for _ in 0..1 + rng.below(3) {
                    let at = rng.below(48);
                    b[at] = match rng.below(3) {
                        0 => rng.next() as u8,
                        1 => 0,
                        _ => 0xFF,
                    };
                }
            }
            match wav::parse(&b, path) {
                Ok(audio) => {
                    accepted += 1;
                    if audio.is_empty() {
                        continue;
                    }
                    let config = MfscConfig::grid(audio.sample_rate);
                    let mut ok = true;
                    mfsc::extract(&config, audio.samples(), |f| ok &= bands_in_bounds(f.bands))
                        .unwrap();
                    assert!(ok, "features out of bounds");
                }
                Err(e) => {
                    refused += 1;
                    assert!(e.to_string().contains("hostile.wav"), "{e}");
                }
            }
        }
        println!(
            "wav {} bits: 1500 mutations, {accepted} accepted, {refused} refused, 0 panics",
            seed[34]
        );
        assert!(
            accepted > 20 && refused > 20,
            "{accepted} accepted, {refused} refused"
        );
    }
}

#[test]
fn any_front_end_configuration_and_samples_give_bounded_features_or_an_error() {
    let mut rng = Lcg(3);
    // The first value of each list is valid; it is taken half of the time, so that about one
    // configuration in ten passes every check and its frames are computed.
    let pick = |rng: &mut Lcg, values: &[f32]| {
        if rng.below(2) == 0 {
            values[0]
        } else {
            values[rng.below(values.len())]
        }
    };
    let pick_u32 = |rng: &mut Lcg, values: &[u32]| {
        if rng.below(2) == 0 {
            values[0]
        } else {
            values[rng.below(values.len())]
        }
    };
    let (mut accepted, mut refused) = (0, 0);
    for _ in 0..1000 {
        let rate = pick_u32(
            &mut rng,
            &[16_000, 8_000, 22_050, 44_100, 48_000, 12_345, 0, u32::MAX],
        );
        let fps = pick(
            &mut rng,
            &[
                25.0,
                60.0,
                1.0,
                240.0,
                240.1,
                0.5,
                0.0,
                -1.0,
                f32::NAN,
                f32::INFINITY,
                1e-30,
            ],
        );
        let ratio = pick_u32(&mut rng, &[4, 1, 2, 7, 40, 1000, 0, u32::MAX]);
        let bands = pick_u32(&mut rng, &[40, 1, 128, 129, 0, 300]) as u16;
        let window = pick(
            &mut rng,
            &[25.0, 1.0, 0.1, 128.0, 129.0, 1e9, -5.0, f32::NAN],
        );
        let f_lo = pick(&mut rng, &[0.0, 50.0, -1.0, 7999.0, f32::NAN]);
        let f_hi = pick(
            &mut rng,
            &[4000.0, 8000.0, 24_000.0, 0.0, f32::INFINITY, f32::NAN],
        );
        let mut c = MfscConfig::new(rate, fps, ratio)
            .with_bands(bands)
            .with_window_ms(window);
        if rng.below(2) == 0 {
            c = c.with_freq_range(f_lo, f_hi);
        }
        let n = 1 + rng.below(5000);
        let ints: Vec<i16> = (0..n)
            .map(|t| match rng.below(4) {
                0 => i16::MAX,
                1 => i16::MIN,
                2 => 0,
                _ => (t as i16).wrapping_mul(331),
            })
            .collect();
        let floats: Vec<f32> = ints
            .iter()
            .enumerate()
            .map(|(t, &s)| match t % 97 {
                0 => f32::NAN,
                1 => f32::INFINITY,
                2 => -3e38,
                _ => f32::from(s) / 32768.0,
            })
            .collect();
        let mut ok = true;
        let mut frames = 0;
        let r = mfsc::extract(&c, Samples::I16(&ints), |f| {
            ok &= bands_in_bounds(f.bands);
            frames += 1;
        })
        .and_then(|_| {
            mfsc::extract(&c, Samples::F32(&floats), |f| {
                ok &= bands_in_bounds(f.bands);
                frames += 1;
            })
        });
        match r {
            Ok(_) => {
                accepted += 1;
                let g = c.geometry().unwrap();
                assert!(ok, "{c:?}: features out of bounds");
                assert_eq!(frames as u64, 2 * g.frames_for(n as u64), "{c:?}");
            }
            Err(e) => {
                refused += 1;
                assert!(!e.to_string().is_empty());
                assert!(
                    c.geometry().is_err(),
                    "{c:?}: refused a valid configuration: {e}"
                );
            }
        }
    }
    println!("mfsc: 1000 configurations, {accepted} accepted, {refused} refused, 0 panics");
    assert!(
        accepted > 50 && refused > 200,
        "{accepted} accepted, {refused} refused"
    );
}

fn finite(f: &AnimFrame<'_>) -> bool {
    f.pca
        .iter()
        .chain(f.landmarks.iter().flatten())
        .all(|v| v.is_finite())
}

#[test]
fn mutated_shipped_models_load_or_refuse_and_what_loads_animates_finitely() {
    let clip = wav::read(&data("arctic_a0009.wav")).unwrap();
    let Samples::I16(audio) = clip.samples() else {
        panic!("16-bit clip")
    };
    let audio = &audio[..8000];
    let mut rng = Lcg(1);
    for name in [
        "tiny-audio.sfm",
        "tiny-audio-live.sfm",
        "tiny-multimodal.sfm",
    ] {
        let good = std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../models")
                .join(name),
        )
        .unwrap();
        let (mut loaded, mut frames) = (0, 0u64);
        for _ in 0..400 {
            let mut b = good.clone();
            for _ in 0..1 + rng.below(3) {
                let i = 16 + rng.below(b.len() - 16);
                b[i] = match rng.below(4) {
                    0 => 0xFF,
                    1 => 0x7F,
                    _ => rng.next() as u8,
                };
            }
            // A valid checksum, so the mutation reaches the decoder and the checks.
            let crc = speechface::crc32(&b[16..]);
            b[12..16].copy_from_slice(&crc.to_le_bytes());
            let Ok(m) = Model::from_bytes(&b) else {
                continue;
            };
            loaded += 1;
            let Some(n) = speechface::with_fft_len!(m.geometry().fft_len, N => {
                let req = Animator::<N>::requirements(&m);
                let mut ws = vec![0u32; req.workspace_words];
                let mut a = Animator::<N>::new(&m, &mut ws).unwrap();
                let mut all_finite = true;
                let mut count = 0u64;
                let mut check = |f: &AnimFrame<'_>| {
                    all_finite &= finite(f);
                    count += 1;
                };
                a.push_i16(audio, &mut check);
                a.finish(&mut check);
                assert!(all_finite, "{name}: a loading mutation gave non-finite landmarks");
                count
            }) else {
                panic!("{name}: an FFT length the loader accepted has no animator");
            };
            frames += n;
        }
        println!(
            "model {name}: 400 mutations, {loaded} loaded and animated ({frames} frames, all \
             finite), {} refused, 0 panics",
            400 - loaded
        );
        assert!(
            loaded > 100 && frames > 1000,
            "{name}: {loaded} loaded, {frames} frames"
        );
    }
}

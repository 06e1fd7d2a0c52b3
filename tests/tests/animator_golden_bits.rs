//! The animator's output bits, pinned: the fixture models in `tests/data/models/` (int8 and f32)
//! on a fixed 25 kHz signal with fixed phone events. The int8 path is integer arithmetic and
//! single IEEE operations, so these bits are what every machine must produce (the firmware
//! example holds the shipped models to the same standard on five cores: its log, hashes of every
//! frame, equals the host's, `firmware-example/check.sh`).
//!
//! Regenerate after a deliberate change:
//! `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test animator_golden_bits`

use std::fmt::Write as _;

use speechface::animator::{Animator, Viewport};
use speechface::model::Model;
use speechface::phones::Phone;
use speechface_tests::{check_golden, data, fnv1a64};

/// A deterministic 2 s signal: two gliding tones and an integer noise, amplitude-modulated.
fn clip() -> Vec<i16> {
    let mut s: u32 = 12345;
    (0..50_000u32)
        .map(|n| {
            s = s.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let t = n as f32 / 25_000.0;
            let env = libm::sinf(core::f32::consts::PI * t * 2.5).abs();
            let x = 0.4 * libm::sinf(2.0 * core::f32::consts::PI * (150.0 + 40.0 * t) * t)
                + 0.2 * libm::sinf(2.0 * core::f32::consts::PI * 1200.0 * t)
                + ((s >> 16) as f32 / 65536.0 - 0.5) * 0.1;
            (env * x * 32767.0) as i16
        })
        .collect()
}

fn events() -> Vec<(Phone, f64)> {
    ["sil", "b", "ae", "t", "sp", "m", "iy", "sil"]
        .iter()
        .enumerate()
        .map(|(i, p)| (Phone::parse(p).unwrap(), 0.1 + 0.23 * i as f64))
        .collect()
}

fn render(model_file: &str) -> String {
    let bytes = std::fs::read(data(model_file)).unwrap();
    let m = Model::from_bytes(&bytes).unwrap();
    let req = Animator::<1024>::requirements(&m);
    let mut ws = vec![0u32; req.workspace_words];
    let mut a = Animator::<1024>::new(&m, &mut ws).unwrap();
    a.set_viewport(Viewport::IDENTITY);
    let audio = clip();
    let ev = events();
    let mut frames: Vec<(Vec<f32>, [[f32; 2]; 36])> = Vec::new();
    let mut feed = speechface::animator::PhoneFeed::new(&ev, 25_000);
    let mut pushed = 0u64;
    for chunk in audio.chunks(400) {
        pushed += chunk.len() as u64;
        feed.until(&mut a, pushed).unwrap();
        a.push_i16(chunk, |f| frames.push((f.pca.to_vec(), *f.landmarks)));
    }
    feed.rest(&mut a).unwrap();
    a.finish(|f| frames.push((f.pca.to_vec(), *f.landmarks)));
    let pca_hash = fnv1a64(frames.iter().flat_map(|f| f.0.iter().copied()));
    let lm_hash = fnv1a64(frames.iter().flat_map(|f| f.1.iter().flatten().copied()));
    let mut out = String::new();
    writeln!(
        out,
        "# {model_file} on the synthetic clip of tests/tests/animator_golden_bits.rs"
    )
    .unwrap();
    writeln!(
        out,
        "# Regenerate: SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test animator_golden_bits"
    )
    .unwrap();
    writeln!(out, "frames {}", frames.len()).unwrap();
    writeln!(out, "pca_fnv1a64 {pca_hash:016x}").unwrap();
    writeln!(out, "landmarks_fnv1a64 {lm_hash:016x}").unwrap();
    for j in [0, frames.len() / 2, frames.len() - 1] {
        let words: Vec<String> = frames[j]
            .0
            .iter()
            .map(|v| format!("{:08x}", v.to_bits()))
            .collect();
        writeln!(out, "frame {j} {}", words.join(" ")).unwrap();
    }
    out
}

fn check(model_file: &str, golden: &str) {
    check_golden(golden, &render(model_file), "the animator's bits");
}

#[test]
fn int8_animator_bits_are_pinned() {
    check(
        "models/fixture_multimodal_int8.sfm",
        "animator_bits_fixture_int8.txt",
    );
}

#[test]
fn f32_animator_bits_are_pinned() {
    check(
        "models/fixture_multimodal_f32.sfm",
        "animator_bits_fixture_f32.txt",
    );
}

#[test]
fn the_fixture_models_say_what_remakes_them() {
    for name in ["fixture_multimodal_int8", "fixture_multimodal_f32"] {
        let bytes = std::fs::read(data(&format!("models/{name}.sfm"))).unwrap();
        let m = speechface::model::Model::from_bytes(&bytes).unwrap();
        assert_eq!(m.name(), name);
        assert!(
            m.blob()
                .provenance
                .starts_with("tests/examples/fixture_models.rs"),
            "{}",
            m.blob().provenance
        );
    }
}

#[test]
fn frame_count_follows_the_audio_length() {
    let got = render("models/fixture_multimodal_int8.sfm");
    // 50 000 samples, hop 250 (25 kHz, 25 fps, r = 4): 200 audio frames, 50 video frames.
    assert!(got.contains("frames 50\n"), "{got}");
}

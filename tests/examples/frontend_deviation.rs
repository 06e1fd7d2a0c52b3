//! How far the integer front-end moves a model's landmarks from the `f32` one's:
//!
//! `cargo run --release -p speechface-tests --example frontend_deviation -- MODEL.sfm A.wav B.wav …`
//! (audio only), or `… -- MODEL.sfm --corpus DIR --speaker S` (a corpus `speechface corpus
//! import` wrote: the speaker's utterances, with their phone events for models that read them)
//!
//! prints the RMS and the largest distance per landmark (px) and a bound on the relative change
//! of a shape MSE `M` (px² per landmark) measured on the same utterances: `|√M' − √M| ≤ RMS`
//! (Minkowski), so `|M'/M − 1| ≤ 2·RMS/√M + RMS²/M`.
//!
//! With `--against OTHER.sfm` after MODEL.sfm, both run the `f32` front-end and the deviation is
//! MODEL's from OTHER's (e.g. a model with a colour reference against the same one without).

use speechface::animator::Viewport;
use speechface::phones::Phone;
use speechface_host::convert::runtime::{FrontEnd, animate_front, events};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (model_path, rest) = args
        .split_first()
        .expect("usage: MODEL.sfm (WAV… | --corpus DIR --speaker S)");
    let bytes = std::fs::read(model_path).unwrap_or_else(|e| panic!("{model_path}: {e}"));
    let model = speechface::model::Model::from_bytes(&bytes).expect("a speechface model");
    let (other_bytes, rest) = match rest {
        [flag, other, rest @ ..] if flag == "--against" => (
            Some(std::fs::read(other).unwrap_or_else(|e| panic!("{other}: {e}"))),
            rest,
        ),
        _ => (None, rest),
    };
    let other = other_bytes
        .as_ref()
        .map(|b| speechface::model::Model::from_bytes(b).expect("a speechface model"));
    // (audio file, phone events) of each utterance.
    let mut inputs: Vec<(std::path::PathBuf, Vec<(Phone, f64)>)> = Vec::new();
    if rest.first().map(String::as_str) == Some("--corpus") {
        let [_, dir, flag, speaker] = rest else {
            panic!("usage: MODEL.sfm --corpus DIR --speaker S");
        };
        assert_eq!(
            flag, "--speaker",
            "usage: MODEL.sfm --corpus DIR --speaker S"
        );
        let dir = std::path::Path::new(dir);
        let manifest = speechface_host::data::corpus::Manifest::read(dir).expect("a corpus");
        for (i, u) in manifest.utterances.iter().enumerate() {
            if &u.speaker == speaker {
                let u = manifest.load(dir, i).expect("an utterance");
                let ev = if model.arch().uses_phones() {
                    events(&u.phones)
                } else {
                    Vec::new()
                };
                inputs.push((u.audio_path, ev));
            }
        }
    } else {
        inputs.extend(rest.iter().map(|w| (w.into(), Vec::new())));
    }
    let (mut sq, mut n, mut max) = (0f64, 0u64, 0f64);
    for (wav, ev) in &inputs {
        let audio = speechface_host::io::wav::read(wav).expect("a WAV file");
        let run = |fe, m| {
            animate_front(fe, m, &audio, ev, Viewport::IDENTITY, 160, |_| {}).expect("animates")
        };
        let (a, b) = match &other {
            Some(o) => (run(FrontEnd::F32, &model), run(FrontEnd::F32, o)),
            None => (run(FrontEnd::F32, &model), run(FrontEnd::Fixed, &model)),
        };
        for (fa, fb) in a.iter().zip(&b) {
            for (p, q) in fa.landmarks.iter().zip(&fb.landmarks) {
                let d2 = f64::from(p[0] - q[0]).powi(2) + f64::from(p[1] - q[1]).powi(2);
                sq += d2;
                n += 1;
                max = max.max(d2.sqrt());
            }
        }
    }
    let rms = (sq / n.max(1) as f64).sqrt();
    println!(
        "{model_path}: {} utterances, {n} landmark positions: RMS {rms:.6} px, max {max:.4} px",
        inputs.len()
    );
    println!(
        "bound on |MSE'/MSE - 1| for a per-landmark MSE M: 2·{rms:.6}/√M + {:.2e}/M",
        rms * rms
    );
}

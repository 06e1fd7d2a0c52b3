//! A model's synthetic test shape MSE through the animator, as a device streams the audio
//! (front-end, colour normalisation if the model has it, network, temporal mean), instead of
//! `speechface eval`'s windows from prepared features:
//!
//! `cargo run --release -p speechface-tests --example animator_mse -- MODEL.sfm PREPARED CORPUS`
//!
//! PREPARED is the prepared folder the model was trained on (its test split and true shapes),
//! CORPUS the corpus it was prepared from (the test utterances' audio, and their phone events
//! for models that read phones). Prints the MSE per landmark (px², 150 px frame) over the frames
//! with landmarks.

use speechface::animator::Viewport;
use speechface_host::convert::runtime::{animate, events};
use speechface_host::data::prepare::{Part, Prepared};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model_path, prepared, corpus] = args.as_slice() else {
        panic!("usage: MODEL.sfm PREPARED CORPUS");
    };
    let bytes = std::fs::read(model_path).unwrap_or_else(|e| panic!("{model_path}: {e}"));
    let model = speechface::model::Model::from_bytes(&bytes).expect("a speechface model");
    let prepared = Prepared::read(std::path::Path::new(prepared)).expect("prepared data");
    let dir = std::path::Path::new(corpus);
    let manifest = speechface_host::data::corpus::Manifest::read(dir).expect("a corpus");
    let (mut sum, mut frames, mut utterances) = (0f64, 0usize, 0usize);
    for u in prepared
        .data
        .utterances
        .iter()
        .filter(|u| u.part == Part::Test)
    {
        let i = manifest
            .utterances
            .iter()
            .position(|e| e.id == u.id)
            .unwrap_or_else(|| panic!("{} is not in the corpus", u.id));
        let c = manifest.load(dir, i).expect("an utterance");
        let audio = speechface_host::io::wav::read(&c.audio_path).expect("a WAV file");
        let ev = if model.arch().uses_phones() {
            events(&c.phones)
        } else {
            Vec::new()
        };
        let out = animate(&model, &audio, &ev, Viewport::IDENTITY, 160, |_| {}).expect("animates");
        for &[a, b] in &u.pieces {
            let end = b.min(out.len()).min(u.frames);
            for (v, frame) in out.iter().enumerate().take(end).skip(a) {
                let truth = &u.shapes[v * 72..(v + 1) * 72];
                let got = frame.landmarks.iter().flatten().map(|&x| f64::from(x));
                let se: f64 = got
                    .zip(truth)
                    .map(|(p, &t)| (p - f64::from(t)).powi(2))
                    .sum();
                sum += se / 36.0;
                frames += 1;
            }
        }
        utterances += 1;
    }
    println!(
        "{model_path}: {utterances} test utterances, {frames} frames: shape MSE {:.4} px² per landmark (animator path)",
        sum / frames.max(1) as f64
    );
}

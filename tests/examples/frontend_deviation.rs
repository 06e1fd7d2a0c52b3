//! How far the integer front-end moves a model's landmarks from the `f32` one's, over WAV files:
//! `cargo run --release -p speechface-tests --example frontend_deviation -- MODEL.sfm A.wav B.wav
//! …` prints the RMS and largest distance per landmark (px) and a bound on the relative change of
//! a shape MSE `M` (px²) measured on the same files: `|√M' − √M| ≤ RMS` (Minkowski), so
//! `|M'/M − 1| ≤ 2·RMS/√M + RMS²/M`. Audio-only models (no phone events are pushed).

use speechface_host::runtime::{FrontEnd, InMemory, animate_with};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (model_path, wavs) = args.split_first().expect("usage: MODEL.sfm WAV…");
    let bytes = std::fs::read(model_path).unwrap_or_else(|e| panic!("{model_path}: {e}"));
    let model = speechface::model::Model::from_bytes(&bytes).expect("a speechface model");
    let (mut sq, mut n, mut max) = (0f64, 0u64, 0f64);
    for wav in wavs {
        let audio = speechface_host::wav::read(std::path::Path::new(wav)).expect("a WAV file");
        let run = |fe| {
            let mut frames = Vec::new();
            animate_with(
                fe,
                &model,
                &mut InMemory::new(&audio),
                &[],
                speechface::animator::Viewport::IDENTITY,
                160,
                |_| {},
                |f| frames.push(f.landmarks),
            )
            .expect("animates");
            frames
        };
        let (a, b) = (run(FrontEnd::F32), run(FrontEnd::Fixed));
        for (fa, fb) in a.iter().zip(&b) {
            for (p, q) in fa.iter().zip(fb) {
                let d2 = f64::from(p[0] - q[0]).powi(2) + f64::from(p[1] - q[1]).powi(2);
                sq += d2;
                n += 1;
                max = max.max(d2.sqrt());
            }
        }
    }
    let rms = (sq / n.max(1) as f64).sqrt();
    println!(
        "{model_path}: {} files, {n} landmark positions: RMS {rms:.6} px, max {max:.4} px",
        wavs.len()
    );
    println!(
        "bound on |MSE'/MSE - 1| for a per-landmark MSE M: 2·{rms:.6}/√M + {:.2e}/M",
        rms * rms
    );
}

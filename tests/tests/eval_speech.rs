//! `speechface eval-speech` on the bundled real clips (14 in `realspeech/`, CMU ARCTIC a0007 and
//! a0009) with the shipped models.
//!
//! The audio-only models' figures (2026-12-18, with their colour references) are
//! from the same benchmark with `SF_AUDIO_MODEL=tiny-audio.sfm` and `tiny-audio-live.sfm`.
//!
//! The pinned figures are those the project's real-speech benchmark
//! (`../shared/tools/lipsync_bench/bench.py --tools sf_audio,sf_mm`, `CLIPS_DIR=tests/data/realspeech`,
//! `ARCTIC=tests/data`, 2026-12-15) printed for the same models on the same clips: the command
//! must give the same point figures as the benchmark, segment for segment.

use std::path::{Path, PathBuf};

use speechface_host::animate::speech_eval::{self, Figures};
use speechface_tests::data;
use speechface_tests::fixtures::tempdir;

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(name)
}

fn clips() -> Vec<PathBuf> {
    vec![data("realspeech"), data("")]
}

fn counts(f: &Figures) -> [usize; 3] {
    [f.pbm_closed.n, f.pauses_closed.n, f.class_agreement.n]
}

fn value(x: Option<f64>) -> f64 {
    x.expect("a figure")
}

#[test]
fn the_clips_are_found_with_their_labels() {
    let mut found = Vec::new();
    for d in clips() {
        found.extend(speech_eval::clips_in(&d).unwrap());
    }
    assert_eq!(found.len(), 16, "{found:?}");
    let a9 = found.iter().find(|c| c.name == "arctic_a0009").unwrap();
    assert!(a9.phones.ends_with("arctic_a0009_phone.lab"));
    assert!(
        !found.iter().any(|c| c.name == "arctic_a0007_44k1"),
        "no labels: skipped"
    );
}

#[test]
fn audio_only_and_multimodal_figures_are_the_benchmarks() {
    let out = tempdir("eval-speech");
    let audio = speech_eval::run(
        &model("tiny-audio.sfm"),
        &clips(),
        &out.join("audio"),
        false,
    )
    .unwrap();
    let mm = speech_eval::run(
        &model("tiny-multimodal.sfm"),
        &clips(),
        &out.join("mm"),
        false,
    )
    .unwrap();
    for (r, reads) in [(&audio, false), (&mm, true)] {
        assert_eq!(r.clips.len(), 16);
        assert_eq!(r.reads_phones, reads);
        // The reference segments do not depend on the model: 56 p/b/m, 31 pauses of 150 ms or
        // more, 278 segments with a viseme class, as the benchmark counts them.
        assert_eq!(counts(&r.pooled), [56, 31, 278]);
        for f in [&r.pooled.pbm_closed, &r.pooled.pauses_closed, &r.pooled.auc] {
            let (v, [lo, hi]) = (value(f.value), f.ci.unwrap());
            assert!((0.0..=1.0).contains(&v) && lo <= v && v <= hi, "{f:?}");
        }
        let dir = out.join(if reads { "mm" } else { "audio" });
        for file in ["report.json", "report.md", "openness.png"] {
            assert!(dir.join(file).is_file(), "{file}");
        }
    }
    // The benchmark's figures (k of n as it prints them; for tiny-audio.sfm as shipped
    // 2026-12-18: varied-text corpus with 48 espeak-ng voices and speed copies,
    // `--gap-weight 4 --open-penalty 10`, converted `--colour`; 28/56 and AUC 0.87, lag 0,
    // without the colour reference).
    let p = &audio.pooled;
    assert_eq!(value(p.pbm_closed.value), 31.0 / 56.0);
    assert_eq!(value(p.pauses_closed.value), 31.0 / 31.0);
    assert_eq!(value(p.class_agreement.value), 143.0 / 278.0);
    assert!((value(p.auc.value) - 0.85).abs() < 0.005);
    assert_eq!(audio.best_lag_median_ms, Some(-20.0));
    assert_eq!(audio.lookahead_ms, 127.5);
    // tiny-multimodal.sfm as shipped 2026-12-18 (varied-text corpus, lips closed at rest).
    let p = &mm.pooled;
    assert_eq!(value(p.pbm_closed.value), 55.0 / 56.0);
    assert_eq!(value(p.pauses_closed.value), 31.0 / 31.0);
    assert_eq!(value(p.class_agreement.value), 190.0 / 278.0);
    assert!((value(p.auc.value) - 0.98).abs() < 0.005);
    assert_eq!(mm.best_lag_median_ms, Some(0.0));
    // The landmark visemes beat answering "open" every time (157 of 278) given the true phones.
    assert!(value(mm.pooled.class_agreement.value) > 157.0 / 278.0);
    // Given the true phones, the lips close at more bilabials than from the audio alone.
    assert!(value(mm.pooled.pbm_closed.value) > value(audio.pooled.pbm_closed.value) + 0.2);
    let md = std::fs::read_to_string(out.join("audio/report.md")).unwrap();
    assert!(
        md.contains("**pooled**") && md.contains("arctic_a0009"),
        "{md}"
    );
}

#[test]
fn the_live_model_waits_at_most_60_ms_and_gives_the_benchmarks_figures() {
    let out = tempdir("eval-speech-live");
    let live = speech_eval::run(&model("tiny-audio-live.sfm"), &clips(), &out, false).unwrap();
    assert!(!live.reads_phones);
    assert_eq!(live.lookahead_ms, 57.5);
    assert_eq!(counts(&live.pooled), [56, 31, 278]);
    // bench.py with SF_AUDIO_MODEL=tiny-audio-live.sfm, 2026-12-18 (the int8 model
    // trained on the corpus with espeak-ng voices, --gap-weight 4 --open-penalty 10
    // --quant-noise 16, converted --colour; 34/56, AUC 0.91, lag 0 without the reference).
    let p = &live.pooled;
    assert_eq!(value(p.pbm_closed.value), 35.0 / 56.0);
    assert_eq!(value(p.pauses_closed.value), 30.0 / 31.0);
    assert_eq!(value(p.class_agreement.value), 158.0 / 278.0);
    assert!((value(p.auc.value) - 0.92).abs() < 0.005);
    assert_eq!(live.best_lag_median_ms, Some(-20.0));
}

#[test]
fn the_lookahead_curve_orders_models_by_their_lookahead() {
    let out = tempdir("lookahead-curve");
    // A synthetic report as `speechface eval` writes it, one per model.
    let report = |name: &str, pca: f64, shape: f64| {
        let p = out.join(format!("{name}.json"));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(
            &p,
            format!(r#"{{"rows": [{{"figures": {{"pca_mse": {pca}, "shape_mse": {shape}}}}}]}}"#),
        )
        .unwrap();
        p
    };
    let models = [model("tiny-multimodal.sfm"), model("tiny-audio.sfm")];
    let synthetic = [report("mm", 2.0, 0.8), report("audio", 2.4, 0.9)];
    let curve =
        speechface_host::animate::lookahead::run(&models, &clips(), &synthetic, &out.join("c"))
            .unwrap();
    // Sorted by the lookahead the animator waits for: the audio model's centred 28,11,1 windows
    // (127.5 ms) before the multimodal one's (287.5 ms, its windows reach further).
    let ms: Vec<f64> = curve.points.iter().map(|p| p.lookahead_ms).collect();
    assert_eq!(ms, [127.5, 287.5]);
    assert_eq!(curve.points[0].synthetic_pca_mse, Some(2.4));
    assert_eq!(curve.points[1].synthetic_shape_mse, Some(0.8));
    // Each point is eval-speech's pooled figure for that model.
    let audio = speech_eval::run(&models[1], &clips(), &out.join("audio"), false).unwrap();
    assert_eq!(curve.points[0].pbm_closed, audio.pooled.pbm_closed);
    assert_eq!(curve.points[0].auc, audio.pooled.auc);
    assert_eq!((curve.clips, curve.seconds.round()), (16, 81.0));
    for f in ["curve.json", "curve.md", "curve.png"] {
        assert!(out.join("c").join(f).is_file(), "{f}");
    }
    assert!(
        curve.markdown().contains("| 127.5 |"),
        "{}",
        curve.markdown()
    );
    // One synthetic report per model, or none; a file that is not `eval`'s is named.
    let e = speechface_host::animate::lookahead::curve(&models, &clips(), &synthetic[..1])
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 synthetic reports for 2 models"), "{e}");
    let bad = out.join("bad.json");
    std::fs::write(&bad, "{}").unwrap();
    let e = speechface_host::animate::lookahead::curve(&models[..1], &clips(), &[bad])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.json") && e.contains("speechface eval"),
        "{e}"
    );
}

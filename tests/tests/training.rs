//! Training with burn (feature `train`): both branches learn, a tiny model overfits a tiny
//! corpus, checkpoints reload to identical outputs, runs are reproducible and resumable, and
//! int8-aware noise takes the converter's steps.
#![cfg(feature = "train")]

use burn::prelude::*;
use speechface_host::data::prepare::{Part, Prepared};
use speechface_host::train::data::batch;
use speechface_host::train::inference::Run;
use speechface_host::train::model::Arch;
use speechface_host::train::training::{DeviceChoice, TrainOptions, model_config, train};
use speechface_tests::fixtures::{self, tempdir};

fn exclusive() -> std::sync::MutexGuard<'static, ()> {
    fixtures::burn_rng_lock()
}

#[test]
fn gradients_reach_both_branches_of_the_multimodal_net() {
    let _turn = exclusive();
    let grid = fixtures::prepared_grid("grad");
    let prep = &grid.prep;
    let p = Prepared::read(prep).unwrap();
    let config = model_config(&p, Arch::Multimodal, fixtures::small_sizes()).unwrap();
    let device = Device::flex().autodiff();
    device.seed(3);
    let net = config.init(&device).unwrap();
    let samples: Vec<_> = p.samples(Part::Train).into_iter().take(16).collect();
    let b = batch(&p, &config, &samples, &device, None);
    let loss = net
        .forward(b.phones, b.audio)
        .sub(b.targets)
        .powi_scalar(2)
        .mean();
    let grads = loss.backward();
    let norm = |t: Option<Tensor<2>>| -> f32 { t.expect("a gradient").abs().sum().into_scalar() };
    let text_w = net.text.as_ref().unwrap().layers[0]
        .weight
        .val()
        .grad(&grads);
    let speech_w = net.speech.as_ref().unwrap().layers[0]
        .weight
        .val()
        .grad(&grads);
    assert!(norm(text_w) > 0.0, "text branch receives gradient");
    assert!(norm(speech_w) > 0.0, "speech branch receives gradient");
    let conv: Tensor<3> = net.speech.as_ref().unwrap().conv1.weight.val();
    let g: f32 = conv
        .grad(&grads)
        .expect("conv gradient")
        .abs()
        .sum()
        .into_scalar();
    assert!(g > 0.0, "through the convolutions too");
}

fn opts(arch: Arch, epochs: usize) -> TrainOptions {
    let mut o = TrainOptions::new(arch, fixtures::small_sizes());
    o.epochs = epochs;
    o.patience = 1000;
    o.batch = 16;
    o.learning_rate = 3e-3;
    o.seed = 5;
    o.device = DeviceChoice::Flex;
    o
}

#[test]
fn a_tiny_model_overfits_a_tiny_corpus() {
    let _turn = exclusive();
    let grid = fixtures::prepared_grid("overfit");
    let prep = &grid.prep;
    let run = tempdir("overfit-run");
    let s = train(prep, &run, &opts(Arch::Multimodal, 200), false, false).unwrap();
    let first = s.log[0].train_mse;
    let last = s.log.last().unwrap().train_mse;
    assert!(last < 0.1 * first, "training MSE {first} → {last}");
    for f in [
        "run.json",
        "best.bpk",
        "last.bpk",
        "optim.bpk",
        "log.json",
        "loss.png",
        "pipeline.json",
    ] {
        assert!(run.join(f).is_file(), "{f}");
    }
}

#[test]
fn checkpoints_reload_to_identical_outputs_and_runs_reproduce_and_resume() {
    let _turn = exclusive();
    let grid = fixtures::prepared_grid("reload");
    let prep = &grid.prep;
    let p = Prepared::read(prep).unwrap();
    let a = tempdir("reload-a");
    let b = tempdir("reload-b");
    let c = tempdir("reload-c");
    let sa = train(prep, &a, &opts(Arch::Speech, 3), false, false).unwrap();
    let sb = train(prep, &b, &opts(Arch::Speech, 3), false, false).unwrap();
    assert_eq!(
        sa.log.iter().map(|e| e.train_mse).collect::<Vec<_>>(),
        sb.log.iter().map(|e| e.train_mse).collect::<Vec<_>>(),
        "same seed, same run"
    );
    // 2 epochs, then resume to 3: the same as 3 in one go.
    train(prep, &c, &opts(Arch::Speech, 2), false, false).unwrap();
    let sc = train(prep, &c, &opts(Arch::Speech, 3), true, false).unwrap();
    assert_eq!(sc.log.len(), 3);
    assert_eq!(
        sc.log.iter().map(|e| e.val_mse).collect::<Vec<_>>(),
        sa.log.iter().map(|e| e.val_mse).collect::<Vec<_>>(),
        "resumed = uninterrupted"
    );

    let samples = p.samples(Part::Val);
    let r1 = Run::load(&a, DeviceChoice::Flex).unwrap();
    let r2 = Run::load(&b, DeviceChoice::Flex).unwrap();
    let y1 = r1.predict(&p, &samples);
    let y2 = r2.predict(&p, &samples);
    assert_eq!(y1.len(), samples.len() * r1.config().output);
    assert!(
        y1.iter().zip(&y2).all(|(x, y)| x.to_bits() == y.to_bits()),
        "reloaded checkpoints agree bit for bit"
    );
    // And the best epoch's validation MSE is what the reloaded network gives.
    let mse = speechface_host::train::training::mse(&r1.net, &p, r1.config(), &samples, &r1.device);
    assert!(
        (mse - sa.info.best_val_mse).abs() <= 1e-6 * mse.max(1.0),
        "{mse} vs {}",
        sa.info.best_val_mse
    );
}

#[test]
fn the_quick_study_runs_end_to_end() {
    let _turn = exclusive();
    // synthesise → import → prepare → train the three networks → evaluate, on both presets.
    let out = tempdir("study-quick");
    let opts = speechface_host::train::study::StudyOptions {
        preset: "tiny".into(),
        epochs: 2,
        samples_per_epoch: Some(2048),
        quick: true,
        seed: 2,
        seeds: 1,
        protocol: speechface_host::train::study::Protocol::Speakers,
        progress: false,
    };
    let table = speechface_host::train::study::run(&out, &opts).unwrap();
    for arch in ["text", "speech", "multimodal"] {
        assert!(
            table.lines().any(|l| l.starts_with(&format!("| {arch} |"))),
            "{table}"
        );
    }
    for name in ["grid", "savee"] {
        let text = std::fs::read_to_string(out.join(name).join("report.json")).unwrap();
        let report: speechface_host::train::report::Report = serde_json::from_str(&text).unwrap();
        assert_eq!(report.split, "test");
        assert_eq!(report.rows.len(), 3);
        for r in &report.rows {
            let f = &r.figures;
            assert!(
                f.frames > 0
                    && f.pca_mse.is_finite()
                    && f.shape_mse.is_finite()
                    && f.shape_mse > 0.0,
                "{r:?}"
            );
        }
        assert!(
            out.join(name)
                .join("run-multimodal")
                .join("loss.png")
                .is_file()
        );
        assert!(out.join(name).join("shape_modes.png").is_file());
    }
    assert!(
        std::fs::read_to_string(out.join("study.md"))
            .unwrap()
            .contains("Synthetic data")
    );
}

#[test]
fn the_lip_gap_weight_and_its_open_penalty_change_the_loss_and_are_recorded() {
    let _turn = exclusive();
    let grid = fixtures::prepared_grid("gap");
    let prep = &grid.prep;
    let (_, gap, run) = trains_otherwise(prep, "gap", |o| o.gap_weight = 4.0);
    assert_eq!(run["options"]["gap_weight"], 4.0);
    assert_eq!(run["options"]["open_penalty"], 0.0);
    // The open penalty tilts the gap term: another loss than the gap weight's alone.
    let (_, tilted, run) = trains_otherwise(prep, "open", |o| {
        o.gap_weight = 4.0;
        o.open_penalty = 3.0;
    });
    assert_eq!(run["options"]["open_penalty"], 3.0);
    let losses = |s: &speechface_host::train::training::TrainSummary| -> Vec<f64> {
        s.log.iter().map(|e| e.train_mse).collect()
    };
    assert_ne!(losses(&gap), losses(&tilted));
    // The penalty weighs only the errors towards open: +1 and −1 px give 1 + 3 × ½.
    let device = DeviceChoice::Flex.device().unwrap();
    let gap_loss = |errors: [f32; 2], penalty: f64| -> f32 {
        let t = Tensor::<2>::from_data(TensorData::new(errors.to_vec(), [2, 1]), &device);
        speechface_host::train::training::gap_loss(t, 1.0, penalty).into_scalar()
    };
    assert_eq!(
        (gap_loss([1.0, -1.0], 0.0), gap_loss([1.0, -1.0], 3.0)),
        (1.0, 2.5)
    );
    assert_eq!(
        gap_loss([-1.0, -1.0], 3.0),
        1.0,
        "narrower than the face: no penalty"
    );
    // A penalty without the gap term it weighs is refused, by name.
    let mut o = opts(Arch::Speech, 1);
    o.open_penalty = 3.0;
    let e = train(prep, &tempdir("open-alone"), &o, false, false).unwrap_err();
    assert!(e.to_string().contains("--gap-weight"), "{e}");
    // Older run.json files, without the field, still read (as no penalty).
    let mut old = run.clone();
    old["options"]
        .as_object_mut()
        .unwrap()
        .remove("open_penalty");
    let info: speechface_host::train::training::RunInfo = serde_json::from_value(old).unwrap();
    assert_eq!(info.options.open_penalty, 0.0);
}

/// Two 2-epoch speech trainings with one seed, the second with `change`: its losses are finite
/// and differ from the first's. Returns the second's run folder, summary and `run.json`.
fn trains_otherwise(
    prep: &std::path::Path,
    name: &str,
    change: impl FnOnce(&mut TrainOptions),
) -> (
    fixtures::Scratch,
    speechface_host::train::training::TrainSummary,
    serde_json::Value,
) {
    let (plain, changed) = (
        tempdir(&format!("{name}-plain")),
        tempdir(&format!("{name}-changed")),
    );
    let a = train(prep, &plain, &opts(Arch::Speech, 2), false, false).unwrap();
    let mut o = opts(Arch::Speech, 2);
    change(&mut o);
    let b = train(prep, &changed, &o, false, false).unwrap();
    let mses = |s: &speechface_host::train::training::TrainSummary| -> Vec<f64> {
        s.log.iter().map(|e| e.train_mse).collect()
    };
    assert!(mses(&b).iter().all(|m| m.is_finite()));
    assert_ne!(mses(&a), mses(&b), "the same seed trains otherwise");
    let run =
        serde_json::from_str(&std::fs::read_to_string(changed.join("run.json")).unwrap()).unwrap();
    (changed, b, run)
}

#[test]
fn quant_noise_takes_the_converters_steps_acts_in_training_only_and_is_recorded() {
    use speechface_host::convert::{self, Calibration, Meta, PipelineParts, Quant};
    use speechface_host::parity::BurnReference;
    use speechface_host::train::training::quant_noise;
    let _turn = exclusive();
    let grid = fixtures::prepared_grid("qnoise");
    let prep = &grid.prep;
    let p = Prepared::read(prep).unwrap();
    let config = model_config(&p, Arch::Speech, fixtures::small_sizes()).unwrap();
    assert!(quant_noise(&p, &config, 0.0).is_none(), "0: no noise");
    let noise = quant_noise(&p, &config, 0.5).unwrap();

    let (noisy, b, run) = trains_otherwise(prep, "qnoise", |o| o.quant_noise = 0.5);
    assert_eq!(run["options"]["quant_noise"], 0.5);

    // The steps are the converter's: its input scale from the same calibration windows, the
    // saturation-limited pre-activation step, the 1/127 of a tanh output.
    let reference = BurnReference::load(&noisy).unwrap();
    let parts = PipelineParts::from_pipeline(&p.pipeline).unwrap();
    let cal = Calibration::Prepared {
        prepared: &p,
        frames: convert::DEFAULT_CALIBRATION_FRAMES,
    };
    let meta = Meta {
        name: "fixture quant noise".into(),
        provenance: "tests/tests/training.rs".into(),
    };
    let c = convert::convert(&reference.net, &parts, Quant::Int8, Some(&cal), &meta).unwrap();
    let input = c
        .report
        .tensors
        .iter()
        .find(|t| t.name.starts_with("mfsc"))
        .unwrap();
    assert_eq!(noise.input, 0.5 * input.scale, "{:?}", c.report.tensors);
    assert_eq!(noise.pre, 0.5 * convert::t_sat() / 127.0);
    assert_eq!(noise.act, 0.5 / 127.0);

    // Evaluation is noise-free: the reloaded network predicts the same bits twice, and its
    // validation MSE is the logged one.
    let samples = p.samples(Part::Val);
    let r = Run::load(&noisy, DeviceChoice::Flex).unwrap();
    let (y1, y2) = (r.predict(&p, &samples), r.predict(&p, &samples));
    assert!(y1.iter().zip(&y2).all(|(x, y)| x.to_bits() == y.to_bits()));
    let mse = speechface_host::train::training::mse(&r.net, &p, r.config(), &samples, &r.device);
    assert!(
        (mse - b.info.best_val_mse).abs() <= 1e-6 * mse.max(1.0),
        "{mse} vs {}",
        b.info.best_val_mse
    );
}

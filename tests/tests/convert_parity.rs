//! Train → convert → parity on the tiny GRID-like fixture (feature `train`): the runtime's f32
//! path reproduces burn to 1e-4, its int8 path stays within the landmark and MSE bounds, for all
//! three modes.
#![cfg(feature = "train")]

use speechface::model::{Arch, Model, Precision};
use speechface_host::convert::{self, Calibration, Meta, PipelineParts, Quant};
use speechface_host::data::prepare::Prepared;
use speechface_host::parity::{self, BurnReference};
use speechface_host::train::model::Arch as TrainArch;
use speechface_host::train::training::{DeviceChoice, TrainOptions, train};
use speechface_tests::fixtures::{self, tempdir};

/// The small network trained `epochs` on the prepared fixture `prep`, in a temporary run folder.
fn train_small(
    prep: &std::path::Path,
    name: &str,
    arch: TrainArch,
    epochs: usize,
) -> fixtures::Scratch {
    let run = tempdir(name);
    let mut o = TrainOptions::new(arch, fixtures::small_sizes());
    o.epochs = epochs;
    o.patience = 1000;
    o.batch = 16;
    o.learning_rate = 3e-3;
    o.seed = 9;
    o.device = DeviceChoice::Flex;
    train(prep, &run, &o, false, false).unwrap();
    run
}

#[test]
fn trained_models_convert_and_keep_parity_in_every_mode() {
    let _one_at_a_time = fixtures::burn_rng_lock();
    let grid = fixtures::prepared_grid("parity");
    let (prep, src) = (&grid.prep, &grid.src);
    let p = Prepared::read(prep).unwrap();
    for (arch, want) in [
        (TrainArch::Multimodal, Arch::Multimodal),
        (TrainArch::Speech, Arch::Speech),
        (TrainArch::Text, Arch::Text),
    ] {
        let run = train_small(prep, &format!("parity-{}", arch.name()), arch, 25);

        let reference = BurnReference::load(&run).unwrap();
        let parts = PipelineParts::from_pipeline(&p.pipeline).unwrap();
        let meta = Meta {
            name: format!("fixture {}", arch.name()),
            provenance: "tests/tests/convert_parity.rs".into(),
        };
        // int8 without calibration data is refused with the fix in the message.
        let e = convert::convert(&reference.net, &parts, Quant::Int8, None, &meta).unwrap_err();
        assert!(e.to_string().contains("--calibrate"), "{e}");
        let cal = Calibration::Prepared {
            prepared: &p,
            frames: 2000,
        };
        let int8 =
            convert::convert(&reference.net, &parts, Quant::Int8, Some(&cal), &meta).unwrap();
        let f32 = convert::convert(&reference.net, &parts, Quant::F32, None, &meta).unwrap();
        let r = &int8.report;
        assert_eq!(r.file_bytes, int8.bytes.len());
        assert!(r.calibration_frames > 0);
        let pre_tanh = r
            .tensors
            .iter()
            .filter(|t| t.name.contains("pre-tanh"))
            .count();
        let expected_layers = match want {
            Arch::Multimodal => 2 + 2 + 1,
            Arch::Speech => 2 + 1,
            Arch::Text => 2,
        };
        assert_eq!(pre_tanh, expected_layers, "{:?}", r.tensors);
        assert!(
            r.tensors.iter().all(
                |t| t.scale > 0.0 && t.scale <= convert::t_sat() / 127.0 + 1e-12
                    || t.name.starts_with("mfsc")
            ),
            "{:?}",
            r.tensors
        );
        assert!(
            f32.bytes.len() > 3 * int8.report.weight_bytes,
            "f32 weights are 4 bytes each"
        );

        let m = Model::from_bytes(&int8.bytes).unwrap();
        assert_eq!((m.arch(), m.precision()), (want, Precision::Int8));
        let samples = parity::samples_of(&p);
        let report = parity::compare("int8", &m, &reference, &p, &samples, true).unwrap();
        println!("{}\n{report}\n", int8.report);
        assert_eq!(report.paths.len(), 2);
        assert!(report.passed(), "{report}");
        // The f32 model file alone: one path, still bit-close.
        let mf = Model::from_bytes(&f32.bytes).unwrap();
        let rf = parity::compare("f32", &mf, &reference, &p, &samples, true).unwrap();
        assert_eq!(rf.paths.len(), 1);
        assert!(rf.passed(), "{rf}");
        // The runtime's int8 output is not the float output: the comparison can fail.
        assert!(report.paths[1].pca_max_abs > report.paths[0].pca_max_abs);

        // On recordings: the fixture's own 25 kHz clips (no labels beside them, so only the
        // speech model runs); the streaming animator matches the batch windows.
        let wav = src.join("audio_25k/s1/bbaf2n.wav");
        if want == Arch::Speech {
            let rec = parity::prepared_from_recordings(&m, std::slice::from_ref(&wav)).unwrap();
            let s = parity::samples_of(&rec);
            assert_eq!(s.len(), rec.data.utterances[0].frames);
            let r = parity::compare("int8", &m, &reference, &rec, &s, false).unwrap();
            assert!(r.passed() && r.reference_shape_mse.is_none(), "{r}");
            let d = parity::animator_vs_batch(&m, &rec, std::slice::from_ref(&wav)).unwrap();
            assert!(d < 1e-4, "{d}");
        } else {
            let e = parity::prepared_from_recordings(&m, std::slice::from_ref(&wav)).unwrap_err();
            assert!(e.to_string().contains("no labels beside the file"), "{e}");
        }
        let e = parity::prepared_from_recordings(&m, &[speechface_tests::data("arctic_a0009.wav")])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("16000 Hz audio") && e.contains("25000 Hz"),
            "{e}"
        );
    }
}

/// A live model (`corpus prepare --lookahead-ms 60`: the audio window ends 5 audio frames after
/// its video frame, the output window lies after its centre) trains, converts (format version
/// 2), keeps parity, and the streaming animator emits each frame 57.5 ms after its end with the
/// numbers of the batch windows.
#[test]
fn live_windows_train_convert_and_stream_as_the_batch() {
    let _one_at_a_time = fixtures::burn_rng_lock();
    let grid = fixtures::prepared_grid_with("parity-live", Some(60.0));
    let (prep, src) = (&grid.prep, &grid.src);
    let p = Prepared::read(prep).unwrap();
    let w = p.pipeline.windows;
    let f = w.future.expect("a lookahead gives explicit futures");
    // 25 fps at 25 kHz, r = 4: hop 10 ms, overhang 7.5 ms; the paper's 28,11,5 keep their past
    // (16 audio frames up to the frame's end, 5 phones before) and get 5 audio frames, 1 phone
    // and 4 output frames after.
    assert_eq!((w.audio, w.phones, w.output), (21, 7, 5));
    assert_eq!((f.audio, f.phones, f.output), (5, 1, 4));
    let run = train_small(prep, "parity-live-run", TrainArch::Speech, 10);
    let reference = BurnReference::load(&run).unwrap();
    let parts = PipelineParts::from_pipeline(&p.pipeline).unwrap();
    let meta = Meta {
        name: "fixture live".into(),
        provenance: "tests/tests/convert_parity.rs".into(),
    };
    let cal = Calibration::Prepared {
        prepared: &p,
        frames: 2000,
    };
    let int8 = convert::convert(&reference.net, &parts, Quant::Int8, Some(&cal), &meta).unwrap();
    assert_eq!(u16::from_le_bytes([int8.bytes[4], int8.bytes[5]]), 2);
    let m = Model::from_bytes(&int8.bytes).unwrap();
    let d = m.dims();
    assert_eq!((d.audio_future, d.phone_future, d.output_future), (5, 1, 4));
    let req = speechface::animator::Animator::<1024>::requirements(&m);
    assert!(
        (req.lookahead_ms - 57.5).abs() < 0.1,
        "{}",
        req.lookahead_ms
    );
    let samples = parity::samples_of(&p);
    let report = parity::compare("int8", &m, &reference, &p, &samples, true).unwrap();
    assert!(report.passed(), "{report}");
    let wav = src.join("audio_25k/s1/bbaf2n.wav");
    let rec = parity::prepared_from_recordings(&m, std::slice::from_ref(&wav)).unwrap();
    let d = parity::animator_vs_batch(&m, &rec, std::slice::from_ref(&wav)).unwrap();
    assert!(d < 1e-4, "{d}");
}

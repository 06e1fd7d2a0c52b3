//! The colour reference (`speechface::colour`, `convert --colour`): computed from the prepared
//! training speech, stored as format version 3, read back by the runtime, and used by the
//! animator on real speech.

use std::path::Path;

use speechface::animator::Viewport;
use speechface::model::{Arch, Model};
use speechface_host::convert::colour;
use speechface_host::convert::{
    Calibration, ConvertError, FloatNet, Layers, Meta, PipelineParts, Quant, convert,
};
use speechface_host::data::prepare::Part;
use speechface_tests::fixtures::prepared_grid;

fn shipped(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../models")
            .join(name),
    )
    .unwrap()
}

#[test]
fn the_reference_is_the_training_speech_s_mean_spectrum_in_the_front_end_s_units() {
    let g = prepared_grid("colour-reference");
    let p = &g.prepared;
    let bands = usize::from(p.pipeline.mfsc.bands);
    let r = colour::reference(p).unwrap();
    assert_eq!(r.len(), bands);
    assert!(r.iter().all(|x| x.is_finite()));
    // Log energies, not z-scores: near the pipeline's means (speech frames sit above them).
    let mean = &p.pipeline.zscore.mean;
    let above = r.iter().zip(mean).filter(|(r, m)| r > m).count();
    assert!(above > bands / 2, "{r:?} against {mean:?}");

    // Training frames all at the means: the reference is the means.
    let mut flat = p.clone();
    for u in &mut flat.data.utterances {
        u.mfsc.iter_mut().for_each(|z| *z = 0.0);
    }
    let r = colour::reference(&flat).unwrap();
    for (a, b) in r.iter().zip(mean) {
        assert!((a - b).abs() < 1e-4, "{a} {b}");
    }
    // Only the training split counts.
    let mut others = p.clone();
    for u in &mut others.data.utterances {
        if u.part != Part::Train {
            u.mfsc.iter_mut().for_each(|z| *z = 50.0);
        }
    }
    assert_eq!(
        colour::reference(&others).unwrap(),
        colour::reference(p).unwrap()
    );
    // No training speech: refused, naming the option to leave out.
    let mut none = p.clone();
    none.data.utterances.retain(|u| u.part != Part::Train);
    let e = colour::reference(&none).unwrap_err().to_string();
    assert!(e.contains("--colour"), "{e}");
}

#[test]
fn a_model_with_a_reference_is_version_3_and_animates_real_speech_differently_but_finely() {
    let bytes = shipped("tiny-audio.sfm");
    let plain = Model::from_bytes(&bytes).unwrap();
    let bands = plain.dims().bands;
    let reference: Vec<f32> = (0..bands).map(|b| -4.0 - 0.05 * b as f32).collect();
    let coloured = colour::with_reference(&bytes, &reference).unwrap();
    assert_eq!(u16::from_le_bytes([coloured[4], coloured[5]]), 3);
    let m = Model::from_bytes(&coloured).unwrap();
    let stored: Vec<f32> = speechface::model::le_f32s(m.colour_reference().unwrap()).collect();
    assert_eq!(stored, reference);
    assert_eq!(m.blob(), plain.blob());

    let clip = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/realspeech/ps_goforward.wav");
    let audio = speechface_host::io::wav::read(&clip).unwrap();
    let run = |m: &Model<'_>| {
        speechface_host::convert::runtime::animate(m, &audio, &[], Viewport::IDENTITY, 160, |_| {})
            .unwrap()
    };
    let (a, b) = (run(&plain), run(&m));
    assert_eq!(a.len(), b.len());
    assert!(
        b.iter()
            .all(|f| f.landmarks.iter().flatten().all(|x| x.is_finite()))
    );
    let moved = a
        .iter()
        .zip(&b)
        .map(|(x, y)| {
            x.landmarks
                .iter()
                .flatten()
                .zip(y.landmarks.iter().flatten())
                .map(|(p, q)| (p - q).abs())
                .fold(0f32, f32::max)
        })
        .fold(0f32, f32::max);
    assert!(
        moved > 0.01,
        "the reference must change what the network hears"
    );
    // The same again: no state leaks from one clip to the next.
    assert!(run(&m) == b);

    // Wrong length: the runtime's refusal, named.
    let e = colour::with_reference(&bytes, &reference[1..]).unwrap_err();
    assert!(
        matches!(e, ConvertError::Runtime(speechface::Error::ModelInconsistent { what }) if what.contains("colour")),
        "{e}"
    );
}

#[test]
fn a_model_that_reads_no_audio_refuses_a_reference() {
    let w = speechface::model::Windows::centred(28, 11, 5, 4);
    let mfsc = speechface::model::MfscParams::from(speechface::mfsc::MfscConfig::grid(16_000));
    let parts = PipelineParts::placeholder(mfsc, w, 4);
    let net = FloatNet::placeholder(&Layers::TINY, Arch::Text, w, 40, 4, Some(3));
    let cal = vec![(vec![3u8; 11], vec![0.0f32; 28 * 40])];
    let c = convert(
        &net,
        &parts,
        Quant::Int8,
        Some(&Calibration::Windows(&cal)),
        &Meta {
            name: "text".into(),
            provenance: String::new(),
        },
    )
    .unwrap();
    let e = colour::with_reference(&c.bytes, &[0.0; 40]).unwrap_err();
    assert!(e.to_string().contains("reads no audio"), "{e}");
}

#[test]
fn prepared_data_of_another_pipeline_is_refused_for_calibration_and_colour() {
    let g = prepared_grid("colour-other-pipeline");
    let pipe = g.prepared.pipeline.clone();
    speechface_host::convert::check_same_pipeline(&pipe, &g.prepared, &g.prep).unwrap();
    let mut other = pipe.clone();
    other.zscore.mean[0] += 1.0;
    let e = speechface_host::convert::check_same_pipeline(&other, &g.prepared, &g.prep)
        .unwrap_err()
        .to_string();
    assert!(e.contains("z-scores") && e.contains("--calibrate"), "{e}");
    assert!(e.contains(&g.prep.display().to_string()), "{e}");
    let mut other = pipe;
    other.windows.output += 2;
    let e = speechface_host::convert::check_same_pipeline(&other, &g.prepared, &g.prep)
        .unwrap_err()
        .to_string();
    assert!(e.contains("windows"), "{e}");
}

#[test]
fn parity_on_recordings_feeds_the_network_what_the_animator_feeds_it() {
    // The shipped live model carries a colour reference: the batch windows `parity` builds from
    // a WAV must be colour-normalised as the streaming animator's are.
    let bytes = shipped("tiny-audio-live.sfm");
    let m = Model::from_bytes(&bytes).unwrap();
    assert!(m.colour_reference().is_some());
    let clips =
        vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("data/realspeech/ps_cards_005.wav")];
    let prepared = speechface_host::parity::prepared_from_recordings(&m, &clips).unwrap();
    let worst = speechface_host::parity::animator_vs_batch(&m, &prepared, &clips).unwrap();
    assert!(worst < 1e-4, "animator against batch: {worst} px");
}

//! The synthetic corpus: Festival speech with exact phone timings, faces from the articulatory
//! model, written in GRID's and SAVEE's layouts and read back by the importers. Needs Festival
//! and its voices (the test command installs them); without them these tests fail and say so.

use std::collections::BTreeMap;
use std::path::Path;

use speechface::landmarks::{
    INNER_LIP_BOTTOM, INNER_LIP_TOP, MOUTH_CORNER_LEFT, MOUTH_CORNER_RIGHT,
};
use speechface_host::data::augment::{AugmentOptions, Parts};
use speechface_host::data::corpus::import::{Format, ImportOptions, import};
use speechface_host::data::corpus::{Emotion, Manifest};
use speechface_host::data::prepare::{Part, PrepareOptions, prepare};
use speechface_host::data::synth::{Preset, SynthOptions, Text, synth};
use speechface_tests::fixtures::tempdir;

fn opts(preset: Preset, speakers: usize, sentences: usize, seed: u64) -> SynthOptions {
    SynthOptions {
        preset,
        speakers,
        sentences,
        text: Text::Grid,
        rest: speechface_host::data::synth::Rest::Relaxed,
        seed,
        jobs: 2,
        progress: false,
    }
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().display().to_string(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

#[test]
fn grid_preset_imports_and_prepares() {
    let raw = tempdir("synth-grid");
    let r = synth(&raw, &opts(Preset::Grid, 3, 4, 7)).unwrap();
    assert_eq!(r.utterances, 12);
    assert!(
        r.anchor_frames >= 100,
        "anchored on the real carphone track"
    );
    let corpus = tempdir("synth-grid-corpus");
    let m = import(
        &raw,
        Format::Grid,
        &ImportOptions::new(Format::Grid),
        &corpus,
    )
    .unwrap();
    assert_eq!(m.report.utterances, 12);
    assert!(m.report.skipped.is_empty(), "{:?}", m.report.skipped);
    for u in &m.utterances {
        let t = u.transcript.as_deref().unwrap();
        let w: Vec<&str> = t.split(' ').collect();
        assert_eq!(w.len(), 6, "{t}");
        assert!(
            ["bin", "lay", "place", "set"].contains(&w[0])
                && ["again", "now", "please", "soon"].contains(&w[5]),
            "{t}"
        );
        assert_eq!(u.sample_rate, 16_000);
        assert_eq!(u.phones.first().map(|p| p.2.as_str()), Some("sil"));
        assert!(u.frames as f64 >= u.samples as f64 / 16_000.0 * 25.0 - 1.0);
    }
    let prepared = prepare(
        &corpus,
        &tempdir("synth-grid-prep"),
        &PrepareOptions {
            val_speakers: Some(1),
            test_speakers: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    let split = &prepared.pipeline.split;
    assert_eq!(
        (split.train.len(), split.val.len(), split.test.len()),
        (1, 1, 1)
    );
    let k = prepared.pipeline.shape.k();
    assert!((2..=20).contains(&k), "k = {k}");
    assert!(prepared.pipeline.shape.explained() >= 0.98);

    // With augmentation: two copies of each training utterance replace it, the held-out
    // speakers stay as they were, the shape model is the same, the MFSC statistics are not
    // (a noise floor: the training speech has no digital silence any more).
    let augment = AugmentOptions {
        parts: Parts::ALL,
        copies: 2,
        seed: 3,
    };
    let augmented = prepare(
        &corpus,
        &tempdir("synth-grid-prep-aug"),
        &PrepareOptions {
            val_speakers: Some(1),
            test_speakers: Some(1),
            augment: Some(augment),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(augmented.pipeline.augment, Some(augment));
    let ids = |p: &speechface_host::data::prepare::Prepared, part| -> Vec<String> {
        p.data
            .utterances
            .iter()
            .filter(|u| u.part == part)
            .map(|u| u.id.clone())
            .collect()
    };
    let (clean_train, aug_train) = (ids(&prepared, Part::Train), ids(&augmented, Part::Train));
    assert_eq!(aug_train.len(), 2 * clean_train.len());
    assert!(
        clean_train
            .iter()
            .all(|id| aug_train.contains(&format!("{id}+aug0"))
                && aug_train.contains(&format!("{id}+aug1")))
    );
    for part in [Part::Val, Part::Test] {
        let (a, b) = (
            prepared
                .data
                .utterances
                .iter()
                .filter(|u| u.part == part)
                .map(|u| u.frames),
            augmented
                .data
                .utterances
                .iter()
                .filter(|u| u.part == part)
                .map(|u| u.frames),
        );
        assert!(a.eq(b));
    }
    assert_eq!(augmented.pipeline.shape, prepared.pipeline.shape);
    // Digital silence sits at ln(1e-10) = -23.03 in every band: the clean training speech has
    // it (Festival's pauses), the augmented has a noise floor instead.
    let lowest = |p: &speechface_host::data::prepare::Prepared| -> f32 {
        let z = &p.pipeline.zscore;
        let bands = z.mean.len();
        p.data
            .utterances
            .iter()
            .filter(|u| u.part == Part::Train)
            .flat_map(|u| u.mfsc.chunks(bands))
            .flat_map(|row| {
                row.iter()
                    .enumerate()
                    .map(|(b, v)| v * z.std[b] + z.mean[b])
            })
            .fold(f32::MAX, f32::min)
    };
    assert!(lowest(&prepared) < -22.9, "{}", lowest(&prepared));
    assert!(lowest(&augmented) > -21.0, "{}", lowest(&augmented));
}

#[test]
fn varied_text_imports_with_its_own_words_and_many_bilabial_contexts() {
    // Festival (speakers 1-2) and Flite (speaker 9 onwards are Flite voices; 9 speakers would be
    // slow, so two Festival voices here) say varied sentences; the importer reads their words.
    let raw = tempdir("synth-varied");
    let mut o = opts(Preset::Grid, 2, 6, 5);
    o.text = Text::Varied;
    let r = synth(&raw, &o).unwrap();
    assert_eq!((r.utterances, r.text), (12, Text::Varied));
    let report = std::fs::read_to_string(raw.join("synth.json")).unwrap();
    assert!(report.contains("\"text\": \"varied\""), "{report}");
    let corpus = tempdir("synth-varied-corpus");
    let m = import(
        &raw,
        Format::Grid,
        &ImportOptions::new(Format::Grid),
        &corpus,
    )
    .unwrap();
    assert_eq!(m.report.utterances, 12);
    assert!(m.report.skipped.is_empty(), "{:?}", m.report.skipped);
    let mut bilabial_words = std::collections::BTreeSet::new();
    for u in &m.utterances {
        let name = u.id.rsplit('_').next().unwrap();
        assert!(
            name.len() == 5 && name.starts_with('t') && name[1..].parse::<u32>().is_ok(),
            "varied utterances are named t0000…: {}",
            u.id
        );
        let t = u.transcript.as_deref().unwrap();
        let words: Vec<&str> = t.split(' ').collect();
        assert!(words.len() >= 6, "{t}");
        assert!(
            !["bin", "lay", "place", "set"].contains(&words[0]),
            "not GRID's grammar: {t}"
        );
        bilabial_words.extend(
            words
                .iter()
                .filter(|w| w.contains(['p', 'b', 'm']))
                .map(|w| (*w).to_owned()),
        );
        let phones: Vec<&str> = u.phones.iter().map(|p| p.2.as_str()).collect();
        assert_eq!(phones.first(), Some(&"sil"));
    }
    assert!(
        bilabial_words.len() >= 12,
        "12 sentences hold p, b or m in many words: {bilabial_words:?}"
    );
    // Mixed: even utterances GRID's, odd ones varied.
    let raw = tempdir("synth-mixed");
    let mut o = opts(Preset::Grid, 1, 4, 5);
    o.text = Text::Mixed;
    synth(&raw, &o).unwrap();
    let names: Vec<String> = std::fs::read_dir(raw.join("audio/s1"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names.iter().filter(|n| n.starts_with('t')).count(),
        2,
        "{names:?}"
    );
}

#[test]
fn synthesis_is_deterministic_for_a_seed() {
    let a = tempdir("synth-det-a");
    let b = tempdir("synth-det-b");
    let c = tempdir("synth-det-c");
    synth(&a, &opts(Preset::Savee, 2, 3, 11)).unwrap();
    synth(&b, &opts(Preset::Savee, 2, 3, 11)).unwrap();
    synth(&c, &opts(Preset::Savee, 2, 3, 12)).unwrap();
    let (fa, fb, fc) = (files(&a), files(&b), files(&c));
    assert_eq!(fa.len(), 2 * 3 * 3 + 1);
    assert!(fa == fb, "same seed, same bytes");
    assert!(fa != fc, "another seed, another corpus");
}

fn utterance_stats(corpus: &Path, m: &Manifest, i: usize) -> (Vec<f64>, Vec<f64>, Vec<String>) {
    let u = m.load(corpus, i).unwrap();
    let fps = m.fps;
    let mut gaps = Vec::new();
    let mut corners = Vec::new();
    let mut phones = Vec::new();
    for (f, s) in u.landmarks.iter().enumerate() {
        let s = s.unwrap();
        let width = s[MOUTH_CORNER_LEFT][0] - s[MOUTH_CORNER_RIGHT][0];
        gaps.push((s[INNER_LIP_BOTTOM][1] - s[INNER_LIP_TOP][1]) / width);
        // Corner height above the mid-lip line (image y grows downwards).
        let mid = 0.5 * (s[INNER_LIP_BOTTOM][1] + s[INNER_LIP_TOP][1]);
        corners.push((mid - 0.5 * (s[MOUTH_CORNER_LEFT][1] + s[MOUTH_CORNER_RIGHT][1])) / width);
        phones.push(
            speechface_host::io::labels::phone_at(&u.phones, (f as f64 + 0.5) / fps)
                .name()
                .to_owned(),
        );
    }
    (gaps, corners, phones)
}

#[test]
fn lips_close_on_bilabials_and_emotions_show_in_face_and_voice() {
    let raw = tempdir("synth-savee");
    synth(&raw, &opts(Preset::Savee, 2, 14, 3)).unwrap();
    let corpus = tempdir("synth-savee-corpus");
    let m = import(
        &raw,
        Format::Savee,
        &ImportOptions::new(Format::Savee),
        &corpus,
    )
    .unwrap();
    assert_eq!(m.fps, 60.0);
    let mut by_emotion: BTreeMap<Emotion, Vec<usize>> = BTreeMap::new();
    for (i, u) in m.utterances.iter().enumerate() {
        by_emotion.entry(u.emotion).or_default().push(i);
    }
    assert_eq!(by_emotion.len(), 7, "all seven emotions");
    assert!(by_emotion.values().all(|v| v.len() == 4));

    let (mut closed, mut open, mut corner) =
        (Vec::new(), Vec::new(), BTreeMap::<Emotion, Vec<f64>>::new());
    for (i, u) in m.utterances.iter().enumerate() {
        let (g, c, p) = utterance_stats(&corpus, &m, i);
        for ((g, c), p) in g.iter().zip(&c).zip(&p) {
            match p.as_str() {
                "p" | "b" | "m" => closed.push(*g),
                "aa" | "ae" | "ay" | "aw" => open.push(*g),
                _ => {}
            }
            corner.entry(u.emotion).or_default().push(*c);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(!closed.is_empty() && !open.is_empty());
    assert!(
        mean(&closed) < 0.3 * mean(&open),
        "bilabials {} vs open vowels {}",
        mean(&closed),
        mean(&open)
    );
    let (happy, sad, neutral) = (
        mean(&corner[&Emotion::Happiness]),
        mean(&corner[&Emotion::Sadness]),
        mean(&corner[&Emotion::Neutral]),
    );
    assert!(
        happy > neutral && neutral > sad,
        "corners: happy {happy}, neutral {neutral}, sad {sad}"
    );

    // The voice carries the emotion too: sad speech is slower and quieter than angry speech.
    let audio = |e: Emotion| {
        let (mut secs, mut energy, mut n) = (0.0, 0.0, 0usize);
        for &i in &by_emotion[&e] {
            let a =
                speechface_host::io::wav::read(&m.load(&corpus, i).unwrap().audio_path).unwrap();
            secs += a.seconds();
            if let speechface_host::io::wav::Pcm::I16(s) = &a.pcm {
                energy += s.iter().map(|&v| f64::from(v).powi(2)).sum::<f64>();
                n += s.len();
            }
        }
        (secs, (energy / n as f64).sqrt())
    };
    let ((sad_s, sad_rms), (angry_s, angry_rms)) = (audio(Emotion::Sadness), audio(Emotion::Anger));
    assert!(
        sad_s > angry_s && sad_rms < angry_rms,
        "sad {sad_s} s {sad_rms}, angry {angry_s} s {angry_rms}"
    );
}

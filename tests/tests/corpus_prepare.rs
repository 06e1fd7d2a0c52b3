//! `corpus prepare` on imported fixtures: shape model, z-scored features, windows, split.

use speechface::phones::{PHONE_COUNT, Phone};
use speechface_host::data::corpus::import::{Format, ImportOptions, import};
use speechface_host::data::prepare::{Part, PrepareOptions, Prepared, prepare};
use speechface_tests::fixtures::{self, tempdir};

#[test]
fn grid_fixture_prepares_with_a_speaker_split() {
    let grid = fixtures::prepared_grid("prep-grid");
    let (out, p) = (&grid.prep, &grid.prepared);
    assert_eq!(
        *p,
        Prepared::read(out).unwrap(),
        "what is written is what was computed"
    );

    let pl = &p.pipeline;
    assert_eq!(
        (pl.split.train.as_slice(), pl.split.val.as_slice()),
        (&["s1".to_string()][..], &["s2".to_string()][..])
    );
    assert_eq!(
        (pl.mfsc.sample_rate, pl.mfsc.ratio, pl.mfsc.bands),
        (25_000, 4, 40)
    );
    assert_eq!(
        (pl.windows.audio, pl.windows.phones, pl.windows.output),
        (28, 11, 5)
    );
    assert_eq!(pl.phones.len(), PHONE_COUNT);
    assert!(pl.shape.explained() >= 0.98 && pl.shape.k() >= 1 && pl.shape.k() <= 40);
    assert_eq!(p.samples(Part::Train).len(), 60);
    assert_eq!(p.samples(Part::Val).len(), 60);

    // Training MFSC are z-scored with training statistics: mean 0, variance 1 per band.
    let bands = 40;
    let train: Vec<&[f32]> = p
        .data
        .utterances
        .iter()
        .filter(|u| u.part == Part::Train)
        .map(|u| u.mfsc.as_slice())
        .collect();
    let rows: Vec<&[f32]> = train.iter().flat_map(|m| m.chunks(bands)).collect();
    for b in [0, 20, 39] {
        let m: f64 = rows.iter().map(|r| f64::from(r[b])).sum::<f64>() / rows.len() as f64;
        assert!(m.abs() < 0.05, "band {b} mean {m}");
    }
    // Phones per frame come from the TextGrid: frame 6 (0.26 s) is inside `b` (0.2–0.3 s).
    let u = &p.data.utterances[0];
    assert_eq!(u.phones[6] as usize, Phone::parse("b").unwrap().index());
    assert_eq!(u.phones[0] as usize, Phone::SIL.index());
    // Targets reconstruct the shape-space landmarks up to the discarded variance.
    let k = pl.shape.k();
    let mut worst = 0.0f64;
    for v in 0..u.frames {
        let b: Vec<f64> = u.targets[v * k..(v + 1) * k]
            .iter()
            .map(|&x| f64::from(x))
            .collect();
        let x = pl.shape.reconstruct(&b);
        let truth: Vec<f64> = u.shapes[v * 72..(v + 1) * 72]
            .iter()
            .map(|&x| f64::from(x))
            .collect();
        worst = worst.max(speechface_host::data::shape::landmark_mse(&x, &truth));
    }
    assert!(worst < 1.0, "per-landmark reconstruction error {worst} px²");
}

#[test]
fn mixed_sample_rates_are_refused() {
    let src = tempdir("prep-mixed-src");
    fixtures::folder_corpus(&src);
    let spk = src.join("other");
    std::fs::create_dir_all(&spk).unwrap();
    let audio: Vec<i16> = (0..25_000 * 3).map(|n| ((n % 100) * 50) as i16).collect();
    speechface_host::io::wav::write_i16(&spk.join("x.wav"), 25_000, &audio).unwrap();
    std::fs::write(spk.join("x.tsv"), "0.0 3.0 SIL\n").unwrap();
    fixtures::write_dlib_csv(&spk.join("x.landmarks.csv"), 75, &[]);
    let corpus = tempdir("prep-mixed-corpus");
    import(
        &src,
        Format::Folder,
        &ImportOptions::new(Format::Folder),
        &corpus,
    )
    .unwrap();
    let e = prepare(
        &corpus,
        &tempdir("prep-mixed-out"),
        &PrepareOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("16000") && e.contains("25000") && e.contains("sox"),
        "{e}"
    );
}

#[test]
fn one_reader_checks_every_pipeline_json_s_version() {
    let g = speechface_tests::fixtures::prepared_grid("pipeline-reader");
    let file = g.prep.join("pipeline.json");
    // A folder or the file itself, through the converter's reader too.
    let p = speechface_host::data::prepare::Pipeline::read(&g.prep).unwrap();
    assert_eq!(p, g.prepared.pipeline);
    assert_eq!(speechface_host::convert::read_pipeline(&file).unwrap(), p);
    // Another version is refused wherever the file is read, naming it and the fix.
    let text = std::fs::read_to_string(&file).unwrap();
    let old = text.replacen("\"version\": 1", "\"version\": 99", 1);
    assert_ne!(old, text, "the version field is where the test expects it");
    std::fs::write(&file, old).unwrap();
    for e in [
        speechface_host::convert::read_pipeline(&g.prep)
            .unwrap_err()
            .to_string(),
        speechface_host::data::prepare::Prepared::read(&g.prep)
            .unwrap_err()
            .to_string(),
    ] {
        assert!(
            e.contains("pipeline version 99") && e.contains("prepare the corpus again"),
            "{e}"
        );
        assert!(e.contains("pipeline.json"), "{e}");
    }
    // A missing file: the converter says what to pass.
    let e = speechface_host::convert::read_pipeline(&g.prep.join("nothing.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nothing.json") && e.contains("corpus prepare"),
        "{e}"
    );
}

#[test]
fn the_paper_s_split_holds_out_utterances_of_every_speaker() {
    use speechface_host::data::corpus::import::{Format, ImportOptions, import};
    use speechface_host::data::prepare::{Part, PrepareOptions, SplitBy, prepare};
    let root = speechface_tests::fixtures::tempdir("prepare-paper-split");
    let [src, corpus, prep] = ["src", "corpus", "prep"].map(|d| root.join(d));
    speechface_tests::fixtures::grid_corpus(&src);
    import(
        &src,
        Format::Grid,
        &ImportOptions::new(Format::Grid),
        &corpus,
    )
    .unwrap();
    // The fixture has two utterances per speaker: half of each speaker's for test.
    let half = SplitBy::Utterances {
        seed: 4,
        test: 0.5,
        val: 0.0,
    };
    let opts = PrepareOptions {
        split: half,
        ..Default::default()
    };
    let p = prepare(&corpus, &prep, &opts).unwrap();
    assert_eq!(p.pipeline.split.by, half);
    let speakers = |part: Part| {
        p.data
            .utterances
            .iter()
            .filter(|u| u.part == part)
            .map(|u| u.speaker.clone())
            .collect::<std::collections::BTreeSet<_>>()
    };
    let all = speakers(Part::Train);
    assert!(all.len() >= 2, "{all:?}");
    // Every speaker trains and is tested: one utterance each.
    assert_eq!(speakers(Part::Test), all);
    for s in &all {
        let test = p
            .data
            .utterances
            .iter()
            .filter(|u| &u.speaker == s && u.part == Part::Test)
            .count();
        assert_eq!(test, 1, "{s}");
    }
    // Recorded in pipeline.json and read back.
    let again = speechface_host::data::prepare::Prepared::read(&prep).unwrap();
    assert_eq!(again.pipeline.split.by, half);
    // Held-out speakers and a within-speaker split do not mix.
    let both = PrepareOptions {
        split: SplitBy::paper(4),
        test_speakers: Some(1),
        ..Default::default()
    };
    let e = prepare(&corpus, &root.join("prep2"), &both)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--test-speakers"), "{e}");
}

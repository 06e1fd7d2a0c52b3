//! Importers on small fixtures in GRID's, SAVEE's and a plain folder's own layouts.

use speechface::phones::Phone;
use speechface_host::data::corpus::import::{Format, ImportOptions, import};
use speechface_host::data::corpus::{Emotion, Manifest};
use speechface_host::io::landmarks;
use speechface_tests::fixtures::{self, tempdir};

#[test]
fn folder_with_the_real_arctic_clip_and_hts_labels() {
    let src = tempdir("folder-src");
    fixtures::folder_corpus(&src);
    let out = tempdir("folder-out");
    let mut opts = ImportOptions::new(Format::Folder);
    opts.speaker = Some("slt".into());
    let m = import(&src, Format::Folder, &opts, &out).unwrap();
    assert_eq!(m.report.utterances, 1);
    let u = &m.utterances[0];
    assert_eq!(
        (u.id.as_str(), u.speaker.as_str(), u.emotion),
        ("slt_arctic_a0009", "slt", Emotion::Neutral)
    );
    assert_eq!((u.sample_rate, u.samples, u.frames), (16_000, 49_520, 78));
    let names: Vec<&str> = u.phones.iter().map(|p| p.2.as_str()).collect();
    assert_eq!(names.len(), 40);
    assert_eq!(names[..7], ["sil", "hh", "iy", "t", "er", "n", "d"]);
    assert_eq!(
        names.iter().filter(|n| **n == "ah").count(),
        4,
        "HTS `ax` maps to ah"
    );
    assert_eq!(m.report.gaps.missing, 2);
    assert_eq!(m.report.gaps.interpolated, 2);
    assert_eq!(u.pieces, [[0, 78]]);

    // Round trip: what `prepare` will load is what the fixture holds.
    let m2 = Manifest::read(&out).unwrap();
    assert_eq!(m2, m);
    let loaded = m2.load(&out, 0).unwrap();
    assert_eq!(loaded.phones.len(), 40);
    assert_eq!(loaded.phones[0].phone, Phone::SIL);
    let original = landmarks::read_csv(&src.join("arctic_a0009.landmarks.csv")).unwrap();
    for (f, (a, b)) in loaded.landmarks.iter().zip(&original.frames).enumerate() {
        let a = a.unwrap();
        match b {
            Some(b) => assert!(
                a.iter()
                    .zip(b)
                    .all(|(p, q)| (p[0] - q[0]).abs() < 1e-3 && (p[1] - q[1]).abs() < 1e-3),
                "frame {f}"
            ),
            None => {
                // interpolated halfway-ish between frames 39 and 42
                let (p, q) = (original.frames[39].unwrap(), original.frames[42].unwrap());
                let t = (f - 39) as f64 / 3.0;
                assert!((a[30][1] - (p[30][1] + t * (q[30][1] - p[30][1]))).abs() < 1e-3);
            }
        }
    }
    assert!(loaded.audio_path.is_file());
}

#[test]
fn grid_layout_with_textgrids_and_openface_landmarks() {
    let src = tempdir("grid-src");
    fixtures::grid_corpus(&src);
    let out = tempdir("grid-out");
    let m = import(&src, Format::Grid, &ImportOptions::new(Format::Grid), &out).unwrap();
    assert_eq!(m.fps, 25.0);
    assert_eq!(m.report.utterances, 4);
    let ids: Vec<&str> = m.utterances.iter().map(|u| u.id.as_str()).collect();
    assert_eq!(ids, ["s1_bbaf2n", "s1_lgaz8p", "s2_bbaf2n", "s2_lgaz8p"]);
    let u = &m.utterances[0];
    assert_eq!(u.transcript.as_deref(), Some("bin blue at f two now"));
    assert_eq!(
        m.utterances[1].transcript.as_deref(),
        Some("lay green at z eight please")
    );
    let names: Vec<&str> = u.phones.iter().map(|p| p.2.as_str()).collect();
    assert_eq!(
        names,
        ["sil", "b", "ih", "n", "b", "l", "uw", "sp", "ae", "sil"]
    );
    assert_eq!((u.sample_rate, u.frames), (25_000, 30));
    // OpenFace `success = 0` at frame 3 is a one-frame gap, interpolated.
    assert_eq!(m.report.gaps.missing, 4);
    assert_eq!(m.report.gaps.interpolated, 4);
    assert!(m.utterances.iter().all(|u| u.pieces == [[0, 30]]));
    let loaded = m.load(&out, 3).unwrap();
    assert!(loaded.landmarks.iter().all(Option::is_some));
}

#[test]
fn savee_layout_takes_emotion_from_the_name() {
    let src = tempdir("savee-src");
    fixtures::savee_corpus(&src);
    let out = tempdir("savee-out");
    let m = import(
        &src,
        Format::Savee,
        &ImportOptions::new(Format::Savee),
        &out,
    )
    .unwrap();
    assert_eq!(m.fps, 60.0);
    let got: Vec<(&str, Emotion)> = m
        .utterances
        .iter()
        .map(|u| (u.id.as_str(), u.emotion))
        .collect();
    assert_eq!(
        got,
        [
            ("DC_a01", Emotion::Anger),
            ("DC_n01", Emotion::Neutral),
            ("DC_su02", Emotion::Surprise)
        ]
    );
    assert!(
        m.utterances
            .iter()
            .all(|u| u.speaker == "DC" && u.frames == 60 && u.sample_rate == 44_100)
    );
    assert_eq!(m.utterances[0].phones[2].2, "ah");
}

#[test]
fn long_gaps_split_and_bad_pairings_are_refused() {
    let src = tempdir("gaps-src");
    fixtures::folder_corpus(&src);
    // A 20-frame gap (0.8 s) splits the utterance; 4 missing frames at the end are dropped.
    let blank: Vec<usize> = (30..50).chain(74..78).collect();
    fixtures::write_dlib_csv(&src.join("arctic_a0009.landmarks.csv"), 78, &blank);
    let out = tempdir("gaps-out");
    let import_err = || {
        import(
            &src,
            Format::Folder,
            &ImportOptions::new(Format::Folder),
            &out,
        )
        .unwrap_err()
        .to_string()
    };
    let m = import(
        &src,
        Format::Folder,
        &ImportOptions::new(Format::Folder),
        &out,
    )
    .unwrap();
    assert_eq!(m.utterances[0].pieces, [[0, 30], [50, 74]]);
    assert_eq!(
        (
            m.report.gaps.missing,
            m.report.gaps.interpolated,
            m.report.gaps.dropped,
            m.report.gaps.pieces
        ),
        (24, 0, 24, 2)
    );

    // Landmarks for 6 s of video against 3.1 s of audio: the wrong frame rate or pairing.
    fixtures::write_dlib_csv(&src.join("arctic_a0009.landmarks.csv"), 150, &[]);
    let e = import_err();
    assert!(
        e.contains("arctic_a0009.landmarks.csv") && e.contains("--fps"),
        "{e}"
    );

    // An unknown label names the file and the line.
    fixtures::write_dlib_csv(&src.join("arctic_a0009.landmarks.csv"), 78, &[]);
    let lab = std::fs::read_to_string(src.join("arctic_a0009.lab")).unwrap();
    let bad: Vec<String> = lab
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 4 {
                l.replace("-er+", "-qq+")
            } else {
                l.to_owned()
            }
        })
        .collect();
    std::fs::write(src.join("arctic_a0009.lab"), bad.join("\n")).unwrap();
    let e = import_err();
    assert!(
        e.contains("arctic_a0009.lab:5") && e.contains("\"qq\""),
        "{e}"
    );

    // A utterance without landmarks is skipped and reported; none at all is an error.
    std::fs::remove_file(src.join("arctic_a0009.landmarks.csv")).unwrap();
    std::fs::copy(
        speechface_tests::data("arctic_a0009_phone.lab"),
        src.join("arctic_a0009.lab"),
    )
    .unwrap();
    let e = import_err();
    assert!(e.contains("no landmarks found"), "{e}");
}

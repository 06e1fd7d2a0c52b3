//! The `speechface` binary, run as a user runs it.

use std::path::{Path, PathBuf};
use std::process::Command;

use speechface::mfsc::MfscConfig;
use speechface_host::data::features;
use speechface_host::io::wav;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data")
        .join(name)
}

/// `name` in the test's own temporary folder (removed when the test ends, passed or failed).
fn tmp(dir: &tempfile::TempDir, name: &str) -> PathBuf {
    dir.path().join(name)
}

fn speechface(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_speechface"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn features_writes_one_row_per_audio_frame() {
    let dir = tempfile::tempdir().unwrap();
    let input = fixture("arctic_a0009.wav");
    let out = tmp(&dir, "a0009.csv");
    let run = speechface(&[
        "features",
        input.to_str().unwrap(),
        "--fps",
        "25",
        "--ratio",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 310, "ceil(49520 / 160) frames");
    assert!(rows.iter().all(|r| r.len() == 40));
    assert!(
        rows.iter()
            .flatten()
            .all(|v| v.split('.').nth(1).is_some_and(|d| d.len() >= 6)),
        "6 decimals"
    );
    // Exactly the numbers the library computes.
    let audio = wav::read(&input).unwrap();
    let feats = features::compute(&audio, &MfscConfig::grid(16_000)).unwrap();
    for (j, row) in rows.iter().enumerate() {
        for (b, v) in row.iter().enumerate() {
            let v: f32 = v.parse().unwrap();
            assert_eq!(
                v.to_bits(),
                feats.frame(j)[b].to_bits(),
                "frame {j} band {b}: lossless"
            );
        }
    }
}

#[test]
fn features_honours_the_options() {
    let dir = tempfile::tempdir().unwrap();
    let input = fixture("arctic_a0009.wav");
    let out = tmp(&dir, "a0009_savee.csv");
    let run = speechface(&[
        "features",
        input.to_str().unwrap(),
        "--fps",
        "60",
        "--ratio",
        "2",
        "--bands",
        "24",
        "--window-ms",
        "20",
        "--f-lo",
        "100",
        "--f-hi",
        "7000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 49_520usize.div_ceil(133));
    assert!(text.lines().all(|l| l.split(',').count() == 24));
}

#[test]
fn an_unsupported_rate_is_refused_naming_it_and_the_supported_ones() {
    let dir = tempfile::tempdir().unwrap();
    let input = tmp(&dir, "odd_rate.wav");
    wav::write_i16(&input, 12_000, &[0; 4000]).unwrap();
    let run = speechface(&[
        "features",
        input.to_str().unwrap(),
        "--out",
        tmp(&dir, "x.csv").to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("odd_rate.wav") && err.contains("12000"),
        "{err}"
    );
    assert!(
        err.contains("16000")
            && err.contains("22050")
            && err.contains("44100")
            && err.contains("48000"),
        "{err}"
    );
}

#[test]
fn bad_inputs_fail_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let missing = speechface(&[
        "features",
        "/no/such.wav",
        "--out",
        tmp(&dir, "y.csv").to_str().unwrap(),
    ]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/no/such.wav"));

    let empty = tmp(&dir, "empty.wav");
    wav::write_i16(&empty, 16_000, &[]).unwrap();
    let run = speechface(&[
        "features",
        empty.to_str().unwrap(),
        "--out",
        tmp(&dir, "z.csv").to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("no audio samples"));

    // Every window up to the largest FFT is computed; one past it is refused with exit code 1
    // (never the 101 of a panic), naming its length and the limit.
    for (ms, ok) in [
        ("128", true),
        ("129", false),
        ("200", false),
        ("1e9", false),
    ] {
        let run = speechface(&[
            "features",
            fixture("arctic_a0009.wav").to_str().unwrap(),
            "--window-ms",
            ms,
            "--out",
            tmp(&dir, "w.csv").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.success(), ok, "--window-ms {ms}: {err}");
        if !ok {
            assert_eq!(run.status.code(), Some(1), "--window-ms {ms}: {err}");
            assert!(err.contains("2048 points"), "{err}");
        }
    }
    let err = String::from_utf8_lossy(
        &speechface(&[
            "features",
            fixture("arctic_a0009.wav").to_str().unwrap(),
            "--window-ms",
            "200",
            "--out",
            tmp(&dir, "w.csv").to_str().unwrap(),
        ])
        .stderr,
    )
    .into_owned();
    assert!(err.contains("3200 samples"), "{err}");
    // Work per second is bounded: 1 to 240 video frames and at most 1000 audio frames a second.
    for (fps, ratio, ok, says) in [
        ("240", "4", true, ""),
        ("1", "4", true, ""),
        ("4000", "1", false, "1 to 240"),
        ("0.000001", "4", false, "1 to 240"),
        ("240", "5", false, "1000 audio frames"),
        ("25", "4000000000", false, "1000 audio frames"),
    ] {
        let run = speechface(&[
            "features",
            fixture("arctic_a0009.wav").to_str().unwrap(),
            "--fps",
            fps,
            "--ratio",
            ratio,
            "--out",
            tmp(&dir, "f.csv").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(
            run.status.success(),
            ok,
            "--fps {fps} --ratio {ratio}: {err}"
        );
        if !ok {
            assert_eq!(run.status.code(), Some(1), "--fps {fps}: {err}");
            assert!(err.contains(says), "--fps {fps} --ratio {ratio}: {err}");
        }
    }
}

#[test]
fn prepare_takes_its_windows_as_the_help_writes_them() {
    let dir = tempfile::tempdir().unwrap();
    let missing = tmp(&dir, "no-corpus");
    let out = tmp(&dir, "prep");
    let run = |w: &str| {
        speechface(&[
            "corpus",
            "prepare",
            missing.to_str().unwrap(),
            "--windows",
            w,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // `28,11,5` is read: what fails is the missing corpus, named.
    let ok = run("28,11,5");
    let err = String::from_utf8_lossy(&ok.stderr);
    assert_eq!(ok.status.code(), Some(1), "{err}");
    assert!(err.contains("no-corpus"), "{err}");
    let bad = run("28,11");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert!(err.contains("three numbers"), "{err}");
}

//! The video-frame clock is the audio's (`speechface::mfsc::VideoClock`), in every output, at a
//! setting whose hop is rounded: 16 kHz and 60 fps, r = 2, a hop of 133 samples, video frames of
//! 266 samples (16.625 ms, not 16.667: 0.25 %, 150 ms a minute). The runtime's own tests hold the
//! clock's arithmetic to an hour at every accepted setting and stream its animator for minutes;
//! these hold the host's outputs to it: `animate`'s JSON, CSVs, MP4 rate and GIF delays, and
//! `corpus prepare`'s phones and landmark targets.

use std::fmt::Write as _;
use std::path::Path;

use speechface::mfsc::MfscConfig;
use speechface::model::{self, Model};
use speechface::phones::PHONE_NAMES;
use speechface_host::animate::{self, Options};
use speechface_host::data::corpus::import::{Format, ImportOptions, import};
use speechface_host::data::prepare::{PrepareOptions, prepare};
use speechface_host::io::labels;
use speechface_tests::fixtures::{self, tempdir};

const RATE: u32 = 16_000;

/// A speech-like signal: a gliding tone, its harmonic and a slow envelope.
fn signal(seconds: usize) -> Vec<i16> {
    (0..RATE as usize * seconds)
        .map(|n| {
            let t = n as f32 / RATE as f32;
            let env = libm::sinf(core::f32::consts::PI * t * 1.7).abs();
            let f = 140.0 + 30.0 * libm::sinf(t * 0.9);
            let x = 0.5 * libm::sinf(2.0 * core::f32::consts::PI * f * t)
                + 0.2 * libm::sinf(2.0 * core::f32::consts::PI * 3.0 * f * t);
            (env * x * 20_000.0) as i16
        })
        .collect()
}

/// HTK labels (100 ns units): a phone every 0.37 s (no multiple of the frame), cycling through
/// the ARPAbet phones, `sil` at both ends.
fn htk_labels(seconds: usize) -> String {
    let step = 0.37;
    let n = (seconds as f64 / step) as usize;
    let mut text = String::new();
    for i in 0..n {
        let (a, b) = (i as f64 * step, ((i + 1) as f64 * step).min(seconds as f64));
        let phone = if i == 0 || i == n - 1 {
            "sil"
        } else {
            PHONE_NAMES[i % 39]
        };
        writeln!(text, "{} {} {phone}", (a * 1e7) as u64, (b * 1e7) as u64).unwrap();
    }
    text
}

/// The shipped multimodal model's weights at 16 kHz, 60 fps, r = 2 (the same windows: its
/// output means nothing, its timing is what is tested).
fn drifting_model() -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/tiny-multimodal.sfm");
    let bytes = std::fs::read(path).unwrap();
    let m = Model::from_bytes(&bytes).unwrap();
    let mut blob = m.blob().clone();
    let mut mfsc = blob.mfsc;
    (mfsc.fps, mfsc.ratio) = (60.0, 2);
    blob.mfsc = mfsc;
    let mut buf = vec![0u8; bytes.len() + 4096];
    let n = model::encode_with(&blob, m.extras(), &mut buf).unwrap();
    buf.truncate(n);
    buf
}

#[test]
fn animate_s_times_rates_and_phones_keep_the_audio_s_clock() {
    let dir = tempdir("clock-animate");
    let seconds = 120;
    let bytes = drifting_model();
    let model_path = dir.join("drifting.sfm");
    std::fs::write(&model_path, &bytes).unwrap();
    let m = Model::from_bytes(&bytes).unwrap();
    let clock = m.clock();
    assert_eq!((m.geometry().hop, clock.frame_samples), (133, 266));
    let wav = dir.join("two-minutes.wav");
    speechface_host::io::wav::write_i16(&wav, RATE, &signal(seconds)).unwrap();
    let lab = dir.join("two-minutes.lab");
    std::fs::write(&lab, htk_labels(seconds)).unwrap();
    let segments = labels::read_any(&lab).unwrap();
    let opts = Options {
        phones: Some(lab.clone()),
        no_video: true,
        ..Options::default()
    };
    let out = dir.join("out");
    let o = animate::run(&bytes, &model_path, &wav, &opts, &out).unwrap();
    // ⌈⌈1 920 000 / 133⌉ / 2⌉ frames, at 16 000 / 266 = 60.150… a second.
    assert_eq!(o.frames.len(), 7_219);
    assert_eq!(o.fps, 16_000.0 / 266.0);
    assert!(
        o.summary().contains("7219 frames at 60.150 fps"),
        "{}",
        o.summary()
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&o.json).unwrap()).unwrap();
    assert_eq!(json["fps"].as_f64(), Some(16_000.0 / 266.0));
    let frames = json["frames"].as_array().unwrap();
    // Each CSV's second column, `time`, after its header.
    let times = |path: &Path| -> Vec<f64> {
        let text = std::fs::read_to_string(path).unwrap();
        let rows = text.lines().skip(1);
        rows.map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect()
    };
    let (csv, shapes) = (times(&o.csv), times(&o.blendshapes));
    assert_eq!(
        (frames.len(), csv.len(), shapes.len()),
        (7_219, 7_219, 7_219)
    );
    for (k, f) in frames.iter().enumerate() {
        // The k-th frame's time is the centre of the audio it came from: samples
        // [266 k, 266 (k + 1)).
        let audio = (266.0 * k as f64 + 133.0) / f64::from(RATE);
        let time = f["time"].as_f64().unwrap();
        assert_eq!(f["frame"].as_u64(), Some(k as u64));
        assert!(
            (time - audio).abs() < 1e-9,
            "frame {k}: {time} s, audio {audio} s"
        );
        assert!((csv[k] - audio).abs() < 1e-6 && (shapes[k] - audio).abs() < 1e-6);
        // Its phone is the one the labels give at that time.
        let want = labels::phone_at(&segments, time);
        assert_eq!(
            f["phone"].as_str(),
            Some(want.name()),
            "frame {k} at {time} s"
        );
    }
    // After two minutes the nominal (k + ½) / 60 would be 18 frames (0.3 s) ahead.
    let last = frames.len() - 1;
    let time = frames[last]["time"].as_f64().unwrap();
    assert!((time - seconds as f64).abs() < clock.period());
    let nominal = (last as f64 + 0.5) / 60.0;
    assert!(
        ((nominal - time) * 60.0 - 18.0).abs() < 0.1,
        "{nominal} vs {time}"
    );
}

#[test]
fn the_mp4_and_gif_play_at_the_audio_s_rate() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempdir("clock-video");
    let bytes = drifting_model();
    let model_path = dir.join("drifting.sfm");
    std::fs::write(&model_path, &bytes).unwrap();
    let seconds = 6;
    let wav = dir.join("six-seconds.wav");
    speechface_host::io::wav::write_i16(&wav, RATE, &signal(seconds)).unwrap();
    let lab = dir.join("six-seconds.lab");
    std::fs::write(&lab, htk_labels(seconds)).unwrap();
    let fake = dir.join("fake-ffmpeg");
    let log = dir.join("ffmpeg.log");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\nfor a in \"$@\"; do echo \"arg $a\"; done > '{log}'\ncat > /dev/null\n\
             for a in \"$@\"; do last=$a; done\necho mp4 > \"$last\"\n",
            log = log.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let opts = Options {
        phones: Some(lab),
        ffmpeg: Some(fake),
        video_width: 120,
        ..Options::default()
    };
    let o = animate::run(&bytes, &model_path, &wav, &opts, &dir.join("out")).unwrap();
    let log = std::fs::read_to_string(&log).unwrap();
    let args: Vec<&str> = log.lines().filter_map(|l| l.strip_prefix("arg ")).collect();
    let after = |flag: &str| args[args.iter().position(|a| *a == flag).unwrap() + 1];
    // 16 000 / 266 exactly, not a nominal 60 (9 s behind the audio track in an hour).
    assert_eq!(after("-framerate"), "8000/133");
    // The GIF (every second frame) shows frame i at its clock time, to the centisecond.
    let clock = Model::from_bytes(&bytes).unwrap().clock();
    let file = std::fs::File::open(o.gif.unwrap()).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(file).unwrap();
    let (mut shown, mut cs) = (0u64, 0u64);
    let half_cs = 0.005 + 1e-9;
    while let Some(f) = d.read_next_frame().unwrap() {
        assert!(
            (cs as f64 / 100.0 - clock.start(shown)).abs() <= half_cs,
            "frame {shown}"
        );
        cs += u64::from(f.delay);
        shown += 2;
    }
    assert_eq!(shown as usize, o.frames.len().next_multiple_of(2));
    assert!((cs as f64 / 100.0 - clock.start(o.frames.len() as u64)).abs() <= half_cs);
}

/// A SAVEE-layout corpus at 16 kHz: one minute-long utterance, its landmark track 3 600 frames
/// at a nominal 60 fps (dlib rows cycling with period 100), phones every 0.37 s.
fn long_savee(root: &Path, seconds: usize) {
    for d in ["AudioData/DC", "Annotation/DC", "landmarks/DC"] {
        std::fs::create_dir_all(root.join(d)).unwrap();
    }
    speechface_host::io::wav::write_i16(&root.join("AudioData/DC/n01.wav"), RATE, &signal(seconds))
        .unwrap();
    std::fs::write(root.join("Annotation/DC/n01.lab"), htk_labels(seconds)).unwrap();
    let (_, rows) = fixtures::carphone_lines();
    let mut text = (0..36)
        .map(|i| format!("x{i},y{i}"))
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for f in 0..60 * seconds {
        let v: Vec<&str> = rows[f % 100].split(',').skip(1).collect();
        let pts: Vec<String> = speechface::landmarks::FROM_DLIB68
            .iter()
            .map(|&i| format!("{},{}", v[2 * i], v[2 * i + 1]))
            .collect();
        writeln!(text, "{}", pts.join(",")).unwrap();
    }
    std::fs::write(root.join("landmarks/DC/n01.csv"), text).unwrap();
}

#[test]
fn prepare_puts_phones_and_landmarks_on_the_audio_s_clock() {
    let root = tempdir("clock-prepare");
    let seconds = 60;
    let src = root.join("src");
    long_savee(&src, seconds);
    let corpus = root.join("corpus");
    let m = import(
        &src,
        Format::Savee,
        &ImportOptions::new(Format::Savee),
        &corpus,
    )
    .unwrap();
    assert_eq!((m.fps, m.utterances[0].frames), (60.0, 3_600));
    let p = prepare(&corpus, &root.join("prep"), &PrepareOptions::default()).unwrap();
    assert_eq!((p.pipeline.mfsc.ratio, p.pipeline.mfsc.fps), (2, 60.0));
    let clock = MfscConfig::savee(RATE).clock().unwrap();
    let u = &p.data.utterances[0];
    // The landmarks span 60 s: 3 609 frames of 16.625 ms, not the nominal 3 600.
    assert_eq!(u.frames, 3_609);
    assert_eq!(u.pieces, vec![[0, 3_609]]);
    let segments = m.load(&corpus, 0).unwrap().phones;
    for v in 0..u.frames {
        let centre = clock.centre(v as u64);
        // The phone at the frame's centre on the audio's clock…
        let phone = labels::phone_at(&segments, centre);
        assert_eq!(
            u.phones[v] as usize,
            phone.index(),
            "frame {v} at {centre} s"
        );
        // … and the face of the nominal video frame under it (the track's rows repeat every
        // 100 nominal frames, and frames 0..100 of both clocks are the same).
        let nominal = (centre * 60.0).floor() as usize;
        let want = nominal % 100;
        assert_eq!(
            u.shapes[v * 72..(v + 1) * 72],
            u.shapes[want * 72..(want + 1) * 72],
            "frame {v}: nominal frame {nominal}"
        );
    }
    // Before, frame v took nominal frame v's face and the phone at (v + ½) / 60: 9 frames
    // (150 ms) late after the minute, another face and often another phone.
    let last = u.frames - 1;
    assert_eq!((clock.centre(last as u64) * 60.0).floor() as usize, 3_599);
    let late_phones = (0..u.frames)
        .filter(|&v| {
            let nominal = labels::phone_at(&segments, (v as f64 + 0.5) / 60.0);
            nominal.index() != u.phones[v] as usize
        })
        .count();
    let late_faces = (0..u.frames)
        .filter(|&v| {
            let w = v % 100;
            u.shapes[v * 72..(v + 1) * 72] != u.shapes[w * 72..(w + 1) * 72]
        })
        .count();
    assert!(late_phones > 100, "{late_phones} frames");
    assert!(late_faces > 1_000, "{late_faces} frames");
}

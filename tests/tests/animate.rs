//! `speechface animate` and `speechface demo` on the bundled clip (CMU ARCTIC a0009 with its real
//! phone labels) and the shipped models in `models/`.

use std::path::{Path, PathBuf};

use speechface::landmarks::{INNER_LIP_BOTTOM, INNER_LIP_TOP, LIPS, NOSE};
use speechface::model::{Arch, Model, Precision};
use speechface_host::Error;
use speechface_host::animate::visemes::{self, Source};
use speechface_host::animate::{self, Options, Outputs};
use speechface_host::animate::{demo, render};
use speechface_host::io::labels::{self, PhoneSegment};
use speechface_tests::data;
use speechface_tests::fixtures::tempdir;

fn model_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("models")
        .join(name)
}

fn run(model: &str, wav: &Path, opts: &Options, out: &Path) -> Result<Outputs, Error> {
    let p = model_path(model);
    let bytes = std::fs::read(&p).unwrap();
    animate::run(&bytes, &p, wav, opts, out)
}

fn segments() -> Vec<PhoneSegment> {
    labels::read_any(&data("arctic_a0009_phone.lab")).unwrap()
}

/// The inner-lip gap per frame, from `landmarks.csv`.
fn gaps_from_csv(path: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (top, bottom) = (
        col(&format!("y{INNER_LIP_TOP}")),
        col(&format!("y{INNER_LIP_BOTTOM}")),
    );
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[1], v[bottom] - v[top])
        })
        .collect()
}

/// For the bilabial at `[start, end)`: its smallest inner-lip gap, and the largest gap in the
/// open vowels within 250 ms of it.
fn closure(gaps: &[(f64, f64)], segs: &[PhoneSegment], start: f64, end: f64) -> (f64, f64) {
    let during = gaps
        .iter()
        .filter(|(t, _)| *t >= start - 0.02 && *t < end + 0.02)
        .map(|g| g.1)
        .fold(f64::INFINITY, f64::min);
    let open = ["aa", "ae", "ah", "ay", "aw", "ey", "eh", "iy", "ih", "ax"];
    let vowels = segs
        .iter()
        .filter(|s| {
            let name = s.phone.name();
            open.contains(&name) && s.end > start - 0.25 && s.start < end + 0.25
        })
        .flat_map(|s| {
            gaps.iter()
                .filter(move |(t, _)| *t >= s.start && *t < s.end)
        })
        .map(|g| g.1)
        .fold(0.0, f64::max);
    (during, vowels)
}

fn assert_lips_close(gaps: &[(f64, f64)], what: &str) {
    let segs = segments();
    // "sharply": sh aa r p l iy; "table": t ey b ax l.
    let bilabials: Vec<&PhoneSegment> = segs.iter().filter(|s| s.phone.is_bilabial()).collect();
    let p = bilabials
        .iter()
        .find(|s| s.phone.name() == "p" && (0.7..1.0).contains(&s.start))
        .expect("the p of sharply");
    let b = bilabials
        .iter()
        .find(|s| s.phone.name() == "b" && s.start > 2.5)
        .expect("the b of table");
    for (word, s) in [("sharply", p), ("table", b)] {
        let (during, open) = closure(gaps, &segs, s.start, s.end);
        assert!(
            open > 8.0,
            "{what}: the vowels around {word} open only {open:.2} px"
        );
        assert!(
            during < 0.3 * open,
            "{what}: lips do not close in {word}: gap {during:.2} px vs {open:.2} px in the vowels"
        );
    }
}

#[test]
fn demo_animates_the_bundled_clip() {
    let out = tempdir("demo");
    let o = demo::run(&out, false).unwrap();
    let audio = speechface_host::io::wav::read(&out.join("input").join(demo::CLIP_NAME)).unwrap();
    let model = Model::from_bytes(demo::MODEL).unwrap();
    let cfg = model.mfsc_config();
    // One frame per started video frame of audio: r MFSC hops each.
    let hop = (cfg.sample_rate as f32 / (cfg.fps * cfg.ratio as f32)).round() as usize;
    let expected = audio.len().div_ceil(hop).div_ceil(cfg.ratio as usize);
    assert_eq!(o.frames.len(), expected);
    assert!((o.frames.len() as f64 - audio.seconds() * o.fps).abs() < 1.0);
    for (i, f) in o.frames.iter().enumerate() {
        assert_eq!(f.index, i as u64);
        assert!((f.time - (i as f64 + 0.5) / o.fps).abs() < 1e-9);
        // The 150 px frame is the mean shape's bounding box, so the jaw of a wide-open mouth
        // can reach a little past it; nose and lips stay well inside.
        for (j, p) in f.landmarks.iter().enumerate() {
            for v in p {
                assert!(
                    v.is_finite() && (-3.0..=153.0).contains(v),
                    "frame {i} point {j}: {p:?}"
                );
                if NOSE.contains(&j) || LIPS.contains(&j) {
                    assert!((10.0..=140.0).contains(v), "frame {i} point {j}: {p:?}");
                }
            }
        }
    }

    // landmarks.csv: header, one row per frame, times at frame centres.
    let csv = std::fs::read_to_string(&o.csv).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("frame,time,x0,y0,x1,y1,"));
    assert!(header.ends_with(",x35,y35"));
    assert_eq!(header.split(',').count(), 2 + 72);
    assert_eq!(lines.count(), expected);
    let gaps = gaps_from_csv(&o.csv);
    assert_eq!(gaps[3].0, 3.5 / 25.0);

    // landmarks.json: the same frames.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&o.json).unwrap()).unwrap();
    assert_eq!(json["precision"], "int8");
    assert_eq!(json["frames"].as_array().unwrap().len(), expected);
    let f10 = &json["frames"][10];
    assert_eq!(f10["landmarks"].as_array().unwrap().len(), 36);
    assert_eq!(
        f10["pca"].as_array().unwrap().len(),
        model.dims().components
    );
    assert_eq!(
        f10["phone"].as_str().unwrap(),
        labels::phone_at(&segments(), 10.5 / 25.0).name()
    );

    // The GIF decodes, one picture per frame at 25 fps, 4 cs each.
    let gif = o.gif.as_ref().unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(std::fs::File::open(gif).unwrap()).unwrap();
    let (w, h) = (dec.width(), dec.height());
    assert_eq!((w, h), (320, 356));
    let mut pictures = 0;
    let mut centiseconds = 0u32;
    while let Some(frame) = dec.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (w, h));
        centiseconds += u32::from(frame.delay);
        pictures += 1;
    }
    assert_eq!(pictures, render::gif_frames(expected, 25.0));
    assert_eq!(pictures, expected);
    assert_eq!(centiseconds, 4 * expected as u32);

    // The plot is a PNG; visemes have 15 weights summing to 1, PP in the p of "sharply".
    assert_eq!(&std::fs::read(&o.plot).unwrap()[..4], b"\x89PNG");
    let v = std::fs::read_to_string(o.visemes.as_ref().unwrap()).unwrap();
    let rows: Vec<Vec<&str>> = v.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), expected);
    for r in &rows {
        assert_eq!(r.len(), 3 + visemes::VISEME_COUNT);
        let sum: f64 = r[3..].iter().map(|x| x.parse::<f64>().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-3);
    }
    let at = |t: f64| &rows[(t * 25.0) as usize];
    assert_eq!(at(0.86)[2], "PP");
    assert_eq!(at(0.05)[2], "sil");

    assert_lips_close(&gaps, "demo (int8)");
}

#[test]
fn lips_close_in_the_float_path_too_and_it_stays_near_int8() {
    let out = tempdir("animate-f32");
    let opts = Options {
        phones: Some(data("arctic_a0009_phone.lab")),
        no_video: true,
        ..Options::default()
    };
    let int8 = run(
        "tiny-multimodal.sfm",
        &data("arctic_a0009.wav"),
        &opts,
        &out,
    )
    .unwrap();
    let f = Options {
        f32: true,
        ..opts.clone()
    };
    let float = run("tiny-multimodal.sfm", &data("arctic_a0009.wav"), &f, &out).unwrap();
    assert_eq!(float.precision, "f32");
    assert_eq!(float.frames.len(), int8.frames.len());
    let mut worst = 0f32;
    for (a, b) in int8.frames.iter().zip(&float.frames) {
        for (p, q) in a.landmarks.iter().zip(&b.landmarks) {
            worst = worst.max((p[0] - q[0]).abs()).max((p[1] - q[1]).abs());
        }
    }
    assert!(worst > 0.0, "the float path is a different computation");
    assert!(worst < 1.0, "int8 vs f32 path: {worst} px");
    assert_lips_close(&gaps_from_csv(&float.csv), "f32 path");
}

#[test]
fn phones_as_a_tsv_give_the_same_animation_as_the_lab_file() {
    // The README's recipe for your own clip: `start end PHONE` in seconds, one per line.
    let out = tempdir("animate-tsv");
    let tsv = out.join("a0009.tsv");
    let text: String = segments()
        .iter()
        .map(|s| {
            format!(
                "{:.4}\t{:.4}\t{}\n",
                s.start,
                s.end,
                s.phone.name().to_uppercase()
            )
        })
        .collect();
    std::fs::write(&tsv, text).unwrap();
    let mut opts = Options {
        phones: Some(data("arctic_a0009_phone.lab")),
        no_video: true,
        ..Options::default()
    };
    let lab = run(
        "tiny-multimodal.sfm",
        &data("arctic_a0009.wav"),
        &opts,
        &out,
    )
    .unwrap();
    opts.phones = Some(tsv);
    let from_tsv = run(
        "tiny-multimodal.sfm",
        &data("arctic_a0009.wav"),
        &opts,
        &out,
    )
    .unwrap();
    assert_eq!(lab.frames, from_tsv.frames);
}

#[test]
fn a_model_that_needs_phones_says_so_and_names_the_audio_only_model() {
    let out = tempdir("animate-nophones");
    let e = run(
        "tiny-multimodal.sfm",
        &data("arctic_a0009.wav"),
        &Options::default(),
        &out,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::NeedsPhones { .. }), "{msg}");
    assert!(
        msg.contains("--phones") && msg.contains(animate::AUDIO_ONLY_MODEL),
        "{msg}"
    );
    assert!(model_path("tiny-audio.sfm").is_file());
    assert!(animate::AUDIO_ONLY_MODEL.ends_with("tiny-audio.sfm"));
}

#[test]
fn the_audio_only_model_animates_without_phones() {
    let out = tempdir("animate-audio");
    let opts = Options {
        visemes: Some(Source::Landmarks),
        frame: (640.0, 480.0),
        ..Options::default()
    };
    let o = run("tiny-audio.sfm", &data("arctic_a0009.wav"), &opts, &out).unwrap();
    assert!(o.frames.iter().all(|f| f.phone.is_silence()));
    // In a 640 × 480 frame: the 150 px frame scaled to 480 and centred.
    let xs = o
        .frames
        .iter()
        .flat_map(|f| f.landmarks.iter().map(|p| p[0]));
    let (lo, hi) = xs.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)));
    assert!(lo > 70.0 && hi < 570.0 && hi - lo > 400.0, "{lo} … {hi}");
    // Its lips still close for the p of "sharply" (from the audio alone), and the landmark
    // visemes see it.
    let gaps: Vec<(f64, f64)> = o
        .frames
        .iter()
        .map(|f| (f.time, animate::inner_gap(&f.landmarks) * 150.0 / 480.0))
        .collect();
    let segs = segments();
    let p = segs.iter().find(|s| s.phone.name() == "p").expect("a p");
    let (during, open) = closure(&gaps, &segs, p.start, p.end);
    assert!(
        during < 0.5 * open,
        "audio-only: gap {during:.2} vs {open:.2}"
    );
    let v = std::fs::read_to_string(o.visemes.as_ref().unwrap()).unwrap();
    let rows: Vec<Vec<String>> = v
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r[2].as_str()).collect();
    // Closed lips (PP, FF or rest) and open ones (aa, E, ih) both appear.
    assert!(
        ["PP", "FF", "sil"].iter().any(|v| names.contains(v)),
        "{names:?}"
    );
    assert!(
        ["aa", "E", "ih"].iter().any(|v| names.contains(v)),
        "{names:?}"
    );
    // The GIF keeps the aspect of the frame.
    let dec = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(o.gif.as_ref().unwrap()).unwrap())
        .unwrap();
    assert_eq!((dec.width(), dec.height()), (320, 240 + 36));
}

#[test]
fn stream_visemes_are_the_runtimes_frame_by_frame_reading_in_every_output() {
    // `--visemes stream`: visemes.csv, landmarks.json's `visemes` and a LipVisemes fed the
    // landmarks agree; a 640 × 480 frame changes nothing (the reading is in the model's frame).
    use speechface::blendshapes::BlendshapeConfig;
    use speechface::visemes::{LipVisemes, NAMES};
    let mut csv_names = Vec::new();
    for (i, frame) in [(150.0, 150.0), (640.0, 480.0)].into_iter().enumerate() {
        let out = tempdir(&format!("animate-stream-{i}"));
        let opts = Options {
            visemes: Some(Source::Stream),
            frame,
            no_video: true,
            ..Options::default()
        };
        let o = run(
            "tiny-audio-live.sfm",
            &data("arctic_a0009.wav"),
            &opts,
            &out,
        )
        .unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&o.json).unwrap()).unwrap();
        let frames = json["frames"].as_array().unwrap();
        assert_eq!(frames.len(), o.frames.len());
        let scale = if i == 0 { 1.0 } else { 480.0 / 150.0 };
        let mut lips = LipVisemes::new(BlendshapeConfig::DEFAULT, 25.0);
        for (f, j) in o.frames.iter().zip(frames) {
            let want = lips.push(&f.landmarks, scale);
            let got: Vec<f32> = NAMES
                .iter()
                .map(|n| j["visemes"][n].as_f64().unwrap() as f32)
                .collect();
            assert_eq!(got, want, "frame {}", f.index);
            assert_eq!(j["viseme"], NAMES[speechface::visemes::strongest(&want)]);
        }
        let v = std::fs::read_to_string(o.visemes.as_ref().unwrap()).unwrap();
        let names: Vec<String> = v
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(2).unwrap().to_owned())
            .collect();
        let json_names: Vec<&str> = frames
            .iter()
            .map(|j| j["viseme"].as_str().unwrap())
            .collect();
        assert_eq!(names, json_names);
        csv_names.push(names);
    }
    assert_eq!(
        csv_names[0], csv_names[1],
        "the frame does not change the visemes"
    );
    // The clip starts at rest, and its lips both close and open.
    let names = &csv_names[0];
    assert_eq!(names[0], "sil");
    assert!(names.iter().any(|n| n == "PP"), "{names:?}");
    assert!(
        names
            .iter()
            .any(|n| ["aa", "E", "oh"].contains(&n.as_str())),
        "{names:?}"
    );
}

#[test]
fn bad_inputs_get_clear_errors() {
    let out = tempdir("animate-bad");
    let lab = Options {
        phones: Some(data("arctic_a0009_phone.lab")),
        no_video: true,
        ..Options::default()
    };
    // 44.1 kHz audio for a 16 kHz model.
    let e = run(
        "tiny-multimodal.sfm",
        &data("arctic_a0007_44k1.wav"),
        &lab,
        &out,
    )
    .unwrap_err();
    assert!(matches!(e, Error::ModelRate { .. }), "{e}");
    assert!(e.to_string().contains("sox"), "{e}");
    // A truncated WAV.
    let wav = std::fs::read(data("arctic_a0009.wav")).unwrap();
    let cut = out.join("cut.wav");
    std::fs::write(&cut, &wav[..30]).unwrap();
    let e = run("tiny-multimodal.sfm", &cut, &lab, &out).unwrap_err();
    assert!(e.to_string().contains("cut.wav"), "{e}");
    // An unknown phone.
    let tsv = out.join("bad.tsv");
    std::fs::write(&tsv, "0.0\t0.5\tSIL\n0.5\t0.9\tQX\n").unwrap();
    let bad = Options {
        phones: Some(tsv),
        ..lab.clone()
    };
    let e = run("tiny-multimodal.sfm", &data("arctic_a0009.wav"), &bad, &out).unwrap_err();
    assert!(
        e.to_string().contains("bad.tsv") && e.to_string().contains("QX"),
        "{e}"
    );
    // A corrupt model.
    let mut bytes = std::fs::read(model_path("tiny-multimodal.sfm")).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 0x55;
    let e = animate::run(
        &bytes,
        Path::new("broken.sfm"),
        &data("arctic_a0009.wav"),
        &lab,
        &out,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("broken.sfm") && e.to_string().contains("checksum"),
        "{e}"
    );
    // Visemes from phones without phones.
    let v = Options {
        visemes: Some(Source::Phones),
        no_video: true,
        ..Options::default()
    };
    let e = run("tiny-audio.sfm", &data("arctic_a0009.wav"), &v, &out).unwrap_err();
    assert!(e.to_string().contains("--visemes landmarks"), "{e}");
}

/// A stand-in for ffmpeg: records its arguments and how many bytes came on its input, and
/// writes the output file it was asked for.
#[cfg(unix)]
#[test]
fn the_mp4_goes_through_ffmpeg_with_the_audio() {
    use std::os::unix::fs::PermissionsExt;
    let out = tempdir("animate-mp4");
    let fake = out.join("fake-ffmpeg");
    let log = out.join("ffmpeg.log");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\nfor a in \"$@\"; do echo \"arg $a\"; done > '{log}'\n\
             echo \"bytes $(wc -c | tr -d ' ')\" >> '{log}'\n\
             for a in \"$@\"; do last=$a; done\necho mp4 > \"$last\"\n",
            log = log.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let opts = Options {
        phones: Some(data("arctic_a0009_phone.lab")),
        ffmpeg: Some(fake),
        ..Options::default()
    };
    let wav = data("arctic_a0009.wav");
    let o = run("tiny-multimodal.sfm", &wav, &opts, &out).unwrap();
    let mp4 = o.mp4.as_ref().expect("an mp4");
    assert_eq!(std::fs::read_to_string(mp4).unwrap(), "mp4\n");
    let log = std::fs::read_to_string(&log).unwrap();
    let args: Vec<&str> = log.lines().filter_map(|l| l.strip_prefix("arg ")).collect();
    let after = |flag: &str| args[args.iter().position(|a| *a == flag).unwrap() + 1];
    assert_eq!(after("-video_size"), "320x356");
    assert_eq!(after("-framerate"), "25");
    assert_eq!(after("-f"), "rawvideo");
    assert!(args.contains(&wav.to_str().unwrap()));
    let bytes: usize = log
        .lines()
        .find_map(|l| l.strip_prefix("bytes "))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(bytes, o.frames.len() * 320 * 356 * 3);
    // Streamed (as the CLI runs), the pictures go to ffmpeg as frames come: the same bytes.
    let streamed = run(
        "tiny-multimodal.sfm",
        &wav,
        &Options {
            keep_frames: false,
            ..opts.clone()
        },
        &out.join("streamed"),
    )
    .unwrap();
    assert!(streamed.frames.is_empty() && streamed.mp4.is_some());
    let log2 = std::fs::read_to_string(out.join("ffmpeg.log")).unwrap();
    assert!(
        log2.lines().any(|l| l == format!("bytes {bytes}")),
        "{log2}"
    );

    // A failing ffmpeg is reported with what it said, streamed or not.
    let failing = out.join("failing-ffmpeg");
    std::fs::write(
        &failing,
        "#!/bin/sh\ncat > /dev/null\necho 'no encoder' >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&failing, std::fs::Permissions::from_mode(0o755)).unwrap();
    let e = run(
        "tiny-multimodal.sfm",
        &wav,
        &Options {
            ffmpeg: Some(failing.clone()),
            ..opts.clone()
        },
        &out,
    )
    .unwrap_err();
    assert!(e.to_string().contains("no encoder"), "{e}");
    let e = run(
        "tiny-multimodal.sfm",
        &wav,
        &Options {
            ffmpeg: Some(failing),
            keep_frames: false,
            ..opts
        },
        &out.join("streamed-failing"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no encoder"), "{e}");
}

#[test]
fn the_shipped_models_match_their_cards() {
    // The centred audio model is f32: at int8 it passes parity's 0.5 px bound on some frames;
    // the live one, trained with int8-aware noise, is int8.
    for (name, arch, precision) in [
        ("tiny-multimodal", Arch::Multimodal, Precision::Int8),
        ("tiny-audio", Arch::Speech, Precision::F32),
        ("tiny-audio-live", Arch::Speech, Precision::Int8),
    ] {
        let bytes = std::fs::read(model_path(&format!("{name}.sfm"))).unwrap();
        let m = Model::from_bytes(&bytes).unwrap();
        assert_eq!(m.arch(), arch);
        assert_eq!(m.precision(), precision);
        assert_eq!(m.blob().preset, "tiny");
        assert_eq!(
            m.mfsc_config().sample_rate,
            16_000,
            "the bundled clip's rate"
        );
        assert_eq!(m.geometry().fft_len, 512, "the firmware's Animator<512>");
        let card = std::fs::read_to_string(model_path(&format!("{name}.md"))).unwrap();
        let size = format!(
            "| size | {} bytes (CRC-32 of the file `{:08x}`) |",
            bytes.len(),
            speechface::crc32(&bytes)
        );
        assert!(
            card.contains(&size),
            "{name}.md does not describe {name}.sfm: regenerate it with models/regenerate.sh"
        );
        assert!(card.contains(m.name()));
        // Shipped artefacts carry no path of the machine that made them.
        let provenance = m.blob().provenance;
        assert!(
            !provenance.split_whitespace().any(|w| w.starts_with('/')),
            "{name}.sfm's provenance holds an absolute path: {provenance}"
        );
        assert!(card.contains("synthetic"));
        assert!(card.contains("all bounds met"));
        let req = speechface_host::convert::runtime::requirements(&m).unwrap();
        assert!(card.contains(&format!("{:.1} ms", req.lookahead_ms)));
        let ram = format!(
            "| RAM | {} bytes of animator workspace + {} bytes of animator state",
            req.workspace_bytes(),
            req.state_bytes
        );
        assert!(card.contains(&ram), "{name}.md's RAM is not {ram}");
        assert_eq!(
            card.contains("| colour |"),
            m.colour_reference().is_some(),
            "{name}.md says whether it carries a colour reference"
        );
    }
}

#[test]
fn an_empty_recording_is_refused_as_features_refuses_it() {
    let out = tempdir("animate-empty");
    let wav = out.join("empty.wav");
    speechface_host::io::wav::write_i16(&wav, 16_000, &[]).unwrap();
    let e = run("tiny-audio.sfm", &wav, &Options::default(), &out.join("o")).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("empty.wav") && text.contains("no audio samples"),
        "{text}"
    );
}

#[test]
fn labels_past_the_audio_are_named_and_clipped_float_samples_noted() {
    let out = tempdir("animate-mismatch");
    // The labels of a0009 (3.1 s) against its first second only.
    let audio = speechface_host::io::wav::read(&data("arctic_a0009.wav")).unwrap();
    let speechface_host::io::wav::Pcm::I16(pcm) = &audio.pcm else {
        panic!("16-bit")
    };
    let short = out.join("short.wav");
    speechface_host::io::wav::write_i16(&short, 16_000, &pcm[..16_000]).unwrap();
    let opts = Options {
        phones: Some(data("arctic_a0009_phone.lab")),
        no_video: true,
        ..Options::default()
    };
    let e = run("tiny-multimodal.sfm", &short, &opts, &out.join("a")).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("arctic_a0009_phone.lab") && text.contains("after the audio ends"),
        "{text}"
    );
    // A float recording that goes past full scale runs, and says so.
    let loud = out.join("loud.wav");
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 16_000,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let mut w = hound::WavWriter::create(&loud, spec).unwrap();
    for (i, &v) in pcm.iter().enumerate() {
        let x = f32::from(v) / 32768.0 * if i % 1000 == 0 { 40.0 } else { 1.0 };
        w.write_sample(x).unwrap();
    }
    w.finalize().unwrap();
    let o = run(
        "tiny-audio.sfm",
        &loud,
        &Options {
            no_video: true,
            ..Options::default()
        },
        &out.join("b"),
    )
    .unwrap();
    assert!(
        o.notes
            .iter()
            .any(|n| n.contains("outside [-1, 1]") && n.contains("clipped")),
        "{:?}",
        o.notes
    );
}

#[test]
fn streamed_runs_write_the_same_files_and_keep_no_frames() {
    // What the CLI does (`keep_frames: false`): the WAV is read a chunk at a time and the CSV
    // and JSON are written as frames come; the files are byte for byte those of a kept run.
    let wav = data("arctic_a0009.wav");
    let dir = tempdir("animate-streamed");
    // Without video (only the plot's track is kept); with the GIF drawn as frames come; and
    // with landmark visemes, known only at the end (each frame's landmarks are kept).
    let cases = [
        (true, Source::Phones, "visemes.csv"),
        (false, Source::Phones, "animation.gif"),
        (false, Source::Landmarks, "animation.gif"),
    ];
    let mut kept_frames = 0;
    for (i, (no_video, visemes, extra)) in cases.into_iter().enumerate() {
        let base = Options {
            no_video,
            phones: Some(data("arctic_a0009_phone.lab")),
            visemes: Some(visemes),
            ..Options::default()
        };
        let (kept_dir, streamed_dir) = (dir.join(format!("kept{i}")), dir.join(format!("s{i}")));
        let kept = run("tiny-multimodal.sfm", &wav, &base, &kept_dir).unwrap();
        let streamed_opts = Options {
            keep_frames: false,
            ..base.clone()
        };
        let streamed = run("tiny-multimodal.sfm", &wav, &streamed_opts, &streamed_dir).unwrap();
        assert!(streamed.frames.is_empty());
        assert_eq!(streamed.frame_count, kept.frames.len());
        assert_eq!(kept.frame_count, kept.frames.len());
        for file in ["landmarks.csv", "landmarks.json", "visemes.csv", extra] {
            let a = std::fs::read(kept_dir.join(file)).unwrap();
            let b = std::fs::read(streamed_dir.join(file)).unwrap();
            assert!(a == b, "{file} differs (case {i})");
        }
        assert!(
            !streamed_dir.join(".landmarks.f32").exists(),
            "the replay file is removed"
        );
        kept_frames = kept.frames.len();
    }
    let streamed_dir = dir.join("s0");
    // The JSON is still one document with every frame.
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(streamed_dir.join("landmarks.json")).unwrap())
            .unwrap();
    assert_eq!(doc["frames"].as_array().unwrap().len(), kept_frames);
    assert_eq!(doc["format"], "speechface-animation");
    // A refused input leaves no files behind.
    let empty = dir.join("empty.wav");
    speechface_host::io::wav::write_i16(&empty, 16_000, &[]).unwrap();
    let nothing = dir.join("nothing");
    let streamed_opts = Options {
        keep_frames: false,
        ..Options::default()
    };
    assert!(run("tiny-audio.sfm", &empty, &streamed_opts, &nothing).is_err());
    assert!(!nothing.join("landmarks.csv").exists());
}

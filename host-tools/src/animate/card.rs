//! Model cards (`speechface card`): a shipped model's `NAME.md`, written from the model file
//! itself and the reports of the commands that made it (training run, evaluation, parity), so
//! the figures in the card are the ones measured on that very file.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;
use speechface::model::Model;

use crate::Error;

/// What a card is made from.
pub struct Sources<'a> {
    /// The model file's name in `models/`.
    pub file_name: &'a str,
    /// The model file.
    pub bytes: &'a [u8],
    /// The training run's `run.json`.
    pub run: &'a Value,
    /// The run's `pipeline.json`.
    pub pipeline: &'a Value,
    /// `speechface eval` / `study` report (`report.json`).
    pub eval: &'a Value,
    /// `speechface parity --report` output.
    pub parity: &'a Value,
    /// `speechface convert --report` output, if kept.
    pub convert: Option<&'a Value>,
    /// The command that regenerates the model.
    pub command: &'a str,
}

/// Reads a JSON file, naming it in errors.
pub fn read_json(path: &Path) -> Result<Value, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Output {
        path: path.to_owned(),
        message: format!("not a JSON report ({e})"),
    })
}

fn num(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(*k))?.as_f64()
}

fn text<'v>(v: &'v Value, path: &[&str]) -> &'v str {
    path.iter()
        .try_fold(v, |v, k| v.get(*k))
        .and_then(Value::as_str)
        .unwrap_or("?")
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "?".into(), |x| format!("{x:.digits$}"))
}

/// The card's Markdown.
pub fn write(s: &Sources<'_>) -> Result<String, speechface::Error> {
    let m = Model::from_bytes(s.bytes)?;
    let req = crate::convert::runtime::requirements(&m)?;
    let d = m.dims();
    let b = m.blob();
    let cfg = m.mfsc_config();
    let arch = m.arch().name();
    let row = s
        .eval
        .get("rows")
        .and_then(Value::as_array)
        .and_then(|rows| {
            rows.iter()
                .find(|r| r.get("arch").and_then(Value::as_str) == Some(arch))
        })
        .cloned()
        .unwrap_or(Value::Null);
    let f = |k: &[&str]| num(&row, &[&["figures"][..], k].concat());
    let path_row = |name: &str| {
        s.parity
            .get("paths")
            .and_then(Value::as_array)
            .and_then(|p| {
                p.iter()
                    .find(|r| r.get("path").and_then(Value::as_str) == Some(name))
            })
            .cloned()
            .unwrap_or(Value::Null)
    };
    let (pf, pi) = (path_row("runtime f32"), path_row("runtime int8"));
    let o = &s.run["options"];
    let split = &s.pipeline["split"];
    let speakers = |k: &str| {
        split[k]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(Value::as_str)
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    };
    let passed = s
        .parity
        .get("checks")
        .and_then(Value::as_array)
        .is_some_and(|c| c.iter().all(|c| c["ok"].as_bool() == Some(true)));

    let precision = match m.precision() {
        speechface::model::Precision::Int8 => "int8",
        speechface::model::Precision::F32 => "f32",
    };
    let int8 = precision == "int8";
    let mut t = String::new();
    let _ = writeln!(t, "# {} — `{}`\n", b.name, s.file_name);
    let _ = writeln!(
        t,
        "A **{arch}** network of the **{}** preset, {precision}, for the speechface runtime. Trained on \
         **synthetic data** (the GRID-like corpus that `speechface corpus synth` makes), not on \
         GRID: its figures are figures on synthetic speech and faces.\n",
        b.preset
    );
    let _ = writeln!(
        t,
        "*This card is written by `speechface card` from the model file and the reports of the commands that made it; regenerate both with `{}`.*\n",
        s.command
    );
    let _ = writeln!(t, "## The file");
    let _ = writeln!(t, "| | |\n|---|---|");
    let _ = writeln!(
        t,
        "| size | {} bytes (CRC-32 of the file `{:08x}`) |",
        s.bytes.len(),
        speechface::crc32(s.bytes)
    );
    let _ = writeln!(
        t,
        "| parameters | {} ({} bytes of weights and quantisation data) |",
        d.parameters,
        m.weight_bytes()
    );
    let _ = writeln!(
        t,
        "| RAM | {} bytes of animator workspace + {} bytes of animator state (`Animator<{}>`) = {} bytes, stack not included |",
        req.workspace_bytes(),
        req.state_bytes,
        m.geometry().fft_len,
        req.workspace_bytes() + req.state_bytes
    );
    let _ = writeln!(
        t,
        "| lookahead | {} video frames, {:.1} ms |",
        req.lookahead_frames, req.lookahead_ms
    );
    // Where the hop is rounded, the frames' true rate (their clock is the audio's).
    let clock = m.clock();
    let true_rate = if clock.drift(f64::from(cfg.fps)) == 0.0 {
        String::new()
    } else {
        format!(
            " ({} samples a video frame: {} frames a second)",
            clock.frame_samples,
            crate::animate::render::rate_text(clock.rate())
        )
    };
    let _ = writeln!(
        t,
        "| input | mono {} Hz; MFSC: {} bands, {} ms Hamming window, {}-point FFT, {} audio frames per video frame at {} fps{true_rate} |",
        cfg.sample_rate,
        d.bands,
        b.mfsc.window_ms,
        m.geometry().fft_len,
        d.ratio,
        cfg.fps
    );
    if b.windows.is_centred(d.ratio as u16) {
        let _ = writeln!(
            t,
            "| windows | audio {} MFSC frames, phones {} video frames, output {} video frames |",
            d.audio_rows, d.phone_frames, d.output_frames
        );
    } else {
        let _ = writeln!(
            t,
            "| windows | audio {} MFSC frames ({} after the frame), phones {} video frames ({} after), output {} video frames ({} after the centre) |",
            d.audio_rows,
            d.audio_future,
            d.phone_frames,
            d.phone_future,
            d.output_frames,
            d.output_future
        );
    }
    let _ = writeln!(
        t,
        "| output | {} PCA parameters → 36 landmarks in a {} px frame |",
        d.components, b.shape.frame_px
    );
    if m.colour_reference().is_some() {
        let _ = writeln!(
            t,
            "| colour | the training speech's long-term spectrum (format version 3): the animator moves the input's colour towards it as it streams (`speechface::colour`, `convert --colour`) |"
        );
    }
    let _ = writeln!(
        t,
        "| phones | {} |\n",
        if m.arch().uses_phones() {
            "read (41 symbols: ARPAbet, `sil`, `sp`)"
        } else {
            "not read: audio only"
        }
    );
    let _ = writeln!(t, "Provenance stored in the file: {}\n", b.provenance);

    let _ = writeln!(t, "## Training");
    let _ = writeln!(
        t,
        "- Corpus: {}; speakers train {}, validation {}, test {}.",
        text(s.pipeline, &["corpus"]),
        speakers("train"),
        speakers("val"),
        speakers("test")
    );
    let _ = writeln!(
        t,
        "- burn, CPU (`{}`), Adam {}, batch {}, at most {} epochs (patience {}), {} frames per epoch, seed {}; best epoch {} (validation MSE {} px² in PCA space).",
        text(o, &["device"]),
        fmt(num(o, &["learning_rate"]), 4),
        fmt(num(o, &["batch"]), 0),
        fmt(num(o, &["epochs"]), 0),
        fmt(num(o, &["patience"]), 0),
        o.get("samples_per_epoch")
            .and_then(Value::as_u64)
            .map_or("all".into(), |n| n.to_string()),
        fmt(num(o, &["seed"]), 0),
        fmt(num(s.run, &["best_epoch"]), 0),
        fmt(num(s.run, &["best_val_mse"]), 4),
    );
    // Training options that change what the network learns, when set.
    let mut extras = Vec::new();
    if let Some(q) = num(o, &["quant_noise"]).filter(|&q| q > 0.0) {
        extras.push(format!(
            "int8-aware noise of ±{q} int8 steps at the input and every hidden layer (`--quant-noise {q}`)"
        ));
    }
    if let Some(g) = num(o, &["gap_weight"]).filter(|&g| g > 0.0) {
        extras.push(format!("lip-gap loss weight {g} (`--gap-weight {g}`)"));
    }
    if let Some(x) = num(o, &["open_penalty"]).filter(|&x| x > 0.0) {
        extras.push(format!(
            "gap errors that open the lips wider weigh {} × (`--open-penalty {x}`)",
            1.0 + x
        ));
    }
    if !extras.is_empty() {
        let _ = writeln!(t, "- {}.", extras.join("; "));
    }
    match s.convert.and_then(|c| num(c, &["calibration_frames"])) {
        _ if !int8 => {
            let _ = writeln!(t, "- Converted with `speechface convert --quant f32`.\n");
        }
        Some(n) => {
            let _ = writeln!(
                t,
                "- Converted with `speechface convert` (int8, activation scales calibrated on \
                 {n:.0} training frames).\n"
            );
        }
        None => {
            let _ = writeln!(t, "- Converted with `speechface convert` (int8).\n");
        }
    }

    let _ = writeln!(
        t,
        "## Figures (test speaker, {} frames)",
        fmt(f(&["frames"]), 0)
    );
    let _ = writeln!(
        t,
        "| | float model (burn) | this file (runtime {precision}) |\n|---|---|---|"
    );
    let this = if int8 { &pi } else { &pf };
    let _ = writeln!(t, "| PCA-space MSE (px²) | {} | |", fmt(f(&["pca_mse"]), 3));
    let _ = writeln!(
        t,
        "| shape-space MSE per landmark (px², 150 px frame) | {} | {} |",
        fmt(f(&["shape_mse"]), 4),
        fmt(num(this, &["shape_mse"]), 4)
    );
    let _ = writeln!(
        t,
        "| worst lip landmark error, mean over frames (px) | {} | |",
        fmt(f(&["lip_max_error"]), 3)
    );
    let _ = writeln!(
        t,
        "| inner-lip gap during bilabials (px; truth {}, open vowels {}) | {} | |\n",
        fmt(f(&["bilabial", "true_gap"]), 2),
        fmt(f(&["bilabial", "open_vowel_true_gap"]), 2),
        fmt(f(&["bilabial", "predicted_gap"]), 2)
    );
    let _ = writeln!(
        t,
        "Parity (`speechface parity`, {}) against the float model on the same frames:",
        if passed {
            "all bounds met"
        } else {
            "**a bound failed**"
        }
    );
    let _ = writeln!(
        t,
        "| path | PCA max abs error | landmark max px | landmark mean px |\n|---|---|---|---|"
    );
    let paths: &[(&str, &Value)] = if int8 {
        &[("runtime f32", &pf), ("runtime int8", &pi)]
    } else {
        &[("runtime f32", &pf)]
    };
    for &(name, r) in paths {
        let _ = writeln!(
            t,
            "| {name} | {:.3e} | {:.4} | {:.5} |",
            num(r, &["pca_max_abs"]).unwrap_or(f64::NAN),
            num(r, &["landmark_max_px"]).unwrap_or(f64::NAN),
            num(r, &["landmark_mean_px"]).unwrap_or(f64::NAN)
        );
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "## Use");
    let phones = if m.arch().uses_phones() {
        " --phones CLIP.TextGrid"
    } else {
        ""
    };
    let _ = writeln!(
        t,
        "```sh\nspeechface animate models/{} CLIP.wav{phones} --out OUT\n```",
        s.file_name
    );
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_card_carries_the_reports_figures_and_the_file_s_own() {
        let bytes = include_bytes!("../../../models/tiny-multimodal.sfm");
        let json = |s: &str| -> Value { serde_json::from_str(s).unwrap() };
        let run = json(
            r#"{"options": {"device": "flex", "learning_rate": 0.001, "batch": 128,
            "epochs": 30, "patience": 5, "samples_per_epoch": 16384, "seed": 7,
            "quant_noise": 16.0},
            "best_epoch": 22, "best_val_mse": 1.25}"#,
        );
        let pipeline = json(
            r#"{"corpus": "C (1600 utterances, grid)",
            "split": {"train": ["s1"], "val": ["s2"], "test": ["s3"]}}"#,
        );
        let eval = json(
            r#"{"rows": [{"arch": "speech", "figures": {"pca_mse": 9.0}},
            {"arch": "multimodal", "figures": {"frames": 100, "pca_mse": 0.9876,
            "shape_mse": 0.4321, "lip_max_error": 1.5,
            "bilabial": {"true_gap": 0.2, "open_vowel_true_gap": 15.0, "predicted_gap": 0.5}}}]}"#,
        );
        let parity = json(
            r#"{"paths": [{"path": "runtime int8", "pca_max_abs": 0.5,
            "landmark_max_px": 0.0758, "landmark_mean_px": 0.0075, "shape_mse": 0.4444}],
            "checks": [{"ok": true}]}"#,
        );
        let convert = json(r#"{"calibration_frames": 1234}"#);
        let card = write(&Sources {
            file_name: "m.sfm",
            bytes,
            run: &run,
            pipeline: &pipeline,
            eval: &eval,
            parity: &parity,
            convert: Some(&convert),
            command: "regen",
        })
        .unwrap();
        for want in [
            format!(
                "| size | {} bytes (CRC-32 of the file `{:08x}`) |",
                bytes.len(),
                speechface::crc32(bytes)
            ),
            "seed 7; best epoch 22".into(),
            "(`--quant-noise 16`)".into(),
            "| PCA-space MSE (px²) | 0.988 |".into(),
            "| 0.4321 | 0.4444 |".into(),
            "calibrated on 1234 training frames".into(),
            "all bounds met".into(),
            "lookahead | 7 video frames, 287.5 ms".into(),
            "--phones".into(),
            "train s1, validation s2, test s3".into(),
        ] {
            assert!(card.contains(&want), "missing {want:?} in\n{card}");
        }
        // A failed check is said so; garbage bytes are refused.
        let failed = json(r#"{"paths": [], "checks": [{"ok": false}]}"#);
        let card = write(&Sources {
            parity: &failed,
            convert: None,
            file_name: "m.sfm",
            bytes,
            run: &run,
            pipeline: &pipeline,
            eval: &eval,
            command: "regen",
        })
        .unwrap();
        assert!(card.contains("**a bound failed**") && card.contains("(int8).\n"));
        assert!(
            write(&Sources {
                bytes: b"not a model",
                parity: &parity,
                convert: None,
                file_name: "m.sfm",
                run: &run,
                pipeline: &pipeline,
                eval: &eval,
                command: "regen",
            })
            .is_err()
        );
    }
}

//! ONNX import (feature `onnx`): PyTorch and Keras (tf2onnx, channels last) exports in
//! `tests/data/onnx/` (made by `export_torch.py` and `export_keras.py` there) import to the
//! weights their framework ran, tract reproduces the framework's own outputs, the converted
//! runtime model keeps parity with tract, and unmappable graphs are refused by name.
#![cfg(feature = "onnx")]

use speechface::model::{Arch, Model};
use speechface_host::convert::onnx::{TractModel, import};
use speechface_host::convert::{self, Calibration, Meta, PipelineParts, Quant};
use speechface_host::data::prepare::Prepared;
use speechface_host::parity;
use speechface_tests::{data, fixtures};

struct Io {
    phonemes: Vec<Vec<f32>>,
    mfsc: Vec<Vec<f32>>,
    pca: Vec<Vec<f32>>,
}

fn io(name: &str) -> Io {
    let text = std::fs::read_to_string(data(&format!("onnx/{name}_io.json"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = |key: &str| -> Vec<Vec<f32>> {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let mut out = Vec::new();
                flatten(r, &mut out);
                out
            })
            .collect()
    };
    Io {
        phonemes: rows("phonemes"),
        mfsc: rows("mfsc"),
        pca: rows("pca"),
    }
}

fn flatten(v: &serde_json::Value, out: &mut Vec<f32>) {
    match v {
        serde_json::Value::Array(a) => a.iter().for_each(|x| flatten(x, out)),
        x => out.push(x.as_f64().unwrap() as f32),
    }
}

fn hot(onehot: &[f32]) -> Vec<u8> {
    onehot
        .chunks(41)
        .map(|r| r.iter().position(|&x| x == 1.0).unwrap() as u8)
        .collect()
}

#[test]
fn pytorch_and_keras_exports_import_to_the_network_their_framework_ran() {
    for (name, arch) in [
        ("multimodal_torch", Arch::Multimodal),
        ("multimodal_matmul_torch", Arch::Multimodal),
        ("tiny_preset_torch", Arch::Multimodal),
        ("multimodal_keras", Arch::Multimodal),
        ("speech_keras_permute", Arch::Speech),
    ] {
        let path = data(&format!("onnx/{name}.onnx"));
        let net = import(&path, 40).unwrap();
        assert_eq!(net.arch, arch, "{name}");
        assert_eq!(net.conv.len(), 2);
        assert_eq!(net.output.outputs, 90);
        // `speechface convert NET.onnx` goes through the same importer.
        let (via_cli, provenance) = convert::import(&path, 40).unwrap();
        assert_eq!(via_cli, net, "{name}");
        assert!(provenance.contains(&format!("{name}.onnx")), "{provenance}");
        let tract = TractModel::load(&path, 40).unwrap();
        let io = io(name);
        assert_eq!(io.pca.len(), 2, "{name}");
        for ((ph, mf), want) in io.phonemes.iter().zip(&io.mfsc).zip(&io.pca) {
            let ours = net.forward(&hot(ph), mf);
            let theirs = tract.run(ph, mf).unwrap();
            for ((a, b), w) in ours.iter().zip(&theirs).zip(want) {
                let tol = 1e-4 * (1.0 + w.abs());
                assert!(
                    (*a as f32 - w).abs() <= tol,
                    "{name}: imported {a} vs torch {w}"
                );
                assert!((b - w).abs() <= tol, "{name}: tract {b} vs torch {w}");
            }
        }
    }
}

#[test]
fn unmappable_graphs_are_refused_by_name() {
    let e = import(&data("onnx/relu_torch.onnx"), 40)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Relu") && e.contains("relu_torch.onnx"), "{e}");
    let e = import(&data("arctic_a0009.wav"), 40)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a readable ONNX file"), "{e}");
    // The axis the convolution slides along must be the pipeline's bands, in either layout.
    for name in ["multimodal_keras", "multimodal_torch"] {
        let e = import(&data(&format!("onnx/{name}.onnx")), 24)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("24 bands") && e.contains(&format!("{name}.onnx")),
            "{e}"
        );
    }
}

#[test]
fn damaged_files_give_errors_never_panics() {
    // Bytes changed all over each file: graphs that no longer parse, attributes and shapes that
    // no longer fit, weights that are garbage. Whatever the importer makes of them, it returns.
    let dir = fixtures::tempdir("onnx-damaged");
    for name in [
        "multimodal_keras",
        "multimodal_torch",
        "speech_keras_permute",
    ] {
        let bytes = std::fs::read(data(&format!("onnx/{name}.onnx"))).unwrap();
        let path = dir.join(format!("{name}.onnx"));
        let (mut refused, step) = (0, (bytes.len() / 97).max(1));
        for i in 0..97 {
            let mut b = bytes.clone();
            let at = (i * step + i * 13) % b.len();
            b[at] ^= 0x5A;
            b.truncate(b.len() - (i % 3) * at / 4);
            std::fs::write(&path, &b).unwrap();
            if import(&path, 40).is_err() {
                refused += 1;
            }
        }
        assert!(refused > 0, "{name}: some damage must be refused");
    }
}

#[test]
fn converted_onnx_models_keep_parity_with_tract() {
    // The fixture pipeline has the exports' windows (28/11/5), 40 bands and k = 18.
    let grid = fixtures::prepared_grid("onnx");
    let prep = &grid.prep;
    let p = Prepared::read(prep).unwrap();
    assert_eq!(p.pipeline.shape.k(), 18);
    let parts = PipelineParts::from_pipeline(&p.pipeline).unwrap();
    let meta = Meta {
        name: "onnx fixture".into(),
        provenance: "tests/data/onnx".into(),
    };
    let samples = parity::samples_of(&p);
    for name in [
        "multimodal_torch",
        "multimodal_matmul_torch",
        "multimodal_keras",
        "speech_keras_permute",
    ] {
        let tract = TractModel::load(&data(&format!("onnx/{name}.onnx")), 40).unwrap();
        let cal = Calibration::Prepared {
            prepared: &p,
            frames: 1000,
        };
        let c = convert::convert(&tract.net, &parts, Quant::Int8, Some(&cal), &meta).unwrap();
        let m = Model::from_bytes(&c.bytes).unwrap();
        let r = parity::compare(name, &m, &tract, &p, &samples, true).unwrap();
        println!("{r}");
        assert!(r.passed(), "{r}");
        assert!(r.paths[0].max_relative < 1e-5, "{r}");
    }
    // Also the placeholder pipeline (no corpus) converts: what the benchmark uses.
    let tract = TractModel::load(&data("onnx/tiny_preset_torch.onnx"), 40).unwrap();
    let parts = PipelineParts::placeholder(
        speechface::model::MfscParams::from(speechface::mfsc::MfscConfig::grid(16_000)),
        speechface::model::Windows::centred(28, 11, 5, 4),
        18,
    );
    let windows = vec![(vec![39u8; 11], vec![0.5f32; 28 * 40])];
    let c = convert::convert(
        &tract.net,
        &parts,
        Quant::Int8,
        Some(&Calibration::Windows(&windows)),
        &meta,
    )
    .unwrap();
    assert_eq!(
        c.report.parameters,
        Model::from_bytes(&c.bytes).unwrap().dims().parameters
    );
}

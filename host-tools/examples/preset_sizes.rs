//! Flash and RAM of each size preset, architecture and setting, as the converter reports them
//! (weights are placeholders: sizes do not depend on their values).
//! Run: `cargo run --release -p speechface-host --example preset_sizes`.

use speechface::mfsc::MfscConfig;
use speechface::model::{Arch, MfscParams, Windows};
use speechface_host::convert::{
    Calibration, FConv, FDense, FloatNet, Meta, PipelineParts, Quant, convert,
};

struct Preset {
    name: &'static str,
    text: &'static [usize],
    filters: [usize; 2],
    speech: &'static [usize],
}

const PRESETS: [Preset; 2] = [
    Preset {
        name: "tiny",
        text: &[128, 128],
        filters: [16, 32],
        speech: &[128, 128],
    },
    Preset {
        name: "paper",
        text: &[1024, 1024, 1024],
        filters: [64, 128],
        speech: &[1024, 1024],
    },
];

fn dense(inputs: usize, outputs: usize) -> FDense {
    FDense {
        inputs,
        outputs,
        w: vec![0.01; inputs * outputs],
        b: vec![0.0; outputs],
    }
}

fn net(p: &Preset, arch: Arch, w: Windows, bands: usize, k: usize) -> FloatNet {
    let mut text = Vec::new();
    let mut d = 41 * usize::from(w.phones);
    if arch.uses_phones() {
        for &h in p.text {
            text.push(dense(d, h));
            d = h;
        }
    }
    let (mut conv, mut speech) = (Vec::new(), Vec::new());
    let mut fused = if arch.uses_phones() { d } else { 0 };
    if arch.uses_audio() {
        let c1 = FConv {
            channels: usize::from(w.audio),
            length: bands,
            filters: p.filters[0],
            kernel: 7,
            pool: 4,
            stride: 2,
            w: vec![0.01; p.filters[0] * usize::from(w.audio) * 7],
            b: vec![0.0; p.filters[0]],
        };
        let c2 = FConv {
            channels: p.filters[0],
            length: c1.pooled_len(),
            filters: p.filters[1],
            kernel: 5,
            pool: 2,
            stride: 2,
            w: vec![0.01; p.filters[1] * p.filters[0] * 5],
            b: vec![0.0; p.filters[1]],
        };
        let mut d = c2.pooled_len() * p.filters[1];
        conv = vec![c1, c2];
        for &h in p.speech {
            speech.push(dense(d, h));
            d = h;
        }
        fused += d;
    }
    FloatNet {
        arch,
        preset: p.name.into(),
        text,
        conv,
        speech,
        output: dense(fused, k * usize::from(w.output)),
    }
}

fn main() {
    let settings = [
        (
            "GRID-like 16 kHz, 25 fps, r 4, windows 28/11/5",
            MfscConfig::grid(16_000),
            Windows::centred(28, 11, 5, 4),
        ),
        (
            "SAVEE-like 16 kHz, 60 fps, r 2, windows 30/7/3",
            MfscConfig::savee(16_000),
            Windows::centred(30, 7, 3, 2),
        ),
    ];
    println!(
        "| preset | setting | model | int8 file (flash) | workspace | animator state | RAM total |"
    );
    println!("|---|---|---|---|---|---|---|");
    for p in &PRESETS {
        for (label, config, windows) in settings {
            let mfsc = MfscParams::from(config);
            let k = 18;
            let parts = PipelineParts::placeholder(mfsc, windows, k as u16);
            let cal = vec![(
                vec![39u8; usize::from(windows.phones)],
                vec![0.5f32; usize::from(windows.audio) * 40],
            )];
            for arch in [Arch::Multimodal, Arch::Speech, Arch::Text] {
                let n = net(p, arch, windows, 40, k);
                let c = convert(
                    &n,
                    &parts,
                    Quant::Int8,
                    Some(&Calibration::Windows(&cal)),
                    &Meta {
                        name: "sizes".into(),
                        provenance: String::new(),
                    },
                )
                .expect("converts");
                let r = &c.report;
                println!(
                    "| {} | {label} | {} | {} B | {} B | {} B | {} B |",
                    p.name,
                    arch.name(),
                    r.file_bytes,
                    r.workspace_bytes,
                    r.state_bytes,
                    r.workspace_bytes + r.state_bytes
                );
            }
        }
    }
}

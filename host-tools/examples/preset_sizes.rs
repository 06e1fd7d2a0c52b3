//! Flash and RAM of each size preset, architecture and setting, as the converter reports them
//! (weights are placeholders: sizes do not depend on their values).
//! Run: `cargo run --release -p speechface-host --example preset_sizes`.

use speechface::mfsc::MfscConfig;
use speechface::model::{Arch, MfscParams, Windows};
use speechface_host::convert::{
    Calibration, FloatNet, Layers, Meta, PipelineParts, Quant, convert,
};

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
    for layers in [Layers::TINY, Layers::PAPER] {
        for (label, config, windows) in settings {
            let mfsc = MfscParams::from(config);
            let k = 18;
            let parts = PipelineParts::placeholder(mfsc, windows, k as u16);
            let cal = vec![(
                vec![39u8; usize::from(windows.phones)],
                vec![0.5f32; usize::from(windows.audio) * 40],
            )];
            for arch in [Arch::Multimodal, Arch::Speech, Arch::Text] {
                let n = FloatNet::placeholder(&layers, arch, windows, 40, k, None);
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
                    layers.name,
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

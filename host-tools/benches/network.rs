//! Per video frame, batch 1, one core: the runtime's int8 and f32 network against tract running
//! the same ONNX model (`tests/data/onnx/tiny_preset_torch.onnx`, the tiny preset's sizes,
//! GRID-like windows). Run: `cargo bench -p speechface-host --features onnx --bench network`.

use criterion::{Criterion, criterion_group, criterion_main};
use speechface::mfsc::MfscConfig;
use speechface::model::{MfscParams, Model, Windows};
use speechface::network;
use speechface_host::convert::onnx::TractModel;
use speechface_host::convert::{Calibration, Meta, PipelineParts, Quant, convert};

fn inputs(seed: u64) -> (Vec<u8>, Vec<f32>, Vec<f32>) {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 33) as u32
    };
    let phones: Vec<u8> = (0..11).map(|_| (next() % 41) as u8).collect();
    let mut onehot = vec![0f32; 11 * 41];
    for (i, &p) in phones.iter().enumerate() {
        onehot[i * 41 + usize::from(p)] = 1.0;
    }
    let audio = (0..28 * 40).map(|_| next() as f32 / 2.1e9 - 1.0).collect();
    (phones, onehot, audio)
}

fn bench(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/onnx/tiny_preset_torch.onnx");
    let tract = TractModel::load(&path, 40).expect("the ONNX fixture loads");
    let parts = PipelineParts::placeholder(
        MfscParams::from(MfscConfig::grid(16_000)),
        Windows::centred(28, 11, 5, 4),
        18,
    );
    let cal: Vec<(Vec<u8>, Vec<f32>)> = (0..200)
        .map(|i| {
            let (p, _, a) = inputs(i);
            (p, a)
        })
        .collect();
    let meta = Meta {
        name: "bench".into(),
        provenance: "benches/network.rs".into(),
    };
    let int8 = convert(
        &tract.net,
        &parts,
        Quant::Int8,
        Some(&Calibration::Windows(&cal)),
        &meta,
    )
    .expect("int8 conversion");
    let f32m = convert(&tract.net, &parts, Quant::F32, None, &meta).expect("f32 conversion");
    let mi = Model::from_bytes(&int8.bytes).expect("int8 model");
    let mf = Model::from_bytes(&f32m.bytes).expect("f32 model");
    let (phones, onehot, audio) = inputs(999);
    let mut q = vec![0i8; audio.len()];
    network::quantize_audio(&mi, &audio, &mut q);
    let mut out = vec![0f32; 90];
    let mut si = vec![0u32; network::scratch_words(&mi)];
    let mut sf = vec![0u32; network::scratch_words(&mf)];

    let mut g = c.benchmark_group("network per video frame (tiny preset, multimodal)");
    g.bench_function("runtime int8", |b| {
        b.iter(|| {
            network::forward_i8(&mi, &phones, &q, &mut si, &mut out).expect("forward");
            std::hint::black_box(&out);
        })
    });
    g.bench_function("runtime f32", |b| {
        b.iter(|| {
            network::forward_f32(&mf, &phones, &audio, &mut sf, &mut out).expect("forward");
            std::hint::black_box(&out);
        })
    });
    g.bench_function("tract f32 (same ONNX)", |b| {
        b.iter(|| std::hint::black_box(tract.run(&onehot, &audio).expect("tract")))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

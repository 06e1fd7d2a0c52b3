//! The whole animation of a recording, as `speechface animate` runs it: the shipped models over
//! the bundled clip (CMU ARCTIC a0009, 3.10 s, 16 kHz) through the streaming `Animator` in 10 ms
//! chunks, front-end and network included (no output files). Real-time factor = 3.10 s divided
//! by the time per iteration. Run: `cargo bench -p speechface-host --bench animate`.

use criterion::{Criterion, criterion_group, criterion_main};
use speechface::animator::Viewport;
use speechface_host::convert::runtime;
use speechface_host::io::{labels, wav};

fn bench(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let audio = wav::read(&root.join("tests/data/arctic_a0009.wav")).expect("the clip");
    let segs = labels::read_any(&root.join("tests/data/arctic_a0009_phone.lab")).expect("labels");
    let events = runtime::events(&segs);
    let mut g = c.benchmark_group("animate a0009 (3.10 s)");
    g.sample_size(20);
    for (name, with_phones) in [("tiny-multimodal", true), ("tiny-audio", false)] {
        let bytes = std::fs::read(root.join(format!("models/{name}.sfm"))).expect("model");
        let model = speechface::model::Model::from_bytes(&bytes).expect("valid model");
        let ev = if with_phones { &events[..] } else { &[][..] };
        g.bench_function(format!("{name} int8"), |b| {
            b.iter(|| {
                runtime::animate(&model, &audio, ev, Viewport::IDENTITY, 160, |_| {})
                    .expect("animates")
                    .len()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

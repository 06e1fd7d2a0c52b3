//! MFSC throughput on the host: `cargo bench -p speechface --bench mfsc`.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use speechface::mfsc::{Mfsc, MfscConfig};
use std::hint::black_box;

fn signal(len: usize) -> Vec<i16> {
    let mut seed = 1u32;
    (0..len)
        .map(|n| {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let tone = 8000.0 * (n as f32 * 0.07).sin();
            (tone + ((seed >> 20) as f32 - 2048.0)) as i16
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let x = signal(16_000 * 10);
    let mut group = c.benchmark_group("mfsc");
    for (name, cfg) in [
        ("grid_16k", MfscConfig::grid(16_000)),
        ("savee_16k", MfscConfig::savee(16_000)),
    ] {
        let mut m = Mfsc::<512>::new(&cfg).unwrap();
        let frames = cfg.geometry().unwrap().frames_for(x.len() as u64);
        group.throughput(Throughput::Elements(frames));
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut acc = 0.0f32;
                m.push_i16(black_box(&x), |f| acc += f.bands[0]);
                m.finish(|f| acc += f.bands[0]);
                black_box(acc)
            })
        });
    }
    let x44 = signal(44_100 * 10);
    let cfg = MfscConfig::grid(44_100);
    let mut m = Mfsc::<2048>::new(&cfg).unwrap();
    group.throughput(Throughput::Elements(
        cfg.geometry().unwrap().frames_for(x44.len() as u64),
    ));
    group.bench_function("grid_44k", |b| {
        b.iter(|| {
            let mut acc = 0.0f32;
            m.push_i16(black_box(&x44), |f| acc += f.bands[0]);
            m.finish(|f| acc += f.bands[0]);
            black_box(acc)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The int8 row kernel on the x86-64 instruction tiers, side by side in one run:
//! `cargo bench -p speechface --bench kernels`. Shapes of the tiny preset's network: the first
//! convolution (34 windows of 7 × 28 inputs against 16 filters), a 128 × 128 dense layer and the
//! 256 → 90 output layer. Throughput in multiply-accumulates.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

#[cfg(target_arch = "x86_64")]
fn bench(c: &mut Criterion) {
    use speechface::kernels::x86::{Tier, rows_i8_with};
    let mut seed = 7u32;
    let mut next = move || {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> 24) as u8
    };
    // (name, inputs per row, rows, calls)
    let shapes = [
        ("conv1 196x16 (34 positions)", 196usize, 16usize, 34usize),
        ("dense 128x128", 128, 128, 1),
        ("output 256x90", 256, 90, 1),
    ];
    let mut group = c.benchmark_group("int8 rows");
    for (name, n, rows, calls) in shapes {
        let x: Vec<i8> = (0..n + calls).map(|_| next() as i8).collect();
        let w: Vec<u8> = (0..n * rows).map(|_| next()).collect();
        let mut out = vec![0i32; rows];
        group.throughput(Throughput::Elements((n * rows * calls) as u64));
        for tier in Tier::ALL.into_iter().filter(|t| t.available()) {
            group.bench_function(format!("{name} {tier:?}"), |b| {
                b.iter(|| {
                    for p in 0..calls {
                        rows_i8_with(tier, black_box(&x[p..p + n]), &w, &mut out);
                    }
                    black_box(out[0])
                })
            });
        }
    }
    group.finish();
}

#[cfg(not(target_arch = "x86_64"))]
fn bench(_: &mut Criterion) {}

criterion_group!(benches, bench);
criterion_main!(benches);

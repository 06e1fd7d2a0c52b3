//! Any configuration and any samples given to the MFSC front-end: a typed error, or frames whose
//! bands are finite and within the bounds the model loader's argument relies on
//! (`ln(1e-10)` ≤ band < 24), never a panic. The first 26 bytes choose the configuration (rate,
//! frame rate, ratio, bands, window, frequency range); the rest are samples, as `i16` or `f32`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use speechface::mfsc::{self, ENERGY_FLOOR, MfscConfig, SUPPORTED_SAMPLE_RATES, Samples};

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 26 {
        return;
    }
    let (head, body) = data.split_at(26);
    // Mostly supported rates, sometimes any u32.
    let rate = if head[0] & 0x80 == 0 {
        SUPPORTED_SAMPLE_RATES[usize::from(head[0]) % SUPPORTED_SAMPLE_RATES.len()]
    } else {
        u32::from_le_bytes([head[1], head[2], head[3], head[4]])
    };
    let fps = f32_at(head, 5);
    let ratio = u32::from(head[9]) | (u32::from(head[10]) << 8);
    let bands = u16::from_le_bytes([head[11], head[12]]);
    let window_ms = f32_at(head, 13);
    let mut config = MfscConfig::new(rate, fps, ratio)
        .with_bands(bands)
        .with_window_ms(window_ms);
    if head[25] & 1 == 1 {
        config = config.with_freq_range(f32_at(head, 17), f32_at(head, 21));
    }
    let check = |f: mfsc::Frame<'_>| {
        assert!(
            f.bands
                .iter()
                .all(|&b| b.is_finite() && b >= ENERGY_FLOOR.ln() - 1e-3 && b < 24.0),
            "band out of bounds: {:?}",
            f.bands
        );
    };
    if head[25] & 2 == 0 {
        let ints: Vec<i16> = body
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect();
        let _ = mfsc::extract(&config, Samples::I16(&ints), check);
    } else {
        let floats: Vec<f32> = body.chunks_exact(4).map(|c| f32_at(c, 0)).collect();
        let _ = mfsc::extract(&config, Samples::F32(&floats), check);
    }
});

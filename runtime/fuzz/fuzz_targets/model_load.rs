//! Any bytes given to the model loader: a typed error or a model, never a panic. Inputs that load
//! are run through the animator too (a second of silence-free noise, then full-scale audio), so
//! every check the loader makes is exercised by what comes after it, and every landmark of an
//! accepted model must be finite (the loader's bounded-values argument).
#![no_main]

use libfuzzer_sys::fuzz_target;
use speechface::animator::Animator;
use speechface::model::Model;

fuzz_target!(|data: &[u8]| {
    // The checksum would stop almost every mutation at the header: fix it up half of the time so
    // the decoder and the dimension checks see the mutated payload.
    let mut bytes = data.to_vec();
    if bytes.len() > 16 && bytes[0] & 1 == 1 {
        bytes[..4].copy_from_slice(b"SFMD");
        bytes[4..6].copy_from_slice(&1u16.to_le_bytes());
        bytes[6..8].copy_from_slice(&[0, 0]);
        let n = (bytes.len() - 16) as u32;
        bytes[8..12].copy_from_slice(&n.to_le_bytes());
        let crc = speechface::crc32(&bytes[16..]);
        bytes[12..16].copy_from_slice(&crc.to_le_bytes());
    }
    let Ok(model) = Model::from_bytes(&bytes) else {
        return;
    };
    // The animator of the model's own FFT length, whichever of the supported ones it is.
    let _ = speechface::with_fft_len!(model.geometry().fft_len, N => run::<N>(&model));
});

fn run<const N: usize>(model: &Model<'_>) {
    let req = Animator::<N>::requirements(model);
    if req.workspace_words > 1 << 22 {
        return;
    }
    let mut ws = vec![0u32; req.workspace_words];
    let Ok(mut a) = Animator::<N>::new(model, &mut ws) else {
        return;
    };
    let audio: Vec<i16> = (0..16_000)
        .map(|i| ((i * 7919) % 20_000 - 10_000) as i16)
        .collect();
    let check = |f: &speechface::animator::AnimFrame<'_>| {
        assert!(
            f.pca.iter().chain(f.landmarks.iter().flatten()).all(|v| v.is_finite()),
            "an accepted model gave a non-finite landmark"
        );
    };
    a.push_i16(&audio, check);
    let loud: Vec<i16> = (0..4000).map(|i| if i % 6 < 3 { i16::MAX } else { i16::MIN }).collect();
    a.push_i16(&loud, check);
    a.finish(check);
}

//! Any bytes given to the WAV reader: audio or an error naming the file, never a panic; audio it
//! accepts goes through the MFSC front-end, whose bands must stay finite and bounded.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use speechface::mfsc::{self, ENERGY_FLOOR, MfscConfig};
use speechface_host::io::wav;

fuzz_target!(|data: &[u8]| {
    match wav::parse(data, Path::new("fuzz.wav")) {
        Ok(audio) => {
            if audio.is_empty() {
                return;
            }
            let config = MfscConfig::grid(audio.sample_rate);
            mfsc::extract(&config, audio.samples(), |f| {
                assert!(
                    f.bands
                        .iter()
                        .all(|&b| b.is_finite() && b >= ENERGY_FLOOR.ln() - 1e-3 && b < 24.0)
                );
            })
            .expect("a WAV the reader accepts has a supported rate and samples");
        }
        Err(e) => assert!(e.to_string().contains("fuzz.wav"), "{e}"),
    }
});

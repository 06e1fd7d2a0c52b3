//! Any text given to the phone-label readers, in each of the four formats (the first byte picks
//! it): segments whose times are finite, from 0 to 1e9 s and in order, or an error naming the
//! file, never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use speechface_host::io::labels;

const NAMES: [&str; 4] = ["x.TextGrid", "x.lab", "x.segs", "x.tsv"];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let name = NAMES[usize::from(pick) % NAMES.len()];
    let text = String::from_utf8_lossy(rest);
    match labels::parse_any(&text, Path::new(name)) {
        Ok(segs) => {
            assert!(!segs.is_empty());
            let mut prev = 0.0f64;
            for s in &segs {
                assert!(s.start.is_finite() && s.end.is_finite() && s.start <= s.end);
                assert!(s.start >= 0.0 && s.end <= 1e9);
                assert!(s.start >= prev - 2e-3, "segments out of order");
                prev = s.end;
            }
        }
        Err(e) => assert!(e.to_string().contains(name)),
    }
});

//! Writes the log the firmware example must print, computed afresh on the host: `cargo run -p
//! speechface-tests --example firmware_expected -- OUT.txt [--fixed]` (standard output without a
//! file): `firmware-example/expected/qemu.txt`'s content, or with `--fixed` that of
//! `expected/qemu-fixed.txt` (the builds with the integer front-end).

use speechface_tests::firmware::{FrontEnd, expected_log};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fixed = args.iter().any(|a| a == "--fixed");
    let log = expected_log(if fixed {
        FrontEnd::Fixed
    } else {
        FrontEnd::F32
    });
    match args.iter().find(|a| *a != "--fixed") {
        Some(path) => std::fs::write(path, log).unwrap_or_else(|e| panic!("{path}: {e}")),
        None => print!("{log}"),
    }
}

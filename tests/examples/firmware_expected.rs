//! Writes the log the firmware example must print (`firmware-example/expected/qemu.txt`'s
//! content), computed afresh on the host: `cargo run -p speechface-tests --example
//! firmware_expected -- OUT.txt` (standard output without an argument).

fn main() {
    let log = speechface_tests::firmware::expected_log();
    match std::env::args().nth(1) {
        Some(path) => std::fs::write(&path, log).unwrap_or_else(|e| panic!("{path}: {e}")),
        None => print!("{log}"),
    }
}

//! Writes the test suite's small GRID-like prepared data (two speakers of tones with GRID
//! alignments: `fixtures::prepared_grid`; 40 bands, windows 28/11/5, k = 18, the ONNX exports'
//! shapes) into a folder, for tests outside Rust: the Python package's pytest converts the
//! PyTorch exports of `tests/data/onnx/` with it.
//!
//!     cargo run -p speechface-tests --example prepared_fixture -- DIR
use std::path::PathBuf;

fn main() {
    let Some(dir) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: prepared_fixture DIR");
        std::process::exit(2);
    };
    let grid = speechface_tests::fixtures::prepared_grid("prepared-fixture");
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in std::fs::read_dir(&grid.prep).expect("the prepared folder") {
        let path = entry.expect("an entry").path();
        if path.is_file() {
            let to = dir.join(path.file_name().expect("a file name"));
            std::fs::copy(&path, &to).unwrap_or_else(|e| panic!("{}: {e}", to.display()));
        }
    }
    println!("{}", dir.display());
}

//! The paper-preset run of the firmware example on the Cortex-M7 (`firmware-example/check.sh`):
//! `cargo run -p speechface-tests --example firmware_paper -- BLOB LOG` writes the blob QEMU's
//! loader puts in the AN500's external RAM (the stand-in paper-preset model, length-prefixed) and the log the
//! firmware built with `--features paper` must print.

use speechface_tests::firmware::{paper_blob, paper_expected_log, paper_model};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [blob, log] = args.as_slice() else {
        eprintln!("usage: firmware_paper BLOB LOG");
        std::process::exit(2);
    };
    let model = paper_model();
    std::fs::write(blob, paper_blob(&model)).unwrap_or_else(|e| panic!("{blob}: {e}"));
    std::fs::write(log, paper_expected_log(&model)).unwrap_or_else(|e| panic!("{log}: {e}"));
}

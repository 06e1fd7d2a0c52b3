//! Remakes the model fixtures `tests/data/models/fixture_multimodal_{int8,f32}.sfm` (feature
//! `train`): the small multimodal network `tests/tests/convert_parity.rs` trains (text 2 × 32,
//! 8 + 8 filters, speech 32; seed 9, 25 epochs, batch 16, learning rate 0.003) on the GRID-like
//! test fixture, converted at int8 (2 000 calibration frames) and f32.
//!
//! `cargo run --release -p speechface-tests --features train --example fixture_models -- DIR`
//! writes both files into DIR (`tests/data/models` to replace them); then re-bless the animator
//! bits they pin: `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test animator_golden_bits`.

use speechface_host::convert::{self, Calibration, Meta, PipelineParts, Quant};
use speechface_host::data::prepare::Prepared;
use speechface_host::parity::BurnReference;
use speechface_host::train::model::Arch;
use speechface_host::train::training::{DeviceChoice, TrainOptions, train};
use speechface_tests::fixtures::{self, tempdir};

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| panic!("usage: fixture_models DIR"));
    let out = std::path::Path::new(&out);
    std::fs::create_dir_all(out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    let grid = fixtures::prepared_grid("fixture-models");
    let run = tempdir("fixture-models-run");
    let mut o = TrainOptions::new(Arch::Multimodal, fixtures::small_sizes());
    o.epochs = 25;
    o.patience = 1000;
    o.batch = 16;
    o.learning_rate = 3e-3;
    o.seed = 9;
    o.device = DeviceChoice::Flex;
    train(&grid.prep, &run, &o, false, false).expect("trains");
    let reference = BurnReference::load(&run).expect("the run loads");
    let prepared = Prepared::read(&grid.prep).expect("prepared data");
    let parts = PipelineParts::from_pipeline(&prepared.pipeline).expect("the pipeline converts");
    let provenance = "tests/examples/fixture_models.rs: multimodal, small sizes, seed 9, 25 epochs on the GRID-like test fixture";
    for (quant, name) in [
        (Quant::Int8, "fixture_multimodal_int8"),
        (Quant::F32, "fixture_multimodal_f32"),
    ] {
        let cal = Calibration::Prepared {
            prepared: &prepared,
            frames: 2000,
        };
        let meta = Meta {
            name: name.into(),
            provenance: provenance.into(),
        };
        let cal = (quant == Quant::Int8).then_some(&cal);
        let c = convert::convert(&reference.net, &parts, quant, cal, &meta).expect("converts");
        let path = out.join(format!("{name}.sfm"));
        std::fs::write(&path, &c.bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        println!("wrote {} ({} bytes)", path.display(), c.bytes.len());
    }
}

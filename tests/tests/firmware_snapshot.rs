//! The firmware example's inputs and expected output, generated on the host from the shipped
//! model and the bundled clip, match the committed files the firmware builds from and CI
//! compares its QEMU log with (`firmware-example/src/events.rs`,
//! `firmware-example/expected/qemu.txt`). Re-bless: `SPEECHFACE_BLESS=1 cargo test -p
//! speechface-tests --test firmware_snapshot`.

use speechface_tests::firmware::{
    FrontEnd, MODEL_AT, MODELS, events_c_source, events_source, expected_log, paper_blob,
    paper_expected_log, paper_model, root,
};
use speechface_tests::{check_file, data};

#[test]
fn the_firmware_streams_the_clip_s_own_phone_events() {
    check_file(
        &root().join("firmware-example/src/events.rs"),
        &events_source(),
        "the firmware's phone events",
    );
    check_file(
        &root().join("ffi/c/firmware/events.h"),
        &events_c_source(),
        "the C firmware's phone events",
    );
}

#[test]
fn the_expected_firmware_log_is_what_the_host_runtime_computes() {
    let fixed = expected_log(FrontEnd::Fixed);
    check_file(
        &root().join("firmware-example/expected/qemu-fixed.txt"),
        &fixed,
        "the expected firmware log with the integer front-end",
    );
    assert!(fixed.contains("\nanimator front-end: fixed\n"));
    let log = expected_log(FrontEnd::F32);
    check_file(
        &root().join("firmware-example/expected/qemu.txt"),
        &log,
        "the expected firmware log",
    );
    // Its MFSC line carries the pinned MFSC bits of the clip.
    let golden = std::fs::read_to_string(data("mfsc_bits_a0009_grid.txt")).unwrap();
    let hash = golden
        .lines()
        .find_map(|l| l.strip_prefix("fnv1a64 "))
        .unwrap();
    let hash = u64::from_str_radix(hash, 16).unwrap();
    assert!(
        log.contains(&format!("mfsc grid 16 kHz: 310 frames, fnv1a64 {hash}\n")),
        "the firmware must print the golden MFSC hash {hash}"
    );
    // One line per video frame of the 3.10 s clip, for each of the two models.
    assert_eq!(
        log.lines().filter(|l| l.starts_with("frame ")).count(),
        2 * 78
    );
    assert_eq!(
        log.lines()
            .filter(|l| l.starts_with("done: 78 frames"))
            .count(),
        2
    );
    assert!(log.contains("\nlive model \"tiny audio-only live"), "{log}");
}

#[test]
fn the_paper_preset_run_on_the_m7_expects_the_host_s_log_of_a_paper_size_model() {
    let model = paper_model();
    let m = speechface::model::Model::from_bytes(&model).unwrap();
    // The paper's sizes: 5 034 496 MACs per video frame, 4.7 MB at int8.
    assert_eq!(m.arch(), speechface::model::Arch::Multimodal);
    assert_eq!(speechface::network::macs(&m), 5_034_496);
    assert!(
        (4_500_000..5_000_000).contains(&model.len()),
        "{}",
        model.len()
    );
    // The same bytes every time (the firmware's log is compared with a snapshot of them).
    assert!(paper_model() == model);
    let blob = paper_blob(&model);
    assert_eq!(blob[..4], (model.len() as u32).to_le_bytes());
    assert!(blob[4..] == model[..]);
    let log = paper_expected_log(&model);
    assert!(log.starts_with(&format!(
        "paper-preset model \"{}\" (multimodal, int8), {} bytes, read in place from external RAM at {MODEL_AT:#x}\n",
        m.name(),
        model.len()
    )));
    assert_eq!(log.lines().filter(|l| l.starts_with("frame ")).count(), 78);
    check_file(
        &root().join("firmware-example/expected/qemu-paper.txt"),
        &log,
        "the expected log of the paper-preset run on the M7",
    );
}

#[test]
fn the_firmware_s_signed_models_are_the_shipped_ones_signed_with_the_demo_key() {
    // `firmware-example/signed/sign.sh` makes them; after regenerating the shipped models, run it.
    let dir = root().join("firmware-example/signed");
    for name in MODELS {
        let shipped = std::fs::read(root().join("models").join(name)).unwrap();
        let signed = speechface_host::convert::signing::sign(
            &shipped,
            std::path::Path::new(name),
            &dir.join("demo.secret"),
        )
        .unwrap();
        let committed = std::fs::read(dir.join(name)).unwrap();
        assert!(
            committed == signed,
            "firmware-example/signed/{name} is stale: run firmware-example/signed/sign.sh"
        );
        speechface_host::convert::signing::verify(
            &committed,
            std::path::Path::new(name),
            &dir.join("demo.public"),
        )
        .unwrap();
    }
}

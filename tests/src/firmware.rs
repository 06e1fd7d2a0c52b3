//! The host's side of the firmware example (`firmware-example/`): the phone events it streams
//! (`firmware-example/src/events.rs`, generated) and the log it must print
//! (`firmware-example/expected/qemu.txt`), both computed here with the same runtime code on the
//! same model and clip.
//!
//! Regenerate both after a deliberate change (new model, new log format):
//! `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test firmware_snapshot`; CI also writes
//! the expected log afresh (`cargo run -p speechface-tests --example firmware_expected -- FILE`)
//! and compares the QEMU run with both.

use std::fmt::Write as _;
use std::path::PathBuf;

use speechface::animator::Viewport;
use speechface::mfsc::MfscConfig;
use speechface::model::{Model, Precision};
use speechface::phones::Phone;
use speechface::rig::{Rig, RigConfig, Servo};

pub use speechface_host::convert::runtime::FrontEnd;

use crate::{fnv1a64, runtime_mfsc};

/// Samples per push, as the firmware's audio source delivers them (10 ms at 16 kHz).
pub const CHUNK: usize = 160;
/// Counts per PWM period of the firmware's (emulated) servo outputs.
pub const PWM_MAX_DUTY: u16 = 20_000;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The models the firmware includes, signed with the demo key (`firmware-example/signed/`): the
/// shipped multimodal model, then the shipped live audio-only model.
pub const MODELS: [&str; 2] = ["tiny-multimodal.sfm", "tiny-audio-live.sfm"];

/// The signed copy of `name` (one of [`MODELS`]) the firmware includes.
pub fn model_bytes(name: &str) -> Vec<u8> {
    std::fs::read(root().join("firmware-example/signed").join(name)).unwrap()
}

/// The demo public key the firmware checks the model's signature with.
pub fn public_key() -> [u8; 32] {
    speechface_host::convert::signing::read_public_key(
        &root().join("firmware-example/signed/demo.public"),
    )
    .unwrap()
}

/// The clip.
pub fn clip() -> speechface_host::io::wav::Audio {
    speechface_host::io::wav::read(&crate::data("arctic_a0009.wav")).unwrap()
}

/// The clip's phone events (phone, start time in s), as `speechface animate` pushes them.
pub fn events() -> Vec<(Phone, f64)> {
    let segs =
        speechface_host::io::labels::read_any(&crate::data("arctic_a0009_phone.lab")).unwrap();
    speechface_host::convert::runtime::events(&segs)
}

/// `firmware-example/src/events.rs`.
pub fn events_source() -> String {
    let mut s = String::new();
    writeln!(
        s,
        "//! Phone events of the bundled clip (CMU ARCTIC a0009): phone index and start time (s).\n\
         //! Generated from `tests/data/arctic_a0009_phone.lab` by `tests/src/firmware.rs`;\n\
         //! regenerate with `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test \
         firmware_snapshot`.\n\n\
         use speechface::phones::Phone;\n\n\
         /// The phone of index `i` in `speechface::phones` (a wrong index fails the build).\n\
         const fn p(i: usize) -> Phone {{\n    \
             match Phone::from_index(i) {{\n        \
                 Some(p) => p,\n        \
                 None => panic!(\"not a phone index\"),\n    \
             }}\n\
         }}\n\n\
         /// (phone, start time in seconds), in time order.\n\
         pub const EVENTS: &[(Phone, f64)] = &["
    )
    .unwrap();
    for (p, t) in events() {
        writeln!(s, "    (p({}), {t:?}), // {}", p.index(), p.name()).unwrap();
    }
    writeln!(s, "];").unwrap();
    s
}

/// `ffi/c/firmware/events.h`: the same events for the C firmware example.
pub fn events_c_source() -> String {
    let mut s = String::new();
    writeln!(
        s,
        "/* Phone events of the bundled clip (CMU ARCTIC a0009): phone index and start time (s).\n \
         * Generated from `tests/data/arctic_a0009_phone.lab` by `tests/src/firmware.rs` (the Rust\n \
         * firmware's `events.rs` holds the same); regenerate with\n \
         * `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test firmware_snapshot`. */\n\
         #ifndef SPEECHFACE_FIRMWARE_EVENTS_H\n\
         #define SPEECHFACE_FIRMWARE_EVENTS_H\n\n\
         #include <stdint.h>\n\n\
         /* (phone index as sf_phone_parse gives it, start time in seconds), in time order. */\n\
         static const struct {{\n    uint8_t phone;\n    double start;\n}} EVENTS[] = {{"
    )
    .unwrap();
    for (p, t) in events() {
        writeln!(s, "    {{{}, {t:?}}}, /* {} */", p.index(), p.name()).unwrap();
    }
    writeln!(s, "}};\n\n#endif").unwrap();
    s
}

fn precision(model: &Model<'_>) -> &'static str {
    match model.precision() {
        Precision::Int8 => "int8",
        Precision::F32 => "f32",
    }
}

/// The log the firmware prints (decoded defmt messages, one per line), less the `measure:`
/// lines, which depend on the machine: with the `f32` front-end (`expected/qemu.txt`) or, for
/// the builds with the firmware's `fixed` feature, the integer one (`expected/qemu-fixed.txt`).
pub fn expected_log(front_end: FrontEnd) -> String {
    let bytes = model_bytes(MODELS[0]);
    let model = Model::from_bytes(&bytes).unwrap();
    let audio = clip();
    let mut s = String::new();
    writeln!(
        s,
        "speechface firmware-example: model \"{}\" ({}, {}), {} bytes",
        model.name(),
        model.arch().name(),
        precision(&model),
        bytes.len()
    )
    .unwrap();
    let key = public_key();
    Model::from_bytes_signed(&bytes, &key).expect("the firmware's model is signed with its key");
    writeln!(
        s,
        "model signature: Ed25519, verified with the key starting {:x}",
        u32::from_be_bytes([key[0], key[1], key[2], key[3]])
    )
    .unwrap();
    // The firmware's own check of its kernels against the reference kernels (29 shapes of the
    // network's and the f32 front-end's, 21 of the integer front-end's).
    writeln!(s, "kernels: fast = reference on 50 cases").unwrap();
    let mfsc = runtime_mfsc(&MfscConfig::grid(16_000), audio.samples());
    writeln!(
        s,
        "mfsc grid 16 kHz: {} frames, fnv1a64 {}",
        mfsc.len(),
        fnv1a64(mfsc.iter().flatten().copied())
    )
    .unwrap();
    let fixed = fixed_mfsc(&audio);
    writeln!(
        s,
        "mfsc fixed grid 16 kHz: {} frames, fnv1a64 {}",
        fixed.len(),
        fnv1a64(fixed.iter().flatten().copied())
    )
    .unwrap();
    writeln!(
        s,
        "animator front-end: {}",
        match front_end {
            FrontEnd::F32 => "f32",
            FrontEnd::Fixed => "fixed",
        }
    )
    .unwrap();
    animation_log(&mut s, &model, &audio, front_end);
    // The live model: audio only, as from a microphone.
    let bytes = model_bytes(MODELS[1]);
    let live = Model::from_bytes(&bytes).unwrap();
    Model::from_bytes_signed(&bytes, &key)
        .expect("the firmware's live model is signed with its key");
    writeln!(
        s,
        "live model \"{}\" ({}, {}), {} bytes, signature verified",
        live.name(),
        live.arch().name(),
        precision(&live),
        bytes.len()
    )
    .unwrap();
    animation_log(&mut s, &live, &audio, front_end);
    s
}

/// Where the paper-preset run on the Cortex-M7 finds its model (the firmware's `paper` feature):
/// the AN500's 16 MiB of external RAM (QEMU's `mps.ram`), filled by QEMU's loader (`-device
/// loader,file=BLOB,addr=0x60000000`) with [`paper_blob`].
pub const MODEL_AT: u32 = 0x6000_0000;

/// The paper-preset multimodal model the M7 run animates with: the paper's layer sizes (text 3 ×
/// 1024; 64 and 128 filters; speech 2 × 1024), its GRID windows (28 audio frames, 11 phone
/// frames, 5 output frames), 18 PCA parameters, int8, with seeded stand-in weights
/// ([`FloatNet::placeholder`](speechface_host::convert::FloatNet::placeholder)): 4.7 MB, the
/// same bytes on every machine. Trained weights would cost the same instructions; no trained
/// paper-preset model is shipped.
pub fn paper_model() -> Vec<u8> {
    use speechface::model::{Arch, MfscParams, Windows};
    use speechface_host::convert::{
        Calibration, FloatNet, Layers, Meta, PipelineParts, Quant, convert,
    };
    let windows = Windows::centred(28, 11, 5, 4);
    let k = 18;
    let mfsc = MfscParams::from(MfscConfig::grid(16_000));
    let parts = PipelineParts::placeholder(mfsc, windows, k as u16);
    let net = FloatNet::placeholder(&Layers::PAPER, Arch::Multimodal, windows, 40, k, Some(1));
    // Calibration windows: phones and z-scores from the same kind of generator.
    let mut state = 7u32;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    };
    let calibration: Vec<(Vec<u8>, Vec<f32>)> = (0..32)
        .map(|_| {
            let phones = (0..windows.phones).map(|_| (next() % 41) as u8).collect();
            let audio = (0..usize::from(windows.audio) * 40)
                .map(|_| (next() >> 8) as f32 / (1 << 22) as f32 - 2.0)
                .collect();
            (phones, audio)
        })
        .collect();
    convert(
        &net,
        &parts,
        Quant::Int8,
        Some(&Calibration::Windows(&calibration)),
        &Meta {
            name: "paper-preset stand-in (seeded weights)".into(),
            provenance: "tests/src/firmware.rs paper_model: FloatNet::placeholder(PAPER, seed 1)"
                .into(),
        },
    )
    .expect("the paper-preset stand-in converts")
    .bytes
}

/// What QEMU's loader puts at [`MODEL_AT`]: the model's length (`u32`, little-endian), then the model.
pub fn paper_blob(model: &[u8]) -> Vec<u8> {
    let len = u32::try_from(model.len()).expect("a model under 4 GiB");
    let mut blob = len.to_le_bytes().to_vec();
    blob.extend_from_slice(model);
    blob
}

/// The log the firmware built with `--features paper` must print for `bytes` (the
/// [`paper_model`]), with the `f32` front-end.
pub fn paper_expected_log(bytes: &[u8]) -> String {
    let model = Model::from_bytes(bytes).unwrap();
    let mut s = String::new();
    writeln!(
        s,
        "paper-preset model \"{}\" ({}, {}), {} bytes, read in place from external RAM at {:#x}",
        model.name(),
        model.arch().name(),
        precision(&model),
        bytes.len(),
        MODEL_AT
    )
    .unwrap();
    writeln!(s, "animator front-end: f32").unwrap();
    animation_log(&mut s, &model, &clip(), FrontEnd::F32);
    s
}

/// The integer front-end's frames of the clip (`speechface::mfsc::MfscFixed`, GRID setting).
pub fn fixed_mfsc(audio: &speechface_host::io::wav::Audio) -> Vec<Vec<f32>> {
    let speechface_host::io::wav::Pcm::I16(samples) = &audio.pcm else {
        panic!("the firmware's clip is 16-bit");
    };
    let mut m = speechface::mfsc::MfscFixed::<512>::new(&MfscConfig::grid(16_000)).unwrap();
    let mut out = Vec::new();
    m.push_i16(samples, |f| out.push(f.bands.to_vec()));
    m.finish(|f| out.push(f.bands.to_vec()));
    out
}

/// The animator's lines for `model` on the clip: its requirements, each frame's hashes and servo
/// duties, and the total (phone events pushed when the model reads phones).
fn animation_log(
    s: &mut String,
    model: &Model<'_>,
    audio: &speechface_host::io::wav::Audio,
    front_end: FrontEnd,
) {
    let req = speechface_host::convert::runtime::requirements(model).unwrap();
    writeln!(
        s,
        "animator: workspace {} B, lookahead {} frames ({} samples)",
        req.workspace_bytes(),
        req.lookahead_frames,
        req.lookahead_samples
    )
    .unwrap();
    let events = if model.arch().uses_phones() {
        events()
    } else {
        Vec::new()
    };
    let frames = speechface_host::convert::runtime::animate_front(
        front_end,
        model,
        audio,
        &events,
        Viewport::IDENTITY,
        CHUNK,
        |_| {},
    )
    .unwrap();
    let mut rig = Rig::new(RigConfig::default());
    let mut all = Vec::new();
    for f in &frames {
        let out = rig.update(&f.landmarks);
        let duty = |x| Servo::STANDARD.duty(x, PWM_MAX_DUTY);
        let lm: Vec<f32> = f.landmarks.iter().flatten().copied().collect();
        writeln!(
            s,
            "frame {} pca {} landmarks {} duty {} {} {}",
            f.index,
            fnv1a64(f.pca.iter().copied()),
            fnv1a64(lm.iter().copied()),
            duty(out.jaw),
            duty(out.width),
            duty(out.corners)
        )
        .unwrap();
        all.extend(f.pca.iter().copied());
        all.extend(lm);
    }
    writeln!(s, "done: {} frames, fnv1a64 {}", frames.len(), fnv1a64(all)).unwrap();
}

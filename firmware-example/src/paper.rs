//! The paper-preset multimodal model on the Cortex-M7 (the `paper` feature, QEMU `mps2-an500`):
//! 4.7 MB of int8 weights, more than the board model's 4 MiB of code memory holds beside the
//! firmware, so the model is not linked in: QEMU's loader puts it in the board's 16 MiB of external RAM
//! (`-device loader,file=BLOB,addr=0x60000000`, `check.sh` writes BLOB with the tests crate's
//! `firmware_paper` example) and the firmware reads it there, in place, as a real board reads a
//! model from memory-mapped QSPI flash or external RAM. Then it animates the bundled clip with
//! its phone events, as the tiny model's run does, and counts the instructions per video frame.

use speechface::model::Model;

use crate::count::Counter;
use crate::{Anim, FRONT_NAME, Failure, animate, clip_for, precision, with_workspace};

/// Where the model lies: the AN500's 16 MiB of external RAM (QEMU's `mps.ram`), its length
/// (`u32`, little-endian) first.
const MODEL_AT: usize = 0x6000_0000;
/// Bytes of that RAM.
const RAM_BYTES: usize = 16 << 20;

/// The model bytes in external RAM (an error if none were loaded: the length word reads 0, or more
/// than the region holds).
fn loaded_model() -> Result<&'static [u8], Failure> {
    // SAFETY: the board maps RAM_BYTES of RAM at MODEL_AT, readable at any time; nothing in the
    // firmware writes it.
    let len = unsafe { core::ptr::read_volatile(MODEL_AT as *const u32) } as usize;
    if len == 0 || len > RAM_BYTES - 4 {
        return Err(Failure::NoModel { len });
    }
    // SAFETY: `len` bytes after the length word lie inside that RAM (checked above), are
    // initialised (it is RAM) and are never written while the slice lives.
    Ok(unsafe { core::slice::from_raw_parts((MODEL_AT + 4) as *const u8, len) })
}

/// Loads the model from external RAM, checks it (format and CRC, as for any model), and animates the
/// clip with it.
pub fn run() -> Result<(), Failure> {
    let counter = Counter::start().ok_or(Failure::Peripherals)?;
    let bytes = loaded_model()?;
    let t = counter.now();
    let model = Model::from_bytes(bytes)?;
    let load = counter.since(t);
    defmt::println!(
        "paper-preset model \"{=str}\" ({=str}, {=str}), {=usize} bytes, read in place from external RAM at {=usize:#x}",
        model.name(),
        model.arch().name(),
        precision(&model),
        bytes.len(),
        MODEL_AT
    );
    defmt::println!(
        "measure: paper model check and load {=u64} instructions",
        load
    );
    let wav = clip_for(&model)?;
    defmt::println!("animator front-end: {=str}", FRONT_NAME);
    with_workspace(|workspace| {
        let workspace = workspace.ok_or(Failure::Workspace {
            needed: Anim::requirements(&model).workspace_words,
            have: 0,
        })?;
        animate(&model, "paper ", wav, &mut workspace[..], &counter)
    })
}

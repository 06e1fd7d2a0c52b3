//! speechface on a Cortex-M4F: the shipped tiny multimodal model, included from flash, turns a
//! bundled clip (CMU ARCTIC a0009 and its phone events) into landmark frames and servo duties,
//! streamed through the runtime's `Animator` in 10 ms chunks as a microphone would deliver them.
//!
//! Runs in QEMU (`cargo run --release`, board model `mps2-an386`); logs with `defmt` over
//! semihosting. Every line it prints except `measure:` lines is compared, in CI, with what the
//! host runtime computes for the same model and clip (`expected/qemu.txt`).
//!
//! Porting to a board: implement [`clip::AudioSource`] for its I2S/ADC driver, pass its PWM
//! channels (any `embedded_hal::pwm::SetDutyCycle`) to [`actuators::Actuators`], put its memory
//! in `memory.x`, and swap `defmt-semihosting` for `defmt-rtt` (see README).
#![no_std]
#![no_main]

mod actuators;
mod clip;
mod events;
mod stack;

use cortex_m_rt::entry;
use defmt_semihosting as _;
use speechface::animator::{AnimFrame, Animator};
use speechface::mfsc::{Mfsc, MfscConfig};
use speechface::model::{Model, Precision};
use speechface::phones::Phone;
use speechface::rig::{Rig, RigConfig, Servo};

use actuators::{Actuators, PwmFailed, RecordingPwm};
use clip::{AudioSource, ClipSource, Wav, WavError};

/// The shipped model: borrowed in place from flash, never copied to RAM.
static MODEL: &[u8] = include_bytes!("../../models/tiny-multimodal.sfm");
/// The bundled clip: CMU ARCTIC a0009, 16 kHz mono 16-bit.
static CLIP: &[u8] = include_bytes!("../../tests/data/arctic_a0009.wav");

/// FFT length of the model's front-end (512 at 16 kHz).
const FFT: usize = 512;
/// Samples per push: 10 ms at 16 kHz.
const CHUNK: usize = 160;
/// Counts per PWM period of the servo channels.
const PWM_MAX: u16 = 20_000;
/// Animator workspace, `u32` words (the tiny multimodal model needs 2 699).
const WORKSPACE_WORDS: usize = 2_752;

/// Why the firmware stopped.
#[derive(defmt::Format)]
enum Failure {
    Runtime(speechface::Error),
    Clip(WavError),
    Rate { clip: u32, model: u32 },
    Workspace { needed: usize, have: usize },
    Phone(u8),
    Pwm(PwmFailed),
}

impl From<speechface::Error> for Failure {
    fn from(e: speechface::Error) -> Self {
        Failure::Runtime(e)
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a over the little-endian bytes of `values` (the host's `fnv1a64`).
fn fnv(h: &mut u64, values: impl IntoIterator<Item = f32>) {
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            *h ^= u64::from(b);
            *h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

#[entry]
fn main() -> ! {
    stack::paint();
    let code = match run() {
        Ok(()) => 0,
        Err(e) => {
            defmt::error!("failed: {}", e);
            1
        }
    };
    defmt::println!(
        "measure: stack high-water {=usize} B of {=usize} B",
        stack::high_water(),
        stack::size()
    );
    semihosting::process::exit(code)
}

fn run() -> Result<(), Failure> {
    let model = Model::from_bytes(MODEL)?;
    let precision = match model.precision() {
        Precision::Int8 => "int8",
        Precision::F32 => "f32",
    };
    defmt::println!(
        "speechface firmware-example: model \"{=str}\" ({=str}, {=str}), {=usize} bytes",
        model.name(),
        model.arch().name(),
        precision,
        MODEL.len()
    );
    let wav = Wav::parse(CLIP).map_err(Failure::Clip)?;
    let rate = model.mfsc_config().sample_rate;
    if wav.sample_rate != rate {
        return Err(Failure::Rate {
            clip: wav.sample_rate,
            model: rate,
        });
    }
    mfsc_check(wav)?;
    animate(&model, wav)
}

/// The front-end alone over the clip: its frames hashed, to compare with the host's golden bits
/// (`tests/data/mfsc_bits_a0009_grid.txt`).
#[inline(never)]
fn mfsc_check(wav: Wav<'_>) -> Result<(), Failure> {
    let mut slot = None;
    let mfsc = Mfsc::<FFT>::new_in(&mut slot, &MfscConfig::grid(16_000))?;
    let (mut hash, mut frames) = (FNV_OFFSET, 0u32);
    let mut on_frame = |f: speechface::mfsc::Frame<'_>| {
        frames += 1;
        fnv(&mut hash, f.bands.iter().copied());
    };
    let mut source = ClipSource::new(wav);
    let mut buf = [0i16; CHUNK];
    loop {
        let Ok(n) = source.read(&mut buf);
        if n == 0 {
            break;
        }
        mfsc.push_i16(&buf[..n], &mut on_frame);
    }
    mfsc.finish(&mut on_frame);
    defmt::println!(
        "mfsc grid 16 kHz: {=u32} frames, fnv1a64 {=u64}",
        frames,
        hash
    );
    Ok(())
}

/// The clip through the animator, phone events pushed before the audio that reaches them; each
/// frame's PCA parameters and landmarks hashed, and the servo duties the rig sets.
#[inline(never)]
fn animate(model: &Model<'_>, wav: Wav<'_>) -> Result<(), Failure> {
    let req = Animator::<FFT>::requirements(model);
    defmt::println!(
        "animator: workspace {=usize} B, lookahead {=u32} frames ({=u32} samples)",
        req.workspace_bytes(),
        req.lookahead_frames,
        req.lookahead_samples
    );
    // Its own size depends on the target's pointer width: not compared with the host's.
    defmt::println!("measure: animator state {=usize} B", req.state_bytes);
    let workspace = cortex_m::singleton!(: [u32; WORKSPACE_WORDS] = [0; WORKSPACE_WORDS]).ok_or(
        Failure::Workspace {
            needed: req.workspace_words,
            have: 0,
        },
    )?;
    if req.workspace_words > workspace.len() {
        return Err(Failure::Workspace {
            needed: req.workspace_words,
            have: workspace.len(),
        });
    }
    let mut slot = None;
    let anim = Animator::<FFT>::new_in(&mut slot, model, &mut workspace[..])?;
    let mut rig = Rig::new(RigConfig::default());
    let mut servos = Actuators {
        jaw: RecordingPwm::new(PWM_MAX),
        width: RecordingPwm::new(PWM_MAX),
        corners: RecordingPwm::new(PWM_MAX),
        servo: Servo::STANDARD,
    };
    let (mut all, mut count, mut pwm) = (FNV_OFFSET, 0u32, Ok(()));
    let mut on_frame = |f: &AnimFrame<'_>| {
        let (mut pca, mut lm) = (FNV_OFFSET, FNV_OFFSET);
        let points = f.landmarks.iter().flatten().copied();
        fnv(&mut pca, f.pca.iter().copied());
        fnv(&mut lm, points.clone());
        fnv(&mut all, f.pca.iter().copied());
        fnv(&mut all, points);
        count += 1;
        match servos.apply(rig.update(f.landmarks)) {
            Ok([jaw, width, corners]) => defmt::println!(
                "frame {=u64} pca {=u64} landmarks {=u64} duty {=u16} {=u16} {=u16}",
                f.index,
                pca,
                lm,
                jaw,
                width,
                corners
            ),
            Err(e) => pwm = Err(Failure::Pwm(e)),
        }
    };
    let rate = f64::from(wav.sample_rate);
    let mut events = events::EVENTS.iter().peekable();
    let mut source = ClipSource::new(wav);
    let mut buf = [0i16; CHUNK];
    let mut pushed = 0usize;
    loop {
        let Ok(n) = source.read(&mut buf);
        if n == 0 {
            break;
        }
        while let Some(&&(p, start)) = events.peek() {
            if start * rate > (pushed + n) as f64 {
                break;
            }
            anim.push_phone(
                Phone::from_index(usize::from(p)).ok_or(Failure::Phone(p))?,
                start,
            )?;
            events.next();
        }
        anim.push_i16(&buf[..n], &mut on_frame);
        pushed += n;
    }
    for &(p, start) in events {
        anim.push_phone(
            Phone::from_index(usize::from(p)).ok_or(Failure::Phone(p))?,
            start,
        )?;
    }
    anim.finish(&mut on_frame);
    pwm?;
    defmt::println!("done: {=u32} frames, fnv1a64 {=u64}", count, all);
    Ok(())
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    defmt::error!("panic");
    semihosting::process::exit(101)
}

#[cortex_m_rt::exception]
unsafe fn HardFault(frame: &cortex_m_rt::ExceptionFrame) -> ! {
    defmt::error!("hard fault at pc {=u32:#x}", frame.pc());
    semihosting::process::exit(102)
}

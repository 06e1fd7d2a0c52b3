//! The C API called as C calls it (raw pointers, caller memory, status codes), against the
//! runtime called from Rust: the same frames bit for bit, and every misuse answered with its
//! status, never a crash.

use std::ffi::{CStr, c_void};
use std::mem::MaybeUninit;
use std::path::PathBuf;
use std::ptr::{null, null_mut};

use speechface::animator::{Animator, Viewport};
use speechface::blendshapes::BlendshapeConfig;
use speechface::mfsc::{FrontEnd, Mfsc, MfscFixed};
use speechface::model::Model;
use speechface::phones::Phone;
use speechface::rig::{Rig, RigConfig, Servo};
use speechface::visemes::LipVisemes;
use speechface_ffi::*;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn model_file(name: &str) -> Vec<u8> {
    std::fs::read(root().join("models").join(name)).unwrap()
}

/// The bundled clip's 16-bit samples (a canonical 44-byte-header WAV).
fn clip() -> Vec<i16> {
    let bytes = std::fs::read(root().join("host-tools/assets/arctic_a0009.wav")).unwrap();
    let data = bytes.windows(4).position(|w| w == b"data").unwrap() + 8;
    bytes[data..]
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect()
}

/// The clip's phone events (phone index, start in s): the firmware example's generated table
/// (`firmware-example/src/events.rs`, made by the tests crate as `speechface animate` pushes
/// them).
fn events() -> Vec<(u32, f64)> {
    let text = std::fs::read_to_string(root().join("firmware-example/src/events.rs")).unwrap();
    // Lines `(p(INDEX), START), // name`.
    let events: Vec<(u32, f64)> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("(p("))
        .filter_map(|l| l.split_once("), "))
        .map(|(p, rest)| {
            let t = rest.split_once("),").unwrap().0;
            (p.parse().unwrap(), t.parse().unwrap())
        })
        .collect();
    assert!(events.len() > 20);
    events
}

fn zeroed<T>() -> T {
    // SAFETY: the handles are plain integers; all-zero is a valid (untagged) value.
    unsafe { MaybeUninit::zeroed().assume_init() }
}

fn open(bytes: &[u8]) -> Box<SfModel> {
    let mut m: Box<SfModel> = Box::new(zeroed());
    let s = unsafe { sf_model_open(bytes.as_ptr(), bytes.len(), &mut *m) };
    assert_eq!(s, SfStatus::SF_OK as i32, "{}", message(s));
    m
}

fn message(status: i32) -> String {
    unsafe { CStr::from_ptr(sf_status_message(status)) }
        .to_str()
        .unwrap()
        .to_owned()
}

const F32: u32 = SfFrontEnd::SF_FRONT_END_F32 as u32;
const FIXED: u32 = SfFrontEnd::SF_FRONT_END_FIXED as u32;

fn requirements(m: &SfModel) -> SfRequirements {
    requirements_for(m, F32)
}

fn requirements_for(m: &SfModel, front_end: u32) -> SfRequirements {
    let mut r: SfRequirements = zeroed();
    assert_eq!(unsafe { sf_animator_requirements(m, front_end, &mut r) }, 0);
    r
}

/// Memory for an animator: 8-aligned words.
fn memory(r: &SfRequirements) -> Vec<u64> {
    assert!(r.memory_align <= 8);
    vec![0u64; r.memory_bytes.div_ceil(8)]
}

fn init(mem: &mut [u64], m: &SfModel) -> *mut SfAnimator {
    init_for(mem, m, F32)
}

fn init_for(mem: &mut [u64], m: &SfModel, front_end: u32) -> *mut SfAnimator {
    let mut a = null_mut();
    let s =
        unsafe { sf_animator_init(mem.as_mut_ptr().cast(), mem.len() * 8, m, front_end, &mut a) };
    assert_eq!(s, 0, "{}", message(s));
    assert!(!a.is_null());
    a
}

/// A frame as the callback saw it: index, time, phone, PCA, landmarks.
type Got = (u64, f64, u32, Vec<f32>, [[f32; 2]; 36]);

/// What the C callback collects: index, time, phone, PCA and landmarks of each frame, and
/// the blendshapes and visemes computed from it through the C API.
#[derive(Default)]
struct Collected {
    frames: Vec<Got>,
    blendshapes: Vec<[f32; 16]>,
    visemes: Vec<[f32; 15]>,
    duties: Vec<SfRigOutput>,
    lip: Option<Box<SfVisemes>>,
    rig: Option<Box<SfRig>>,
}

unsafe extern "C" fn collect(user: *mut c_void, frame: *const SfFrame) {
    let c = unsafe { &mut *user.cast::<Collected>() };
    let f = unsafe { &*frame };
    let pca = unsafe { std::slice::from_raw_parts(f.pca, f.pca_len as usize) }.to_vec();
    c.frames.push((f.index, f.time, f.phone, pca, f.landmarks));
    let mut b = [0f32; 16];
    assert_eq!(unsafe { sf_blendshapes(f, b.as_mut_ptr()) }, 0);
    c.blendshapes.push(b);
    if let Some(lip) = c.lip.as_deref_mut() {
        let mut v = [0f32; 15];
        assert_eq!(unsafe { sf_visemes_push(lip, f, v.as_mut_ptr()) }, 0);
        c.visemes.push(v);
    }
    if let Some(rig) = c.rig.as_deref_mut() {
        let mut out = SfRigOutput {
            jaw: 0,
            width: 0,
            corners: 0,
        };
        assert_eq!(unsafe { sf_rig_update(rig, f, &mut out) }, 0);
        c.duties.push(out);
    }
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The C API and the runtime on one model, the clip in `chunk`-sample pushes, phones pushed
/// ahead of the audio when the model reads them.
fn same_frames<F: FrontEnd>(name: &str, chunk: usize, front_end: u32) {
    let bytes = model_file(name);
    let m = open(&bytes);
    let mut info: SfModelInfo = zeroed();
    assert_eq!(unsafe { sf_model_get_info(&*m, &mut info) }, 0);
    let model = Model::from_bytes(&bytes).unwrap();
    let name_bytes = unsafe { std::slice::from_raw_parts(info.name.cast::<u8>(), info.name_len) };
    assert_eq!(name_bytes, model.name().as_bytes());
    assert_eq!(info.sample_rate, 16_000);
    assert_eq!(info.fft_len, 512);
    assert_eq!(info.reads_phones, model.arch().uses_phones());
    assert_eq!(info.components as usize, model.dims().components);

    let r = requirements_for(&m, front_end);
    let rust = Animator::<512, F>::requirements(&model);
    assert_eq!(r.workspace_bytes, rust.workspace_bytes());
    assert_eq!(r.lookahead_samples, rust.lookahead_samples);
    assert!(r.memory_bytes >= r.workspace_bytes + rust.state_bytes);
    let mut mem = memory(&r);
    let a = init_for(&mut mem, &m, front_end);

    let mut c = Collected {
        lip: Some(Box::new(zeroed())),
        rig: Some(Box::new(zeroed())),
        ..Default::default()
    };
    assert_eq!(
        unsafe { sf_visemes_init(c.lip.as_deref_mut().unwrap(), f64::from(info.fps)) },
        0
    );
    assert_eq!(
        unsafe { sf_rig_init(c.rig.as_deref_mut().unwrap(), null()) },
        0
    );

    // The runtime from Rust, the same way.
    let mut ws = vec![0u32; rust.workspace_words];
    let mut anim = Animator::<512, F>::new(&model, &mut ws).unwrap();
    let mut want = Vec::new();
    let mut lip = LipVisemes::new(BlendshapeConfig::DEFAULT, f64::from(info.fps));
    let mut rig = Rig::new(RigConfig::default());

    let audio = clip();
    let events = if info.reads_phones {
        events()
    } else {
        Vec::new()
    };
    let mut record = |f: &speechface::animator::AnimFrame<'_>| {
        want.push((
            f.index,
            f.pca.to_vec(),
            *f.landmarks,
            f.blendshapes(&BlendshapeConfig::DEFAULT),
            f.visemes(&mut lip),
            rig.update(f.landmarks),
            f.phone.index() as u32,
        ))
    };
    let mut next = 0;
    let user = (&raw mut c).cast::<c_void>();
    let mut counted = 0;
    for (i, part) in audio.chunks(chunk).enumerate() {
        // Phones that start before the end of this chunk go in first.
        let end = ((i + 1) * chunk) as f64 / 16_000.0;
        while next < events.len() && events[next].1 < end + 0.5 {
            let (p, t) = events[next];
            assert_eq!(unsafe { sf_animator_push_phone(a, p, t) }, 0);
            anim.push_phone(Phone::from_index(p as usize).unwrap(), t)
                .unwrap();
            next += 1;
        }
        let n = unsafe { sf_animator_push_i16(a, part.as_ptr(), part.len(), Some(collect), user) };
        assert!(n >= 0, "{}", message(n));
        counted += n as usize;
        anim.push_i16(part, &mut record);
    }
    let n = unsafe { sf_animator_finish(a, Some(collect), user) };
    counted += n as usize;
    anim.finish(&mut record);
    assert_eq!(counted, c.frames.len());
    assert_eq!(c.frames.len(), want.len());
    assert_eq!(want.len(), 78);
    for (i, (got, w)) in c.frames.iter().zip(&want).enumerate() {
        assert_eq!(got.0, w.0);
        assert_eq!(got.2, w.6, "phone of frame {i}");
        assert_eq!(bits(&got.3), bits(&w.1), "pca of frame {i}");
        assert_eq!(
            bits(got.4.as_flattened()),
            bits(w.2.as_flattened()),
            "landmarks of frame {i}"
        );
        assert_eq!(bits(&c.blendshapes[i]), bits(&w.3), "blendshapes {i}");
        assert_eq!(bits(&c.visemes[i]), bits(&w.4), "visemes {i}");
        let d = c.duties[i];
        assert_eq!(
            (d.jaw, d.width, d.corners),
            (w.5.jaw, w.5.width, w.5.corners)
        );
    }
    if info.reads_phones {
        assert!(c.frames.iter().any(|f| f.2 != Phone::SIL.index() as u32));
    }
}

#[test]
fn an_audio_model_gives_the_runtime_s_frames_bit_for_bit() {
    same_frames::<Mfsc<512>>("tiny-audio.sfm", 160, F32);
    same_frames::<Mfsc<512>>("tiny-audio-live.sfm", 37, F32);
}

#[test]
fn the_integer_front_end_gives_the_runtime_s_frames_bit_for_bit() {
    same_frames::<MfscFixed<512>>("tiny-audio-live.sfm", 160, FIXED);
    same_frames::<MfscFixed<512>>("tiny-multimodal.sfm", 37, FIXED);
    // Its requirements are its own; a front-end that is none is refused.
    let bytes = model_file("tiny-audio.sfm");
    let m = open(&bytes);
    let model = Model::from_bytes(&bytes).unwrap();
    let fixed = requirements_for(&m, FIXED);
    let rust = Animator::<512, MfscFixed<512>>::requirements(&model);
    assert!(fixed.memory_bytes >= rust.workspace_bytes() + rust.state_bytes);
    assert_ne!(fixed.memory_bytes, requirements(&m).memory_bytes);
    let mut r: SfRequirements = zeroed();
    assert_eq!(
        unsafe { sf_animator_requirements(&*m, 2, &mut r) },
        SfStatus::SF_ERR_INVALID_ARGUMENT as i32
    );
    let mut mem = memory(&fixed);
    let mut a = null_mut();
    let s = unsafe { sf_animator_init(mem.as_mut_ptr().cast(), mem.len() * 8, &*m, 7, &mut a) };
    assert_eq!(s, SfStatus::SF_ERR_INVALID_ARGUMENT as i32);
}

#[test]
fn a_multimodal_model_with_phone_events_gives_the_runtime_s_frames() {
    same_frames::<Mfsc<512>>("tiny-multimodal.sfm", 160, F32);
}

#[test]
fn finish_starts_afresh_and_a_second_signal_repeats_the_first() {
    let bytes = model_file("tiny-audio-live.sfm");
    let m = open(&bytes);
    let mut mem = memory(&requirements(&m));
    let a = init(&mut mem, &m);
    let audio = clip();
    let run = || {
        let mut c = Collected::default();
        let user = (&raw mut c).cast::<c_void>();
        unsafe {
            sf_animator_push_i16(a, audio.as_ptr(), audio.len(), Some(collect), user);
            sf_animator_finish(a, Some(collect), user);
        }
        c.frames
    };
    let first = run();
    let second = run();
    assert_eq!(first.len(), 78);
    assert!(
        first
            .iter()
            .zip(&second)
            .all(|(a, b)| bits(&a.3) == bits(&b.3))
    );
    // No callback: frames are counted only.
    let n = unsafe { sf_animator_push_i16(a, audio.as_ptr(), audio.len(), None, null_mut()) };
    assert!(n > 70, "{n}");
    assert_eq!(unsafe { sf_animator_reset(a) }, 0);
}

#[test]
fn the_viewport_places_the_landmarks_and_bad_viewports_are_refused() {
    let bytes = model_file("tiny-audio.sfm");
    let m = open(&bytes);
    let mut mem = memory(&requirements(&m));
    let a = init(&mut mem, &m);
    for (scale, x, y) in [
        (0.0, 0.0, 0.0),
        (-1.0, 0.0, 0.0),
        (f32::NAN, 0.0, 0.0),
        (1.0, f32::INFINITY, 0.0),
    ] {
        assert_eq!(
            unsafe { sf_animator_set_viewport(a, scale, x, y) },
            SfStatus::SF_ERR_INVALID_ARGUMENT as i32
        );
    }
    assert_eq!(unsafe { sf_animator_set_viewport(a, 2.0, 10.0, 20.0) }, 0);
    let audio = clip();
    let mut c = Collected::default();
    let user = (&raw mut c).cast::<c_void>();
    unsafe { sf_animator_push_i16(a, audio.as_ptr(), audio.len(), Some(collect), user) };
    let model = Model::from_bytes(&bytes).unwrap();
    let mut ws = vec![0u32; Animator::<512>::requirements(&model).workspace_words];
    let mut anim = Animator::<512>::new(&model, &mut ws).unwrap();
    anim.set_viewport(Viewport {
        scale: 2.0,
        x: 10.0,
        y: 20.0,
    });
    let mut want = Vec::new();
    anim.push_i16(&audio, |f| want.push(*f.landmarks));
    assert!(!want.is_empty());
    for (g, w) in c.frames.iter().zip(&want) {
        assert_eq!(bits(g.4.as_flattened()), bits(w.as_flattened()));
    }
}

#[test]
fn every_model_error_has_its_status() {
    let good = model_file("tiny-audio.sfm");
    let try_open = |bytes: &[u8]| {
        let mut m: SfModel = zeroed();
        unsafe { sf_model_open(bytes.as_ptr(), bytes.len(), &mut m) }
    };
    assert_eq!(try_open(&[]), SfStatus::SF_ERR_MODEL_TRUNCATED as i32);
    assert_eq!(
        try_open(b"RIFF0000WAVEfmt "),
        SfStatus::SF_ERR_MODEL_BAD_MAGIC as i32
    );
    assert_eq!(
        try_open(&good[..good.len() / 2]),
        SfStatus::SF_ERR_MODEL_TRUNCATED as i32
    );
    let mut flipped = good.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 1;
    assert_eq!(try_open(&flipped), SfStatus::SF_ERR_MODEL_CHECKSUM as i32);
    let mut newer = good.clone();
    newer[4] = 99;
    assert_eq!(try_open(&newer), SfStatus::SF_ERR_MODEL_VERSION as i32);
    // Null pointers.
    let mut m: SfModel = zeroed();
    assert_eq!(
        unsafe { sf_model_open(null(), 10, &mut m) },
        SfStatus::SF_ERR_NULL_POINTER as i32
    );
    assert_eq!(
        unsafe { sf_model_open(good.as_ptr(), good.len(), null_mut()) },
        SfStatus::SF_ERR_NULL_POINTER as i32
    );
    // A model never opened.
    let mut info: SfModelInfo = zeroed();
    assert_eq!(
        unsafe { sf_model_get_info(&m, &mut info) },
        SfStatus::SF_ERR_NOT_INITIALISED as i32
    );
    let mut r: SfRequirements = zeroed();
    assert_eq!(
        unsafe { sf_animator_requirements(&m, F32, &mut r) },
        SfStatus::SF_ERR_NOT_INITIALISED as i32
    );
    assert_eq!(
        unsafe { sf_animator_requirements(null(), F32, &mut r) },
        SfStatus::SF_ERR_NULL_POINTER as i32
    );
}

#[test]
fn signed_models_open_only_with_their_key() {
    let signed = std::fs::read(root().join("firmware-example/signed/tiny-audio-live.sfm")).unwrap();
    let text = std::fs::read_to_string(root().join("firmware-example/signed/demo.public")).unwrap();
    let hex = text.trim();
    let key: Vec<u8> = (0..32)
        .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap())
        .collect();
    let mut m: SfModel = zeroed();
    let open_signed = |bytes: &[u8], key: &[u8], m: &mut SfModel| unsafe {
        sf_model_open_signed(bytes.as_ptr(), bytes.len(), key.as_ptr(), m)
    };
    assert_eq!(open_signed(&signed, &key, &mut m), 0);
    let mut other = key.clone();
    other[0] ^= 1;
    assert_eq!(
        open_signed(&signed, &other, &mut m),
        SfStatus::SF_ERR_MODEL_SIGNATURE as i32
    );
    let unsigned = model_file("tiny-audio-live.sfm");
    assert_eq!(
        open_signed(&unsigned, &key, &mut m),
        SfStatus::SF_ERR_MODEL_UNSIGNED as i32
    );
    assert_eq!(
        unsafe { sf_model_open_signed(signed.as_ptr(), signed.len(), null(), &mut m) },
        SfStatus::SF_ERR_NULL_POINTER as i32
    );
}

#[test]
fn animator_memory_that_is_short_misaligned_or_foreign_is_refused() {
    let bytes = model_file("tiny-audio.sfm");
    let m = open(&bytes);
    let r = requirements(&m);
    assert_eq!(r.memory_align, 8);
    let mut mem = memory(&r);
    let mut a = null_mut();
    let base = mem.as_mut_ptr().cast::<u8>();
    let s = unsafe { sf_animator_init(base.cast(), r.memory_bytes - 1, &*m, F32, &mut a) };
    assert_eq!(s, SfStatus::SF_ERR_MEMORY_TOO_SMALL as i32);
    let s = unsafe { sf_animator_init(base.add(4).cast(), r.memory_bytes, &*m, F32, &mut a) };
    assert_eq!(s, SfStatus::SF_ERR_MEMORY_MISALIGNED as i32);
    let s = unsafe { sf_animator_init(null_mut(), r.memory_bytes, &*m, F32, &mut a) };
    assert_eq!(s, SfStatus::SF_ERR_NULL_POINTER as i32);
    assert!(a.is_null(), "no animator is handed out after a refusal");
    // Memory an animator was never built in, and a null animator.
    let mut blank = memory(&r);
    let foreign = blank.as_mut_ptr().cast::<SfAnimator>();
    let samples = [0i16; 160];
    for anim in [foreign, null_mut()] {
        let want = if anim.is_null() {
            SfStatus::SF_ERR_NULL_POINTER
        } else {
            SfStatus::SF_ERR_NOT_INITIALISED
        } as i32;
        unsafe {
            assert_eq!(
                sf_animator_push_i16(anim, samples.as_ptr(), 160, None, null_mut()),
                want
            );
            assert_eq!(
                sf_animator_push_f32(anim, null(), 0, None, null_mut()),
                want
            );
            assert_eq!(sf_animator_finish(anim, None, null_mut()), want);
            assert_eq!(sf_animator_push_phone(anim, 1, 0.0), want);
            assert_eq!(sf_animator_reset(anim), want);
            assert_eq!(sf_animator_set_viewport(anim, 1.0, 0.0, 0.0), want);
        }
    }
    // Samples: null with a count is refused; null with none is an empty push.
    let a = init(&mut mem, &m);
    unsafe {
        assert_eq!(
            sf_animator_push_i16(a, null(), 5, None, null_mut()),
            SfStatus::SF_ERR_NULL_POINTER as i32
        );
        assert_eq!(sf_animator_push_i16(a, null(), 0, None, null_mut()), 0);
        // Hostile floats are repaired, never NaN out.
        let hostile = [f32::NAN, f32::INFINITY, -1e30, 3.0, f32::MIN_POSITIVE];
        let mut c = Collected::default();
        let user = (&raw mut c).cast::<c_void>();
        for _ in 0..2000 {
            sf_animator_push_f32(a, hostile.as_ptr(), hostile.len(), Some(collect), user);
        }
        sf_animator_finish(a, Some(collect), user);
        assert!(!c.frames.is_empty());
        assert!(
            c.frames
                .iter()
                .all(|f| f.4.as_flattened().iter().all(|v| v.is_finite()))
        );
    }
}

#[test]
fn phone_events_out_of_order_late_or_unknown_are_refused() {
    let bytes = model_file("tiny-multimodal.sfm");
    let m = open(&bytes);
    let mut mem = memory(&requirements(&m));
    let a = init(&mut mem, &m);
    unsafe {
        assert_eq!(
            sf_animator_push_phone(a, SF_PHONES, 0.0),
            SfStatus::SF_ERR_UNKNOWN_PHONE as i32
        );
        assert_eq!(
            sf_animator_push_phone(a, u32::MAX, 0.0),
            SfStatus::SF_ERR_UNKNOWN_PHONE as i32
        );
        for t in [f64::NAN, -1.0, f64::INFINITY, 2e9] {
            assert_eq!(
                sf_animator_push_phone(a, 1, t),
                SfStatus::SF_ERR_INVALID_TIME as i32
            );
        }
        assert_eq!(sf_animator_push_phone(a, 1, 0.5), 0);
        assert_eq!(
            sf_animator_push_phone(a, 2, 0.4),
            SfStatus::SF_ERR_PHONE_OUT_OF_ORDER as i32
        );
        let silence = [0i16; 16_000];
        sf_animator_push_i16(a, silence.as_ptr(), silence.len(), None, null_mut());
        assert_eq!(
            sf_animator_push_phone(a, 2, 0.6),
            SfStatus::SF_ERR_PHONE_TOO_LATE as i32
        );
        sf_animator_reset(a);
        let mut full = 0;
        for i in 0..100 {
            let s = sf_animator_push_phone(a, 1, f64::from(i));
            if s != 0 {
                assert_eq!(s, SfStatus::SF_ERR_PHONE_QUEUE_FULL as i32);
                full += 1;
            }
        }
        assert!(full > 0);
    }
}

#[test]
fn names_and_phones_round_trip() {
    let mut buf = [0 as std::ffi::c_char; 32];
    for i in 0..SF_PHONES {
        let n = unsafe { sf_phone_name(i, buf.as_mut_ptr(), buf.len()) };
        assert!(n > 0);
        let name = unsafe { CStr::from_ptr(buf.as_ptr()) }
            .to_str()
            .unwrap()
            .to_owned();
        assert_eq!(name.len(), n as usize);
        assert_eq!(name, Phone::from_index(i as usize).unwrap().name());
        let upper = name.to_ascii_uppercase();
        assert_eq!(
            unsafe { sf_phone_parse(upper.as_ptr().cast(), upper.len()) },
            i as i32
        );
    }
    assert_eq!(
        unsafe { sf_phone_parse(c"sil".as_ptr(), 3) },
        SF_PHONE_SIL as i32
    );
    for bad in ["", "xx", "aa1", "\u{e9}"] {
        assert_eq!(
            unsafe { sf_phone_parse(bad.as_ptr().cast(), bad.len()) },
            SfStatus::SF_ERR_UNKNOWN_PHONE as i32,
            "{bad:?}"
        );
    }
    let mut tiny = [0 as std::ffi::c_char; 2];
    assert_eq!(
        unsafe { sf_phone_name(SF_PHONE_SIL, tiny.as_mut_ptr(), tiny.len()) },
        SfStatus::SF_ERR_INVALID_ARGUMENT as i32
    );
    assert_eq!(
        unsafe { sf_phone_name(SF_PHONE_SIL, null_mut(), 8) },
        SfStatus::SF_ERR_NULL_POINTER as i32
    );
    assert_eq!(
        unsafe { sf_phone_name(41, buf.as_mut_ptr(), 32) },
        SfStatus::SF_ERR_UNKNOWN_PHONE as i32
    );
    for (i, want) in speechface::blendshapes::NAMES.iter().enumerate() {
        assert!(unsafe { sf_blendshape_name(i as u32, buf.as_mut_ptr(), 32) } > 0);
        assert_eq!(
            unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap(),
            *want
        );
    }
    for (i, want) in speechface::visemes::NAMES.iter().enumerate() {
        assert!(unsafe { sf_viseme_name(i as u32, buf.as_mut_ptr(), 32) } > 0);
        assert_eq!(
            unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap(),
            *want
        );
    }
    assert_eq!(
        unsafe { sf_blendshape_name(16, buf.as_mut_ptr(), 32) },
        SfStatus::SF_ERR_INVALID_ARGUMENT as i32
    );
}

#[test]
fn every_status_has_its_own_message_and_unknown_codes_say_so() {
    let unknown = message(12345);
    assert_eq!(unknown, "not a speechface status code");
    let mut seen = std::collections::HashSet::new();
    // The header's enum lists every status; each has a message of its own.
    let header = std::fs::read_to_string(root().join("ffi/include/speechface.h")).unwrap();
    let codes: Vec<i32> = header
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("SF_OK ") || l.starts_with("SF_ERR_"))
        .filter_map(|l| l.split_once(" = "))
        .map(|(_, v)| v.trim_end_matches(',').parse().unwrap())
        .collect();
    assert_eq!(codes.len(), 24);
    for c in codes {
        let m = message(c);
        assert_ne!(m, unknown, "status {c}");
        assert!(seen.insert(m), "status {c} repeats a message");
    }
    assert!(message(-13).contains("copy it again"));
    let v = unsafe { CStr::from_ptr(sf_version()) }.to_str().unwrap();
    assert_eq!(v, env!("CARGO_PKG_VERSION"));
}

#[test]
fn rig_and_visemes_refuse_what_is_not_theirs() {
    let mut rig: SfRig = zeroed();
    let frame: SfFrame = zeroed();
    let mut out = SfRigOutput {
        jaw: 0,
        width: 0,
        corners: 0,
    };
    unsafe {
        assert_eq!(
            sf_rig_update(&mut rig, &frame, &mut out),
            SfStatus::SF_ERR_NOT_INITIALISED as i32
        );
        let mut config: SfRigConfig = zeroed();
        assert_eq!(sf_rig_config_default(&mut config), 0);
        config.jaw.hold_frames = 0;
        assert_eq!(sf_rig_init(&mut rig, &config), 0);
        assert_eq!(
            sf_rig_update(&mut rig, &frame, null_mut()),
            SfStatus::SF_ERR_NULL_POINTER as i32
        );
        assert_eq!(sf_rig_update(&mut rig, &frame, &mut out), 0);
        let mut v: SfVisemes = zeroed();
        let mut w = [0f32; 15];
        assert_eq!(
            sf_visemes_push(&mut v, &frame, w.as_mut_ptr()),
            SfStatus::SF_ERR_NOT_INITIALISED as i32
        );
        assert_eq!(
            sf_visemes_init(&mut v, 0.0),
            SfStatus::SF_ERR_INVALID_ARGUMENT as i32
        );
        assert_eq!(
            sf_visemes_init(&mut v, f64::NAN),
            SfStatus::SF_ERR_INVALID_ARGUMENT as i32
        );
        assert_eq!(sf_visemes_init(&mut v, 25.0), 0);
        assert_eq!(sf_visemes_push(&mut v, &frame, w.as_mut_ptr()), 0);
        assert!(w.iter().all(|x| x.is_finite()));
        assert_eq!(
            sf_blendshapes(null(), w.as_mut_ptr()),
            SfStatus::SF_ERR_NULL_POINTER as i32
        );
    }
    assert_eq!(
        sf_servo_duty(SF_DUTY_ONE, 20_000),
        Servo::STANDARD.duty(10_000, 20_000)
    );
    assert_eq!(sf_servo_duty(0, 20_000), 1000);
}

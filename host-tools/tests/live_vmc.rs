//! `speechface live`: the VMC bundles that reach a UDP listener on the loopback address carry,
//! frame by frame and bit for bit, the blendshapes `animate` computes for the same model and
//! clip; from a WAV file and from raw PCM on standard input; in real time when asked.

use std::io::Write as _;
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use speechface::animator::Viewport;
use speechface::blendshapes::{COUNT, NAMES};
use speechface_host::animate::live::{self, Input, Options};
use speechface_host::convert::runtime;
use speechface_host::io::wav;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn live_model() -> PathBuf {
    root().join("models/tiny-audio-live.sfm")
}

fn clip() -> PathBuf {
    root().join("host-tools/assets/arctic_a0009.wav")
}

/// An OSC string at `at`: the text and the offset after its padding.
fn osc_string(b: &[u8], at: usize) -> (String, usize) {
    let end = at
        + b[at..]
            .iter()
            .position(|&c| c == 0)
            .expect("NUL-terminated");
    let s = String::from_utf8(b[at..end].to_vec()).unwrap();
    (s, (end + 4) & !3)
}

/// One VMC bundle, decoded here independently of the sender: the (name, weight) of each
/// `/VMC/Ext/Blend/Val`, checking that `/VMC/Ext/Blend/Apply` closes it.
fn decode(packet: &[u8]) -> Vec<(String, f32)> {
    let (tag, mut at) = osc_string(packet, 0);
    assert_eq!(tag, "#bundle");
    assert_eq!(
        packet[at..at + 8],
        1u64.to_be_bytes(),
        "time tag: immediately"
    );
    at += 8;
    let mut vals = Vec::new();
    let mut applied = false;
    while at < packet.len() {
        let size = i32::from_be_bytes(packet[at..at + 4].try_into().unwrap()) as usize;
        let m = &packet[at + 4..at + 4 + size];
        at += 4 + size;
        assert!(!applied, "Apply comes last");
        let (address, next) = osc_string(m, 0);
        let (types, next) = osc_string(m, next);
        match address.as_str() {
            "/VMC/Ext/Blend/Val" => {
                assert_eq!(types, ",sf");
                let (name, next) = osc_string(m, next);
                let v = f32::from_be_bytes(m[next..next + 4].try_into().unwrap());
                assert_eq!(next + 4, m.len());
                vals.push((name, v));
            }
            "/VMC/Ext/Blend/Apply" => {
                assert_eq!(types, ",");
                assert_eq!(next, m.len());
                applied = true;
            }
            other => panic!("unexpected address {other}"),
        }
    }
    assert!(applied, "each bundle ends with Apply");
    vals
}

/// Receives until `frames` bundles came or a second passes without one.
fn receive(socket: &UdpSocket, frames: usize) -> Vec<Vec<(String, f32)>> {
    socket
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let mut got = Vec::new();
    let mut buf = vec![0u8; 65536];
    while got.len() < frames {
        match socket.recv(&mut buf) {
            Ok(n) => got.push(decode(&buf[..n])),
            Err(e) => panic!("after {} of {frames} bundles: {e}", got.len()),
        }
    }
    got
}

/// The blendshapes `animate` computes for the clip.
fn expected(model: &Path, audio: &wav::Audio) -> Vec<[f32; COUNT]> {
    let bytes = runtime::read_model(model).unwrap();
    let m = runtime::open(model, &bytes).unwrap();
    runtime::animate(&m, audio, &[], Viewport::IDENTITY, 160, |_| {})
        .unwrap()
        .into_iter()
        .map(|f| f.blendshapes)
        .collect()
}

fn assert_same(got: &[Vec<(String, f32)>], want: &[[f32; COUNT]]) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let names: Vec<&str> = g.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, NAMES, "frame {i}");
        for ((_, v), w) in g.iter().zip(w) {
            assert_eq!(v.to_bits(), w.to_bits(), "frame {i}");
        }
    }
    // Not a silent face: the jaw moves over the clip.
    let jaw: Vec<f32> = want.iter().map(|w| w[0]).collect();
    let (lo, hi) = jaw
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(hi - lo > 0.3, "jawOpen spans {lo}..{hi}");
}

#[test]
fn a_wav_file_sends_animate_s_blendshapes_frame_by_frame() {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let opts = Options {
        to: socket.local_addr().unwrap().to_string(),
        realtime: false,
        phones: None,
        chunk: None,
    };
    let model = live_model();
    let s = live::live(&model, &Input::Wav(clip()), &opts).unwrap();
    let audio = wav::read(&clip()).unwrap();
    let want = expected(&model, &audio);
    assert_eq!(s.frames as usize, want.len());
    assert_eq!(s.to, socket.local_addr().unwrap());
    assert!(
        (s.audio_seconds - 3.095).abs() < 1e-9,
        "{}",
        s.audio_seconds
    );
    assert_eq!(s.lookahead_ms, 57.5);
    let got = receive(&socket, want.len());
    assert_eq!(
        s.bytes,
        got.len() as u64 * 820,
        "16 values and Apply: 820 bytes a bundle"
    );
    assert_same(&got, &want);
}

#[test]
fn raw_pcm_on_standard_input_sends_the_same_as_the_wav() {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = socket.local_addr().unwrap().to_string();
    let audio = wav::read(&clip()).unwrap();
    let samples = match audio.samples() {
        speechface::mfsc::Samples::I16(s) => s.to_vec(),
        speechface::mfsc::Samples::F32(_) => panic!("the clip is 16-bit"),
    };
    let pcm: Vec<u8> = samples.iter().flat_map(|v| v.to_le_bytes()).collect();
    let model = live_model();
    let mut child = Command::new(env!("CARGO_BIN_EXE_speechface"))
        .args(["live", model.to_str().unwrap(), "-", "--to", &to])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A pipe's pace: in uneven pieces.
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        for piece in pcm.chunks(1237) {
            stdin.write_all(piece).unwrap();
        }
    });
    let want = expected(&model, &audio);
    let got = receive(&socket, want.len());
    writer.join().unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains(&format!("sent {} frames", want.len())),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_same(&got, &want);
}

#[test]
fn a_wav_file_plays_in_real_time() {
    let dir = tempfile::tempdir().unwrap();
    // The clip's first half second.
    let audio = wav::read(&clip()).unwrap();
    let speechface::mfsc::Samples::I16(s) = audio.samples() else {
        panic!("16-bit clip")
    };
    let short = dir.path().join("short.wav");
    let mut w = hound::WavWriter::create(
        &short,
        hound::WavSpec {
            channels: 1,
            sample_rate: 16_000,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        },
    )
    .unwrap();
    for &v in &s[..8000] {
        w.write_sample(v).unwrap();
    }
    w.finalize().unwrap();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let opts = Options {
        to: socket.local_addr().unwrap().to_string(),
        realtime: true,
        phones: None,
        chunk: None,
    };
    let t = Instant::now();
    let s = live::live(&live_model(), &Input::Wav(short), &opts).unwrap();
    let took = t.elapsed().as_secs_f64();
    assert!(took >= 0.49, "0.5 s of audio took {took} s");
    assert!(took < 5.0, "{took} s");
    assert_eq!(receive(&socket, s.frames as usize).len(), 13);
}

#[test]
fn bad_destinations_and_missing_phones_are_named() {
    let opts = |to: &str| Options {
        to: to.into(),
        realtime: false,
        phones: None,
        chunk: None,
    };
    let e = live::live(&live_model(), &Input::Wav(clip()), &opts("no-port-here"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no-port-here") && e.contains("HOST:PORT"), "{e}");
    let multimodal = root().join("models/tiny-multimodal.sfm");
    let e = live::live(&multimodal, &Input::Wav(clip()), &opts("127.0.0.1:9"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--phones") && e.contains("tiny-audio-live.sfm"),
        "{e}"
    );
}

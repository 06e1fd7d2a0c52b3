//! `speechface live`: speech in, blendshapes out to an avatar app as it is spoken, over the VMC
//! protocol.
//!
//! The audio (a WAV file played in real time, or raw 16-bit PCM on standard input as a
//! microphone pipe gives it, e.g. `arecord -f S16_LE -r 16000 -c 1 -t raw | speechface live
//! models/tiny-audio-live.sfm -`) goes through the runtime's animator in 10 ms chunks, exactly as
//! `animate` does, and each frame's ARKit weights ([`speechface::blendshapes`]) leave as one
//! OSC bundle over UDP: a `/VMC/Ext/Blend/Val` message (name, weight) per blendshape, then
//! `/VMC/Ext/Blend/Apply` — what VSeeFace, VMagicMirror, Warudo and other VMC receivers read
//! (default port 39539). A frame leaves as soon as the animator makes it, the model's lookahead
//! after its audio (`tiny-audio-live.sfm`: 57.5 ms).

use std::io::Read;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use speechface::animator::Viewport;
use speechface::blendshapes::{COUNT, NAMES};

use crate::Error;
use crate::convert::runtime::{self, AnimatedFrame, Source};
use crate::io::labels;
use speechface::mfsc::Samples;

/// The port VMC receivers listen on unless told otherwise.
pub const VMC_PORT: u16 = 39539;

/// Where the audio comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Input {
    /// A WAV file.
    Wav(PathBuf),
    /// Raw signed 16-bit little-endian mono PCM at the model's rate on standard input.
    Stdin,
}

/// Settings of [`live`].
#[derive(Debug, Clone)]
pub struct Options {
    /// Where to send (`host:port`).
    pub to: String,
    /// Play a WAV file at its own pace (`false`: as fast as it can be read, for tests and
    /// batch work; standard input always goes at the pace it arrives).
    pub realtime: bool,
    /// Phone labels, for models that read them (with a WAV file only).
    pub phones: Option<PathBuf>,
    /// Samples per push into the animator (default 10 ms).
    pub chunk: Option<usize>,
}

/// What [`live`] sent.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Frames (one bundle each).
    pub frames: u64,
    /// Bytes sent.
    pub bytes: u64,
    /// Seconds of audio.
    pub audio_seconds: f64,
    /// The model's lookahead, ms.
    pub lookahead_ms: f32,
    /// Where they went.
    pub to: SocketAddr,
}

/// OSC: a string, NUL-terminated and padded to a multiple of four bytes.
fn osc_string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(s.as_bytes());
    let pad = 4 - s.len() % 4;
    out.extend(std::iter::repeat_n(0u8, pad));
}

/// OSC: one message of string and float arguments (`,s…f…` as they come).
fn osc_message(out: &mut Vec<u8>, address: &str, strings: &[&str], floats: &[f32]) {
    osc_string(out, address);
    let tags: String = std::iter::once(',')
        .chain(strings.iter().map(|_| 's'))
        .chain(floats.iter().map(|_| 'f'))
        .collect();
    osc_string(out, &tags);
    for s in strings {
        osc_string(out, s);
    }
    for f in floats {
        out.extend_from_slice(&f.to_be_bytes());
    }
}

/// One frame's VMC bundle: `#bundle`, the time tag "immediately" (1), then each element's size
/// (big-endian `i32`) and bytes: [`COUNT`] `/VMC/Ext/Blend/Val` messages (`,sf`: name, weight) in
/// [`NAMES`] order and `/VMC/Ext/Blend/Apply` (no arguments).
pub fn vmc_bundle(weights: &[f32; COUNT]) -> Vec<u8> {
    let mut out = Vec::with_capacity(1024);
    osc_string(&mut out, "#bundle");
    out.extend_from_slice(&1u64.to_be_bytes());
    let mut element = Vec::with_capacity(64);
    let push = |out: &mut Vec<u8>, element: &[u8]| {
        out.extend_from_slice(&(element.len() as i32).to_be_bytes());
        out.extend_from_slice(element);
    };
    for (name, &w) in NAMES.iter().zip(weights) {
        element.clear();
        osc_message(&mut element, "/VMC/Ext/Blend/Val", &[name], &[w]);
        push(&mut out, &element);
    }
    element.clear();
    osc_message(&mut element, "/VMC/Ext/Blend/Apply", &[], &[]);
    push(&mut out, &element);
    out
}

/// Raw PCM from a reader (standard input) as a [`Source`] of unknown length.
struct RawPcm<R: Read> {
    reader: R,
    rate: u32,
    bytes: Vec<u8>,
    samples: Vec<i16>,
    path: PathBuf,
}

impl<R: Read> Source for RawPcm<R> {
    fn path(&self) -> &Path {
        &self.path
    }
    fn sample_rate(&self) -> u32 {
        self.rate
    }
    fn total_samples(&self) -> u64 {
        u64::MAX
    }
    fn next(&mut self, n: usize) -> Result<Samples<'_>, Error> {
        self.bytes.resize(2 * n, 0);
        let mut got = 0;
        // A pipe hands over what it has: fill the chunk unless the stream ends.
        while got < self.bytes.len() {
            match self.reader.read(&mut self.bytes[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(source) => {
                    return Err(Error::Io {
                        path: self.path.clone(),
                        source,
                    });
                }
            }
        }
        self.samples.clear();
        self.samples.extend(
            self.bytes[..got - got % 2]
                .chunks_exact(2)
                .map(|b| i16::from_le_bytes([b[0], b[1]])),
        );
        Ok(Samples::I16(&self.samples))
    }
}

/// Another [`Source`], handed out no faster than real time when `realtime` is set.
struct Paced<S> {
    inner: S,
    realtime: bool,
    start: Instant,
    pushed: u64,
}

impl<S: Source> Source for Paced<S> {
    fn path(&self) -> &Path {
        self.inner.path()
    }
    fn sample_rate(&self) -> u32 {
        self.inner.sample_rate()
    }
    fn total_samples(&self) -> u64 {
        self.inner.total_samples()
    }
    fn next(&mut self, n: usize) -> Result<Samples<'_>, Error> {
        if self.realtime {
            // A chunk is handed over once it would have been recorded.
            let due = Duration::from_secs_f64(
                (self.pushed + n as u64) as f64 / f64::from(self.inner.sample_rate().max(1)),
            );
            if let Some(wait) = due.checked_sub(self.start.elapsed()) {
                std::thread::sleep(wait);
            }
            self.pushed += n as u64;
        }
        self.inner.next(n)
    }
}

/// Animates `input` with the model in `model_path` and sends each frame's blendshapes to
/// `opts.to` as it is made.
pub fn live(model_path: &Path, input: &Input, opts: &Options) -> Result<Summary, Error> {
    let net = |message: String| Error::Network {
        to: opts.to.clone(),
        message,
    };
    let to = opts
        .to
        .to_socket_addrs()
        .map_err(|e| {
            net(format!(
                "not an address ({e}); use HOST:PORT, e.g. 127.0.0.1:{VMC_PORT}"
            ))
        })?
        .next()
        .ok_or_else(|| net("the name resolves to no address".into()))?;
    let bind: SocketAddr = if to.is_ipv4() {
        ([0, 0, 0, 0], 0).into()
    } else {
        ([0u16; 8], 0).into()
    };
    let socket =
        UdpSocket::bind(bind).map_err(|e| net(format!("cannot open a UDP socket ({e})")))?;

    let bytes = runtime::read_model(model_path)?;
    let model = runtime::open(model_path, &bytes)?;
    let arch = model.arch();
    let events = match (&opts.phones, input) {
        (Some(p), Input::Wav(_)) => runtime::events(&labels::read_any(p)?),
        (Some(p), Input::Stdin) => {
            return Err(Error::Output {
                path: p.clone(),
                message: "phone labels go with a WAV file, not with live input on standard \
                          input: use an audio-only model (models/tiny-audio-live.sfm)"
                    .into(),
            });
        }
        (None, _) if arch.uses_phones() => {
            return Err(Error::NeedsPhones {
                path: model_path.to_owned(),
                arch: arch.name(),
                audio_only: "models/tiny-audio-live.sfm".into(),
            });
        }
        (None, _) => Vec::new(),
    };
    let rate = model.mfsc_config().sample_rate;
    let chunk = opts.chunk.unwrap_or(rate as usize / 100).max(1);
    let lookahead_ms = runtime::requirements(&model)
        .map_err(|source| Error::Runtime {
            path: model_path.to_owned(),
            source,
        })?
        .lookahead_ms;
    let (mut frames, mut sent) = (0u64, 0u64);
    let mut failed = None;
    let mut send = |f: AnimatedFrame| {
        if failed.is_some() {
            return;
        }
        let packet = vmc_bundle(&f.blendshapes);
        match socket.send_to(&packet, to) {
            Ok(n) => {
                sent += n as u64;
                frames += 1;
            }
            Err(e) => failed = Some(e),
        }
    };
    let mut source: Box<dyn Source> = match input {
        Input::Wav(path) => Box::new(Paced {
            inner: runtime::Streamed::new(crate::io::wav::Reader::open(path)?),
            realtime: opts.realtime,
            start: Instant::now(),
            pushed: 0,
        }),
        Input::Stdin => Box::new(RawPcm {
            reader: std::io::stdin().lock(),
            rate,
            bytes: Vec::new(),
            samples: Vec::new(),
            path: PathBuf::from("<standard input>"),
        }),
    };
    let seen = runtime::animate_from(
        &model,
        &mut source,
        &events,
        Viewport::IDENTITY,
        chunk,
        |_| {},
        &mut send,
    )?;
    if let Some(e) = failed {
        return Err(net(format!("sending failed after {frames} frames ({e})")));
    }
    Ok(Summary {
        frames,
        bytes: sent,
        audio_seconds: seen.samples as f64 / f64::from(rate),
        lookahead_ms,
        to,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn osc_strings_and_messages_have_the_spec_s_layout() {
        let mut m = Vec::new();
        osc_message(&mut m, "/VMC/Ext/Blend/Val", &["jawOpen"], &[0.5]);
        let mut want = b"/VMC/Ext/Blend/Val\0\0".to_vec(); // 18 bytes + 2 NULs
        want.extend(b",sf\0");
        want.extend(b"jawOpen\0");
        want.extend(0.5f32.to_be_bytes());
        assert_eq!(m, want);
        let mut a = Vec::new();
        osc_message(&mut a, "/VMC/Ext/Blend/Apply", &[], &[]);
        assert_eq!(a, b"/VMC/Ext/Blend/Apply\0\0\0\0,\0\0\0".to_vec());
    }
}

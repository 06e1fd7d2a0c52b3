//! The model blob: one file holding everything the device needs — front-end settings,
//! normalisation, windows, phone inventory, shape model and the network — checked once, then
//! read in place.
//!
//! # Layout
//! | bytes | field |
//! |---|---|
//! | 0..4 | magic `SFMD` |
//! | 4..6 | format version, `u16` little-endian: 3 ([`FORMAT_VERSION`]) for files with [`Extras`] (a colour reference), else 2, or 1 for files whose windows are centred (read and written as before) |
//! | 6..8 | flags, `u16` little-endian: bit 0 [`FLAG_SIGNED`]; the other bits zero |
//! | 8..12 | payload length `n`, `u32` little-endian |
//! | 12..16 | CRC-32 of the payload ([`crate::crc32`]), `u32` little-endian |
//! | 16..16+n | payload: a postcard-encoded [`Blob`] (version 1: `Blob<WindowsV1>`), then in version 3 the postcard-encoded [`Extras`] |
//! | 16+n..16+n+64 | signed files only: the Ed25519 signature of bytes `0..16+n` |
//!
//! # Signed models
//! CRC-32 catches damage; a signature says who made the file. `speechface sign` sets
//! [`FLAG_SIGNED`] and appends an Ed25519 signature (RFC 8032) of the header and payload. A
//! device that requires it loads with `Model::from_bytes_signed` (cargo feature
//! `signatures`), which refuses unsigned files, other keys' signatures and any byte changed
//! after signing — also when the changer fixed the checksum. [`Model::from_bytes`] loads signed
//! files too, checking only the checksum.
//!
//! [`Model::from_bytes`] checks the header, the checksum, the encoding and every dimension and
//! value the network and the animator rely on, and returns a typed [`Error`] otherwise; whatever
//! the bytes, it never panics. Afterwards the weights are borrowed slices of the input: nothing
//! is copied, so a model in flash stays in flash.
//!
//! # Bounded values: no accepted model outputs a non-finite number
//! Every stored float must be finite and at most [`MAX_MAGNITUDE`] (10⁶) in size; the z-score
//! deviations and the shape frame at least [`MIN_SCALE`] (10⁻³). With the front-end's own
//! bounds, each step's worst case follows, far below `f32::MAX` ≈ 3.4·10³⁸ — so no sum
//! overflows, no `∞ − ∞` or `0 · ∞` arises, and no landmark is NaN or infinite for any input:
//!
//! | step | bound |
//! |---|---|
//! | MFSC (samples clipped to ±1, pre-emphasis ≤ 1.97, N ≤ 2048, ≤ 1025 bins) | `ln(1e-10)` ≤ x ≤ ln(1025 · (1.97 · 2048)²) < 24 |
//! | z-score `(x − mean) / std` | \|z\| ≤ (24 + 10⁶) / 10⁻³ < 1.1·10⁹ |
//! | `f32` first convolution (fan-in ≤ 256 rows · 128 bands) | \|Σ\| ≤ 32 768 · 10⁶ · 1.1·10⁹ + 10⁶ < 3.7·10¹⁹, then `tanh` ∈ [−1, 1] |
//! | `f32` later layers (fan-in ≤ 16 384 · 128 after `tanh` or one-hot) | \|Σ\| ≤ 2.1·10⁶ · 10⁶ + 10⁶ < 2.2·10¹² |
//! | int8 accumulators (checked when loading) | \|acc + bias\| < 2³¹; output · scale < 2.2·10¹⁵ |
//! | PCA parameters, mean of ≤ 31 predictions | < 2.2·10¹⁵ |
//! | shape `mean + Σ bᵢ basisᵢ` (≤ 72 components) | < 10⁶ + 72 · 2.2·10¹⁵ · 10⁶ < 1.6·10²³ |
//!
//! A [`Viewport`](crate::animator::Viewport) then scales by `side / frame_px`; any viewport under 10¹⁴
//! pixels keeps the landmarks finite. Trained models sit many orders of magnitude inside these
//! limits (z-score deviations about 1 to 5, weights under 10, frame 150 px).
//!
//! # Bounded work
//! [`MfscConfig::geometry`] accepts 1 to [`MAX_FPS`](crate::mfsc::MAX_FPS) (240) video frames and
//! at most [`MAX_AUDIO_FPS`](crate::mfsc::MAX_AUDIO_FPS) (1000) audio frames per second of audio,
//! and layers are at most [`MAX_WIDTH`] wide with at most [`MAX_MACS`] multiply-accumulates per
//! video frame, so one second of audio costs at most 1000 FFTs of ≤ 2048 points and
//! 240 · [`MAX_MACS`] MACs, whatever the model. Every size the loader derives is computed in
//! `u64` or is provably below 2³², so the checks are exact on 32-bit targets.

mod format;

pub use format::{
    Activation, Arch, Blob, Conv, Dense, Extras, MAX_DENSE, MfscParams, Network, Normaliser,
    Params, ShapeParams, Windows, WindowsV1,
};

use crate::Error;
use crate::crc::crc32;
use crate::kernels::{f32_at, i32_at};
use crate::landmarks::LANDMARK_COUNT;
use crate::mfsc::{Geometry, MfscConfig};
use crate::phones::{PHONE_COUNT, PHONE_NAMES};
use crate::quant::Requantizer;

/// The four magic bytes.
pub const MAGIC: [u8; 4] = *b"SFMD";
/// The newest format version this runtime reads and writes: 3, a version 2 payload followed by
/// [`Extras`] (the colour reference of [`crate::colour`]), written only for files that have
/// them. Version 2 (each window says how much of it lies in the future, [`Windows`]) and
/// version 1 (centred windows) are read too, and written as before for files without extras.
pub const FORMAT_VERSION: u16 = 3;
/// The oldest format version this runtime reads.
pub const OLDEST_FORMAT_VERSION: u16 = 1;
/// Header bytes before the payload.
pub const HEADER_LEN: usize = 16;
/// Header flag (bytes 6..8): a signature follows the payload.
pub const FLAG_SIGNED: u16 = 1;
/// Bytes of the signature of a signed file.
pub const SIGNATURE_LEN: usize = 64;
/// Bytes of an Ed25519 public key.
pub const PUBLIC_KEY_LEN: usize = 32;
/// Largest layer width accepted.
pub const MAX_WIDTH: u32 = 1 << 14;
/// The largest magnitude of any stored float (weights, biases, scales, means, shape basis).
pub const MAX_MAGNITUDE: f32 = 1e6;
/// The smallest z-score deviation and shape-frame size accepted.
pub const MIN_SCALE: f32 = 1e-3;
/// The most multiply-accumulates one video frame's network may need (2²⁸, about 268 M; the
/// shipped tiny models need 0.21 M).
pub const MAX_MACS: u64 = 1 << 28;
/// Largest audio window (audio frames), phone window and output window accepted.
pub const MAX_WINDOWS: Windows = Windows {
    audio: 256,
    phones: 63,
    output: 31,
    audio_future: 255,
    phones_future: 62,
    output_future: 30,
};

/// How the network's numbers are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Precision {
    /// int8 weights and activations, `i32` accumulators ([`crate::quant`]).
    Int8,
    /// `f32` throughout: the reference path.
    F32,
}

/// Sizes derived from a checked model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Dims {
    /// Mel bands.
    pub bands: usize,
    /// Audio frames per video frame `r`.
    pub ratio: usize,
    /// Audio window rows (`r·Ka` for centred windows).
    pub audio_rows: usize,
    /// Phone window `Kp`.
    pub phone_frames: usize,
    /// Output window `Kv`.
    pub output_frames: usize,
    /// Audio rows of the window after the predicted video frame's last row.
    pub audio_future: usize,
    /// Phone frames of the window after the predicted frame.
    pub phone_future: usize,
    /// Output frames after the centre.
    pub output_future: usize,
    /// PCA components `k`.
    pub components: usize,
    /// Width of the last text hidden layer (0 without phones).
    pub text_width: usize,
    /// Width of the last speech hidden layer (0 without audio).
    pub speech_width: usize,
    /// Convolution output lengths: conv 1, pool 1, conv 2, pool 2 (zeros without audio).
    pub conv_lengths: [usize; 4],
    /// Widest layer output (for scratch sizing).
    pub widest: usize,
    /// Weights and biases.
    pub parameters: usize,
}

/// A checked model, borrowing the blob's bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Model<'a> {
    blob: Blob<'a>,
    extras: Extras<'a>,
    precision: Precision,
    dims: Dims,
    geometry: Geometry,
}

/// Writes `blob` as a model file into `buf` (header, payload, checksum) and returns the bytes
/// written. Fails with [`Error::BufferTooSmall`] when `buf` cannot hold it. The result is not
/// checked: read it back with [`Model::from_bytes`] to be sure it loads.
pub fn encode(blob: &Blob<'_>, buf: &mut [u8]) -> Result<usize, Error> {
    encode_with(blob, &Extras::NONE, buf)
}

/// [`encode`] with `extras`: format version 3 when there are any, else exactly what [`encode`]
/// writes.
pub fn encode_with(blob: &Blob<'_>, extras: &Extras<'_>, buf: &mut [u8]) -> Result<usize, Error> {
    let capacity = buf.len();
    let too_small = Error::BufferTooSmall {
        needed: 0,
        actual: capacity as u32,
    };
    let (header, payload) = buf.split_at_mut_checked(HEADER_LEN).ok_or(too_small)?;
    let w = blob.windows;
    let ratio = u16::try_from(blob.mfsc.ratio).unwrap_or(0);
    let (version, n) = if !extras.is_none() {
        let n = postcard::to_slice(blob, payload)
            .map_err(|_| too_small)?
            .len();
        let rest = payload.get_mut(n..).ok_or(too_small)?;
        let m = postcard::to_slice(extras, rest)
            .map_err(|_| too_small)?
            .len();
        (FORMAT_VERSION, n + m)
    } else if w.is_centred(ratio) {
        let v1 = blob.clone().map_windows(|w| WindowsV1 {
            audio: w.audio,
            phones: w.phones,
            output: w.output,
        });
        (
            1u16,
            postcard::to_slice(&v1, payload)
                .map_err(|_| too_small)?
                .len(),
        )
    } else {
        (
            2,
            postcard::to_slice(blob, payload)
                .map_err(|_| too_small)?
                .len(),
        )
    };
    let crc = crc32(payload.get(..n).ok_or(too_small)?);
    header[0..4].copy_from_slice(&MAGIC);
    header[4..6].copy_from_slice(&version.to_le_bytes());
    header[6..8].copy_from_slice(&[0, 0]);
    header[8..12].copy_from_slice(&(n as u32).to_le_bytes());
    header[12..16].copy_from_slice(&crc.to_le_bytes());
    Ok(HEADER_LEN + n)
}

/// The little-endian `f32` values of a tensor's bytes (as the blob stores them).
pub fn le_f32s(bytes: &[u8]) -> impl Iterator<Item = f32> + '_ {
    bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

fn inconsistent(what: &'static str) -> Error {
    Error::ModelInconsistent { what }
}

fn u32_le(b: &[u8], at: usize) -> Option<u32> {
    match b.get(at..at + 4) {
        Some(&[a, b, c, d]) => Some(u32::from_le_bytes([a, b, c, d])),
        _ => None,
    }
}

/// Whether `x` is finite and at most [`MAX_MAGNITUDE`] in size (NaN is not).
fn bounded(x: f32) -> bool {
    (-MAX_MAGNITUDE..=MAX_MAGNITUDE).contains(&x)
}

/// Whether `x` is a finite size from [`MIN_SCALE`] to [`MAX_MAGNITUDE`].
fn bounded_scale(x: f32) -> bool {
    (MIN_SCALE..=MAX_MAGNITUDE).contains(&x)
}

/// Checks that `bytes` holds `n` little-endian `f32`, each [`bounded`].
fn bounded_f32s(bytes: &[u8], n: u64, what: &'static str) -> Result<(), Error> {
    if bytes.len() as u64 != 4 * n {
        return Err(inconsistent(what));
    }
    if (0..bytes.len() / 4).all(|i| bounded(f32_at(bytes, i))) {
        Ok(())
    } else {
        Err(Error::ModelOutOfRange { what })
    }
}

/// A file's parts: the signed part (header and payload), and the signature if it has one.
/// Checks only the header's shape: magic, version, flags and length.
pub fn split(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), Error> {
    if bytes.len() < HEADER_LEN {
        return Err(if bytes.len() >= 4 && bytes[..4] != MAGIC {
            Error::ModelBadMagic
        } else {
            Error::ModelTruncated {
                expected: HEADER_LEN as u32,
                actual: bytes.len() as u32,
            }
        });
    }
    if bytes[..4] != MAGIC {
        return Err(Error::ModelBadMagic);
    }
    let version = u16::from_le_bytes([bytes[4], bytes[5]]);
    if !(OLDEST_FORMAT_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(Error::ModelVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let flags = u16::from_le_bytes([bytes[6], bytes[7]]);
    if flags & !FLAG_SIGNED != 0 {
        return Err(inconsistent(
            "unknown header flags in bytes 6..8 (damaged, or a format this runtime predates)",
        ));
    }
    let tail = if flags & FLAG_SIGNED != 0 {
        SIGNATURE_LEN
    } else {
        0
    };
    let n = u32_le(bytes, 8).unwrap_or(0) as usize;
    let available = bytes.len() - HEADER_LEN;
    // In u64: on 32-bit targets `n + tail` could wrap.
    if n as u64 + tail as u64 > available as u64 {
        return Err(Error::ModelTruncated {
            expected: (HEADER_LEN as u64 + n as u64 + tail as u64).min(u64::from(u32::MAX)) as u32,
            actual: bytes.len() as u32,
        });
    }
    if n + tail < available {
        return Err(inconsistent("bytes after the payload"));
    }
    let (signed, signature) = bytes.split_at(HEADER_LEN + n);
    Ok((signed, (tail > 0).then_some(signature)))
}

impl<'a> Model<'a> {
    /// Checks and opens a signed model file, verifying its Ed25519 signature with `public_key`
    /// before anything else: [`Error::ModelUnsigned`] for a file without one,
    /// [`Error::ModelSignature`] for a signature that is not `public_key`'s over these bytes.
    #[cfg(feature = "signatures")]
    pub fn from_bytes_signed(
        bytes: &'a [u8],
        public_key: &[u8; PUBLIC_KEY_LEN],
    ) -> Result<Model<'a>, Error> {
        let (signed, signature) = split(bytes)?;
        let signature = signature.ok_or(Error::ModelUnsigned)?;
        let key = ed25519_compact::PublicKey::new(*public_key);
        let sig =
            ed25519_compact::Signature::from_slice(signature).map_err(|_| Error::ModelSignature)?;
        key.verify(signed, &sig)
            .map_err(|_| Error::ModelSignature)?;
        Model::from_bytes(bytes)
    }

    /// Checks and opens a model file (the bytes of a `.sfm`). A signed file loads too: its
    /// signature is not checked (`Model::from_bytes_signed`, with the cargo feature
    /// `signatures`, requires it).
    pub fn from_bytes(bytes: &'a [u8]) -> Result<Model<'a>, Error> {
        let (signed, _) = split(bytes)?;
        let stored = u32_le(signed, 12).unwrap_or(0);
        let payload = &signed[HEADER_LEN..];
        let computed = crc32(payload);
        if computed != stored {
            return Err(Error::ModelChecksum { stored, computed });
        }
        let decode_error = |e| match e {
            postcard::Error::DeserializeBadEnum | postcard::Error::SerdeDeCustom => {
                Error::UnsupportedOperator {
                    what: "an unknown layer kind, activation or architecture, or more layers than this runtime holds",
                }
            }
            _ => Error::ModelCorrupt,
        };
        let version = u16::from_le_bytes([signed[4], signed[5]]);
        let (blob, rest) = if version == 1 {
            let (v1, rest) =
                postcard::take_from_bytes::<Blob<'a, WindowsV1>>(payload).map_err(decode_error)?;
            let ratio = u16::try_from(v1.mfsc.ratio).unwrap_or(0);
            let w = v1.windows;
            let odd = |x: u16| x % 2 == 1;
            if ratio == 0
                || w.audio % ratio != 0
                || !odd(w.audio / ratio)
                || !odd(w.phones)
                || !odd(w.output)
            {
                return Err(inconsistent(
                    "windows: audio must be the ratio times an odd number, phone and output odd",
                ));
            }
            let blob = v1.map_windows(|w| Windows::centred(w.audio, w.phones, w.output, ratio));
            (blob, rest)
        } else {
            postcard::take_from_bytes::<Blob<'a>>(payload).map_err(decode_error)?
        };
        let extras = if version >= 3 {
            let (extras, after) =
                postcard::take_from_bytes::<Extras<'a>>(rest).map_err(decode_error)?;
            if !after.is_empty() {
                return Err(inconsistent("payload continues after the model"));
            }
            extras
        } else if !rest.is_empty() {
            return Err(inconsistent("payload continues after the model"));
        } else {
            Extras::NONE
        };
        Model::from_parts(blob, extras)
    }

    /// Checks a decoded payload without [`Extras`].
    pub fn from_blob(blob: Blob<'a>) -> Result<Model<'a>, Error> {
        Model::from_parts(blob, Extras::NONE)
    }

    /// Checks a decoded payload and its extras.
    pub fn from_parts(blob: Blob<'a>, extras: Extras<'a>) -> Result<Model<'a>, Error> {
        let m = blob.mfsc;
        if !(m.f_hi.is_finite()) {
            return Err(inconsistent("MFSC upper edge"));
        }
        let geometry = m.config().geometry()?;
        let bands = geometry.bands;
        let ratio = geometry.ratio;
        bounded_f32s(
            blob.zscore.mean,
            bands as u64,
            "z-score means (one f32 per band)",
        )?;
        bounded_f32s(
            blob.zscore.std,
            bands as u64,
            "z-score deviations (one f32 per band)",
        )?;
        if (0..bands).any(|b| !bounded_scale(f32_at(blob.zscore.std, b))) {
            return Err(Error::ModelOutOfRange {
                what: "z-score deviations (each from 0.001 to 1e6)",
            });
        }
        if !extras.colour.is_empty() {
            if !blob.network.arch.uses_audio() {
                return Err(inconsistent(
                    "a colour reference in a model that reads no audio",
                ));
            }
            bounded_f32s(
                extras.colour,
                bands as u64,
                "colour reference (one f32 per band)",
            )?;
        }

        let w = blob.windows;
        if w.audio == 0 || w.phones == 0 || w.output == 0 {
            return Err(inconsistent("windows: every length at least one frame"));
        }
        if w.audio_future >= w.audio || w.phones_future >= w.phones || w.output_future >= w.output {
            return Err(inconsistent(
                "windows: each future part shorter than its window",
            ));
        }
        if w.audio > MAX_WINDOWS.audio
            || w.phones > MAX_WINDOWS.phones
            || w.output > MAX_WINDOWS.output
        {
            return Err(Error::UnsupportedPreset {
                what: "windows longer than the runtime accepts (256 audio, 63 phone, 31 output frames)",
            });
        }
        let mut names = blob.phones.split(' ');
        if !PHONE_NAMES.iter().all(|p| names.next() == Some(*p)) || names.next().is_some() {
            return Err(inconsistent(
                "phone inventory differs from the runtime's 41 symbols",
            ));
        }
        if usize::from(blob.landmarks) != LANDMARK_COUNT {
            return Err(inconsistent("landmark count (the runtime draws 36)"));
        }
        let s = blob.shape;
        let k = usize::from(s.components);
        if k == 0 || k > 2 * LANDMARK_COUNT {
            return Err(inconsistent("shape model: components"));
        }
        if !bounded_scale(s.frame_px) {
            return Err(Error::ModelOutOfRange {
                what: "shape frame size (0.001 to 1e6 pixels)",
            });
        }
        bounded_f32s(s.mean, 2 * LANDMARK_COUNT as u64, "mean shape (72 f32)")?;
        bounded_f32s(
            s.basis,
            (k * 2 * LANDMARK_COUNT) as u64,
            "shape basis (k × 72 f32)",
        )?;

        let net = &blob.network;
        let arch = net.arch;
        let precision = match net.output.params {
            Params::Int8 { .. } => Precision::Int8,
            Params::F32 { .. } => Precision::F32,
        };
        if precision == Precision::Int8
            && !(net.audio_inv_scale > 0.0 && net.audio_inv_scale <= MAX_MAGNITUDE)
        {
            return Err(Error::ModelOutOfRange {
                what: "audio input scale (above 0, at most 1e6)",
            });
        }
        // Counted in u64: a hostile model's count can pass 2³² (on 32-bit targets, `usize`).
        let mut parameters = 0u64;
        let mut widest = 0usize;
        let kp = usize::from(w.phones);
        let rows = usize::from(w.audio);

        // Text branch.
        let mut text_width = 0;
        if arch.uses_phones() {
            if net.text.is_empty() {
                return Err(Error::UnsupportedPreset {
                    what: "a phone model needs at least one text layer",
                });
            }
            text_width = check_chain(
                &net.text,
                kp * PHONE_COUNT,
                precision,
                &mut parameters,
                &mut widest,
            )?;
        } else if !net.text.is_empty() {
            return Err(inconsistent("a speech model with text layers"));
        }

        // Speech branch.
        let mut speech_width = 0;
        let mut conv_lengths = [0; 4];
        if arch.uses_audio() {
            if net.conv.len() != 2 || net.speech.is_empty() {
                return Err(Error::UnsupportedPreset {
                    what: "an audio model needs two convolutions and at least one dense layer",
                });
            }
            let (mut channels, mut len) = (rows, bands);
            for (i, c) in net.conv.iter().enumerate() {
                if c.channels as usize != channels || c.length as usize != len {
                    return Err(inconsistent("convolution input shape"));
                }
                let (kern, pool, stride) = (
                    usize::from(c.kernel),
                    usize::from(c.pool),
                    usize::from(c.stride),
                );
                if kern == 0 || pool == 0 || stride == 0 || len < kern || len - kern + 1 < pool {
                    return Err(inconsistent("convolution kernel or pooling too long"));
                }
                if c.filters == 0 || c.filters > MAX_WIDTH {
                    return Err(Error::UnsupportedPreset {
                        what: "convolution filter count",
                    });
                }
                if c.activation != Activation::Tanh {
                    return Err(Error::UnsupportedOperator {
                        what: "convolutions must be followed by tanh",
                    });
                }
                let conv_len = len - kern + 1;
                let pooled = crate::kernels::pooled_len(conv_len, pool, stride);
                let filters = c.filters as usize;
                check_params(&c.params, channels * kern, filters, true, precision)?;
                parameters += (filters * channels) as u64 * kern as u64 + filters as u64;
                widest = widest.max(filters * conv_len);
                conv_lengths[2 * i] = conv_len;
                conv_lengths[2 * i + 1] = pooled;
                channels = filters;
                len = pooled;
            }
            widest = widest.max(channels * len);
            speech_width = check_chain(
                &net.speech,
                channels * len,
                precision,
                &mut parameters,
                &mut widest,
            )?;
        } else if !net.conv.is_empty() || !net.speech.is_empty() {
            return Err(inconsistent("a text model with speech layers"));
        }

        let outputs = usize::from(w.output) * k;
        check_dense(
            &net.output,
            text_width + speech_width,
            Activation::Linear,
            precision,
        )?;
        if net.output.outputs as usize != outputs {
            return Err(inconsistent(
                "output layer width is not output window × PCA components",
            ));
        }
        parameters += params_of(net.output.inputs, net.output.outputs);
        widest = widest
            .max(outputs)
            .max(text_width + speech_width)
            .max(if arch.uses_audio() { rows * bands } else { 0 });
        let dims = Dims {
            bands,
            ratio,
            audio_rows: rows,
            phone_frames: kp,
            output_frames: usize::from(w.output),
            audio_future: usize::from(w.audio_future),
            phone_future: usize::from(w.phones_future),
            output_future: usize::from(w.output_future),
            components: k,
            text_width,
            speech_width,
            conv_lengths,
            widest,
            // Exact: below MAX_MACS + biases once the check below passes.
            parameters: usize::try_from(parameters).unwrap_or(usize::MAX),
        };
        let model = Model {
            blob,
            extras,
            precision,
            dims,
            geometry,
        };
        if crate::network::macs(&model) > MAX_MACS {
            return Err(Error::UnsupportedPreset {
                what: "more than 2^28 multiply-accumulates per video frame",
            });
        }
        Ok(model)
    }

    /// The decoded payload.
    pub fn blob(&self) -> &Blob<'a> {
        &self.blob
    }

    /// The format version 3 additions ([`Extras::NONE`] for older files).
    pub fn extras(&self) -> &Extras<'a> {
        &self.extras
    }

    /// The training speech's long-term spectrum per band, little-endian `f32` bytes, if the
    /// model asks for colour normalisation ([`crate::colour`]).
    pub fn colour_reference(&self) -> Option<&'a [u8]> {
        (!self.extras.colour.is_empty()).then_some(self.extras.colour)
    }

    /// Name.
    pub fn name(&self) -> &'a str {
        self.blob.name
    }

    /// Which inputs the network uses.
    pub fn arch(&self) -> Arch {
        self.blob.network.arch
    }

    /// int8 or `f32`.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// Derived sizes.
    pub fn dims(&self) -> &Dims {
        &self.dims
    }

    /// The MFSC configuration.
    pub fn mfsc_config(&self) -> MfscConfig {
        self.blob.mfsc.config()
    }

    /// The MFSC frame geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The video-frame clock: frame `v` covers samples `[v·r·H, (v + 1)·r·H)`
    /// ([`VideoClock`](crate::mfsc::VideoClock)).
    pub fn clock(&self) -> crate::mfsc::VideoClock {
        self.geometry.clock(self.blob.mfsc.sample_rate)
    }

    /// The network.
    pub fn network(&self) -> &Network<'a> {
        &self.blob.network
    }

    /// Z-scores one MFSC frame in place: `(x − mean) / std` per band, in `f32`, as the host did
    /// for training.
    pub fn normalise(&self, bands: &mut [f32]) {
        for (b, x) in bands.iter_mut().enumerate() {
            *x = (*x - f32_at(self.blob.zscore.mean, b)) / f32_at(self.blob.zscore.std, b);
        }
    }

    /// Shape-space landmarks (`x0, y0, …`, pixels of the model's frame) of PCA parameters `b`:
    /// `mean + Σᵢ bᵢ · basisᵢ`, in `f32`, components in order.
    pub fn reconstruct(&self, b: &[f32], out: &mut [f32; 2 * LANDMARK_COUNT]) {
        let s = self.blob.shape;
        for (c, x) in out.iter_mut().enumerate() {
            *x = f32_at(s.mean, c);
        }
        for (i, &bi) in b.iter().take(usize::from(s.components)).enumerate() {
            for (c, x) in out.iter_mut().enumerate() {
                *x += bi * f32_at(s.basis, i * 2 * LANDMARK_COUNT + c);
            }
        }
    }

    /// Side of the shape-space frame in pixels (150).
    pub fn frame_px(&self) -> f32 {
        self.blob.shape.frame_px
    }

    /// Bytes of weights, biases and quantisation data (what stays in flash).
    pub fn weight_bytes(&self) -> usize {
        let net = &self.blob.network;
        net.text
            .iter()
            .chain(&net.speech)
            .chain(core::iter::once(&net.output))
            .map(|d| d.params.byte_len())
            .chain(net.conv.iter().map(|c| c.params.byte_len()))
            .sum()
    }
}

/// Checks a chain of `tanh` dense layers reading `width` inputs; returns the last width and
/// counts parameters and the widest output.
fn check_chain(
    layers: &[Dense<'_>],
    mut width: usize,
    precision: Precision,
    parameters: &mut u64,
    widest: &mut usize,
) -> Result<usize, Error> {
    for layer in layers {
        check_dense(layer, width, Activation::Tanh, precision)?;
        *parameters += params_of(layer.inputs, layer.outputs);
        width = layer.outputs as usize;
        *widest = (*widest).max(width);
    }
    Ok(width)
}

fn params_of(inputs: u32, outputs: u32) -> u64 {
    u64::from(inputs) * u64::from(outputs) + u64::from(outputs)
}

fn check_dense(
    layer: &Dense<'_>,
    inputs: usize,
    activation: Activation,
    precision: Precision,
) -> Result<(), Error> {
    if layer.inputs as usize != inputs {
        return Err(inconsistent("a dense layer's input width"));
    }
    if layer.outputs == 0 || layer.outputs > MAX_WIDTH || layer.inputs > MAX_WIDTH {
        return Err(Error::UnsupportedPreset {
            what: "dense layer width (1 to 16384)",
        });
    }
    if layer.activation != activation {
        return Err(Error::UnsupportedOperator {
            what: match activation {
                Activation::Tanh => "hidden layers must use tanh",
                Activation::Linear => "the output layer must be linear",
            },
        });
    }
    check_params(
        &layer.params,
        inputs,
        layer.outputs as usize,
        activation == Activation::Tanh,
        precision,
    )
}

/// Checks a layer's numbers: `fan_in` weights per output channel, `outputs` channels.
fn check_params(
    params: &Params<'_>,
    fan_in: usize,
    outputs: usize,
    tanh: bool,
    precision: Precision,
) -> Result<(), Error> {
    match (*params, precision) {
        (Params::F32 { weights, bias }, Precision::F32) => {
            bounded_f32s(weights, fan_in as u64 * outputs as u64, "f32 weights")?;
            bounded_f32s(bias, outputs as u64, "f32 bias")
        }
        (
            Params::Int8 {
                weights,
                bias,
                scale,
                requant,
                table,
            },
            Precision::Int8,
        ) => {
            if weights.len() as u64 != fan_in as u64 * outputs as u64 || bias.len() != 4 * outputs {
                return Err(inconsistent("int8 weights or bias length"));
            }
            if weights.contains(&0x80) {
                return Err(inconsistent(
                    "int8 weight −128 (weights are symmetric, ±127)",
                ));
            }
            bounded_f32s(scale, outputs as u64, "accumulator scales")?;
            // The accumulator must not overflow: |Σ| ≤ 127² · fan_in + |bias|.
            let worst = 127i64 * 127 * fan_in as i64;
            let max_bias = (0..outputs)
                .map(|o| i64::from(i32_at(bias, o)).abs())
                .max()
                .unwrap_or(0);
            if worst + max_bias >= i64::from(i32::MAX) {
                return Err(Error::UnsupportedPreset {
                    what: "layer too wide for 32-bit accumulation",
                });
            }
            if tanh {
                if requant.len() != 5 * outputs || table.len() != 256 {
                    return Err(inconsistent("requantisers or tanh table length"));
                }
                for o in 0..outputs {
                    let r = requantizer(requant, o);
                    if !r.is_valid() {
                        return Err(inconsistent("a requantiser is out of range"));
                    }
                }
                let monotonic = table.windows(2).all(|p| (p[0] as i8) <= (p[1] as i8));
                if !monotonic || table.contains(&0x80) {
                    return Err(inconsistent("tanh table is not a monotonic ±127 table"));
                }
            } else if !requant.is_empty() || !table.is_empty() {
                return Err(inconsistent("the output layer has requantisers"));
            }
            Ok(())
        }
        _ => Err(inconsistent("layers mix int8 and f32")),
    }
}

/// The `o`-th requantiser of a layer's `requant` bytes (`m = 0`, `s = 1` past their end).
#[inline]
pub(crate) fn requantizer(requant: &[u8], o: usize) -> Requantizer {
    match requant.get(5 * o..5 * o + 5) {
        Some(&[a, b, c, d, s]) => stored_requantizer([a, b, c, d, s]),
        _ => Requantizer {
            multiplier: 0,
            shift: 1,
        },
    }
}

/// A requantiser from its five stored bytes: the multiplier, little-endian, then the shift.
#[inline(always)]
pub(crate) fn stored_requantizer([a, b, c, d, s]: [u8; 5]) -> Requantizer {
    Requantizer {
        multiplier: i32::from_le_bytes([a, b, c, d]),
        shift: s,
    }
}

#[cfg(test)]
pub(crate) mod testing;

#[cfg(test)]
mod tests {
    use super::testing::{Lcg, TestModel, encode_vec};
    use super::*;

    fn all_models() -> std::vec::Vec<TestModel> {
        let mut v = std::vec::Vec::new();
        for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
            for int8 in [true, false] {
                v.push(TestModel::new(arch, int8, 5));
            }
        }
        v
    }

    #[test]
    fn models_round_trip_and_borrow_their_bytes() {
        for t in all_models() {
            let bytes = t.bytes();
            let m = Model::from_bytes(&bytes).unwrap();
            assert_eq!(m.blob(), &t.blob());
            assert_eq!(m.arch(), t.arch);
            assert_eq!(
                m.precision(),
                if t.int8 {
                    Precision::Int8
                } else {
                    Precision::F32
                }
            );
            // Zero copy: the weights are slices of the file.
            let range = bytes.as_ptr_range();
            let (Params::Int8 { weights, .. } | Params::F32 { weights, .. }) =
                m.network().output.params;
            assert!(range.contains(&weights.as_ptr()));
            let d = m.dims();
            assert_eq!((d.components, d.output_frames, d.audio_rows), (4, 3, 12));
            if t.arch.uses_audio() {
                assert_eq!(d.conv_lengths, [34, 16, 12, 6]);
            }
        }
    }

    #[test]
    fn centred_windows_stay_version_1_and_others_are_version_2() {
        // Centred windows are written as format version 1, byte for byte as before version 2.
        let t = TestModel::new(Arch::Multimodal, true, 4);
        let v1 = t.bytes();
        assert_eq!(u16::from_le_bytes([v1[4], v1[5]]), 1);
        let m = Model::from_bytes(&v1).unwrap();
        let d = m.dims();
        assert_eq!((d.audio_future, d.phone_future, d.output_future), (4, 2, 1));
        // The same model with a shorter future: version 2, and it loads as written.
        let live = Windows {
            audio_future: 1,
            phones_future: 0,
            output_future: 2,
            ..t.windows
        };
        let t2 = TestModel::with_windows(Arch::Multimodal, true, 4, live);
        let v2 = t2.bytes();
        assert_eq!(u16::from_le_bytes([v2[4], v2[5]]), 2);
        let m2 = Model::from_bytes(&v2).unwrap();
        assert_eq!(m2.blob().windows, live);
        let d2 = m2.dims();
        assert_eq!(
            (d2.audio_future, d2.phone_future, d2.output_future),
            (1, 0, 2)
        );
        // Version 2 needs no odd lengths: 10 audio frames (not r = 4 times an odd number), 4
        // phone frames, 2 output frames.
        let even = Windows {
            audio: 10,
            phones: 4,
            output: 2,
            audio_future: 0,
            phones_future: 1,
            output_future: 1,
        };
        let t3 = TestModel::with_windows(Arch::Multimodal, false, 4, even);
        assert_eq!(Model::from_bytes(&t3.bytes()).unwrap().blob().windows, even);
        // Version 1 still requires them: the same even windows stored as version 1 are refused.
        let blob = t3.blob().map_windows(|w| WindowsV1 {
            audio: w.audio,
            phones: w.phones,
            output: w.output,
        });
        let mut buf = std::vec![0u8; 1 << 16];
        let n = postcard::to_slice(&blob, &mut buf[HEADER_LEN..])
            .unwrap()
            .len();
        let crc = crc32(&buf[HEADER_LEN..HEADER_LEN + n]);
        buf[0..4].copy_from_slice(&MAGIC);
        buf[4..6].copy_from_slice(&1u16.to_le_bytes());
        buf[8..12].copy_from_slice(&(n as u32).to_le_bytes());
        buf[12..16].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(
            Model::from_bytes(&buf[..HEADER_LEN + n]),
            Err(inconsistent(
                "windows: audio must be the ratio times an odd number, phone and output odd"
            ))
        );
        // A version 2 payload labelled version 1 does not decode as a model.
        let mut relabelled = v2.clone();
        relabelled[4] = 1;
        assert!(Model::from_bytes(&relabelled).is_err());
    }

    #[test]
    fn a_colour_reference_makes_a_version_3_file_that_reads_back_and_is_checked() {
        let t = TestModel::new(Arch::Speech, true, 1);
        let blob = t.blob();
        let bands = usize::from(blob.mfsc.bands);
        let colour: std::vec::Vec<u8> = (0..bands)
            .flat_map(|b| (-5.0 + 0.1 * b as f32).to_le_bytes())
            .collect();
        let extras = Extras { colour: &colour };
        let mut buf = std::vec![0u8; t.bytes().len() + 4 * bands + 64];
        let n = encode_with(&blob, &extras, &mut buf).unwrap();
        let bytes = buf[..n].to_vec();
        assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), 3);
        let m = Model::from_bytes(&bytes).unwrap();
        assert_eq!(m.colour_reference(), Some(&colour[..]));
        assert_eq!(m.blob(), &blob);
        // Without extras the file is what `encode` always wrote, and has no reference.
        let plain_bytes = t.bytes();
        let plain = Model::from_bytes(&plain_bytes).unwrap();
        assert_eq!(plain.colour_reference(), None);
        assert!(plain.extras().is_none());
        let written = encode_with(&blob, &Extras::NONE, &mut buf).unwrap();
        assert_eq!(buf[..written], t.bytes()[..]);
        // Wrong length, out-of-range values, a text model with one: refused, named.
        let short = Extras {
            colour: &colour[..colour.len() - 4],
        };
        let n = encode_with(&blob, &short, &mut buf).unwrap();
        assert_eq!(
            Model::from_bytes(&buf[..n]),
            Err(Error::ModelInconsistent {
                what: "colour reference (one f32 per band)"
            })
        );
        let mut nan = colour.clone();
        nan[..4].copy_from_slice(&f32::NAN.to_le_bytes());
        let n = encode_with(&blob, &Extras { colour: &nan }, &mut buf).unwrap();
        assert_eq!(
            Model::from_bytes(&buf[..n]),
            Err(Error::ModelOutOfRange {
                what: "colour reference (one f32 per band)"
            })
        );
        let text = TestModel::new(Arch::Text, true, 1);
        let mut buf = std::vec![0u8; text.bytes().len() + 4 * bands + 64];
        let text_blob = text.blob();
        let n = encode_with(&text_blob, &extras, &mut buf).unwrap();
        assert_eq!(
            Model::from_bytes(&buf[..n]),
            Err(Error::ModelInconsistent {
                what: "a colour reference in a model that reads no audio"
            })
        );
    }

    #[test]
    fn header_faults_are_named() {
        let t = TestModel::new(Arch::Multimodal, true, 1);
        let good = t.bytes();
        let mut b = good.clone();
        b[0] = b'X';
        assert_eq!(Model::from_bytes(&b), Err(Error::ModelBadMagic));
        assert_eq!(Model::from_bytes(b"PK\x03\x04"), Err(Error::ModelBadMagic));
        let mut b = good.clone();
        b[4] = 9;
        assert_eq!(
            Model::from_bytes(&b),
            Err(Error::ModelVersion {
                found: 9,
                supported: 3
            })
        );
        for cut in [0, 3, 15, 16, 17, good.len() / 2, good.len() - 1] {
            assert!(
                matches!(
                    Model::from_bytes(&good[..cut]),
                    Err(Error::ModelTruncated { .. })
                ),
                "cut at {cut}"
            );
        }
        for (at, bit) in [(6, 2), (6, 0x80), (7, 1)] {
            let mut b = good.clone();
            b[at] |= bit;
            assert!(
                matches!(
                    Model::from_bytes(&b),
                    Err(Error::ModelInconsistent { what }) if what.contains("flags")
                ),
                "byte {at}"
            );
        }
        // The signed flag without the 64 bytes of a signature: truncated.
        let mut b = good.clone();
        b[6] = 1;
        assert!(matches!(
            Model::from_bytes(&b),
            Err(Error::ModelTruncated { .. })
        ));
        let mut b = good.clone();
        b.push(0);
        assert_eq!(
            Model::from_bytes(&b),
            Err(Error::ModelInconsistent {
                what: "bytes after the payload"
            })
        );
        let mut b = good.clone();
        let last = b.len() - 1;
        b[last] ^= 1;
        assert!(matches!(
            Model::from_bytes(&b),
            Err(Error::ModelChecksum { .. })
        ));
        // A payload that is not a model, with a valid checksum.
        let mut b = good[..HEADER_LEN].to_vec();
        b.extend([0xFF; 40]);
        b[8..12].copy_from_slice(&40u32.to_le_bytes());
        let crc = crc32(&b[HEADER_LEN..]);
        b[12..16].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(Model::from_bytes(&b), Err(Error::ModelCorrupt));
        let msg = std::format!(
            "{}",
            Error::ModelChecksum {
                stored: 1,
                computed: 2
            }
        );
        assert!(msg.contains("damaged"), "{msg}");
    }

    /// `bytes` signed with the key pair of `seed`, as `speechface sign` does it.
    #[cfg(feature = "signatures")]
    fn signed(bytes: &[u8], seed: u8) -> (std::vec::Vec<u8>, [u8; PUBLIC_KEY_LEN]) {
        let kp = ed25519_compact::KeyPair::from_seed(ed25519_compact::Seed::new([seed; 32]));
        let mut b = bytes.to_vec();
        b[6] |= FLAG_SIGNED as u8;
        let sig = kp.sk.sign(&b, None);
        b.extend_from_slice(sig.as_ref());
        (b, *kp.pk)
    }

    #[cfg(feature = "signatures")]
    #[test]
    fn signed_models_load_only_with_their_key_and_unchanged() {
        let t = TestModel::new(Arch::Multimodal, true, 6);
        let plain = t.bytes();
        let (good, key) = signed(&plain, 1);
        let (_, other_key) = signed(&plain, 2);
        let m = Model::from_bytes_signed(&good, &key).expect("its own key");
        assert_eq!(m.blob(), &t.blob());
        // Without a required signature the file loads as any other.
        assert!(Model::from_bytes(&good).is_ok());
        assert_eq!(
            split(&good).unwrap().1.map(<[u8]>::len),
            Some(SIGNATURE_LEN)
        );
        assert_eq!(
            Model::from_bytes_signed(&plain, &key),
            Err(Error::ModelUnsigned)
        );
        assert_eq!(
            Model::from_bytes_signed(&good, &other_key),
            Err(Error::ModelSignature)
        );
        // Tampered with and re-checksummed: the checksum passes, the signature does not.
        let mut evil = good.clone();
        let n = evil.len() - SIGNATURE_LEN;
        let at = n - 7;
        evil[at] ^= 0x01;
        let crc = crc32(&evil[HEADER_LEN..n]);
        evil[12..16].copy_from_slice(&crc.to_le_bytes());
        assert!(
            Model::from_bytes(&evil).is_ok(),
            "a valid model, but not the signed one"
        );
        assert_eq!(
            Model::from_bytes_signed(&evil, &key),
            Err(Error::ModelSignature)
        );
        // A changed signature, a flag cleared to pass the file off as unsigned, a cut.
        let mut b = good.clone();
        let last = b.len() - 1;
        b[last] ^= 0x40;
        assert_eq!(
            Model::from_bytes_signed(&b, &key),
            Err(Error::ModelSignature)
        );
        let mut b = good.clone();
        b[6] = 0;
        assert!(matches!(
            Model::from_bytes_signed(&b, &key),
            Err(Error::ModelInconsistent { .. })
        ));
        assert!(matches!(
            Model::from_bytes_signed(&good[..good.len() - 1], &key),
            Err(Error::ModelTruncated { .. })
        ));
        // Random damage anywhere never passes the signature, and never panics.
        let mut rng = Lcg(5);
        for _ in 0..300 {
            let mut b = good.clone();
            let i = rng.next() as usize % b.len();
            b[i] ^= 1 << (rng.next() % 8);
            assert!(Model::from_bytes_signed(&b, &key).is_err(), "byte {i}");
        }
    }

    #[test]
    fn inconsistent_models_are_refused() {
        let t = TestModel::new(Arch::Multimodal, true, 2);
        let check = |edit: &dyn Fn(&mut Blob<'_>), want: fn(&Error) -> bool| {
            let mut blob = t.blob();
            edit(&mut blob);
            let bytes = encode_vec(&blob);
            let got = Model::from_bytes(&bytes);
            assert!(matches!(&got, Err(e) if want(e)), "{got:?}");
        };
        let inc = |e: &Error| matches!(e, Error::ModelInconsistent { .. });
        check(&|b| b.network.output.outputs = 11, inc);
        check(&|b| b.windows.output = 4, inc);
        check(&|b| b.windows.audio_future = 12, inc);
        check(&|b| b.windows.phones_future = 5, inc);
        check(&|b| b.windows.output_future = 3, inc);
        check(&|b| b.windows.audio = 10, inc);
        check(&|b| b.phones = "aa ae", inc);
        check(&|b| b.landmarks = 68, inc);
        check(&|b| b.shape.components = 5, inc);
        let range = |e: &Error| matches!(e, Error::ModelOutOfRange { .. });
        check(&|b| b.zscore.std = &[0; 160], range);
        check(&|b| b.network.conv[1].channels = 5, inc);
        check(&|b| b.network.speech[0].inputs = 35, inc);
        check(&|b| b.network.arch = Arch::Speech, inc);
        check(&|b| b.network.audio_inv_scale = f32::NAN, range);
        check(
            &|b| {
                if let Params::Int8 { table, .. } = &mut b.network.text[0].params {
                    *table = &[0u8; 255];
                }
            },
            inc,
        );
        check(
            &|b| {
                if let Params::Int8 { requant, .. } = &mut b.network.text[1].params {
                    *requant = &[0u8; 40]; // shift 0
                }
            },
            inc,
        );
        let f = TestModel::new(Arch::Multimodal, false, 2);
        let mut mixed = t.blob();
        mixed.network.speech[0].params = f.blob().network.speech[0].params;
        let bytes = encode_vec(&mixed);
        assert_eq!(
            Model::from_bytes(&bytes),
            Err(Error::ModelInconsistent {
                what: "layers mix int8 and f32"
            })
        );
        check(
            &|b| b.network.text[0].activation = Activation::Linear,
            |e| matches!(e, Error::UnsupportedOperator { .. }),
        );
        check(&|b| b.windows.phones = 65, |e| {
            matches!(e, Error::UnsupportedPreset { .. })
        });
        check(&|b| b.mfsc.sample_rate = 12_345, |e| {
            matches!(e, Error::UnsupportedSampleRate { rate: 12_345 })
        });
    }

    #[test]
    fn unknown_enum_variants_are_unsupported_operators() {
        // The architecture is the first field of `network`; find it by re-encoding with each
        // variant and patching the byte that differs to an unknown variant.
        let t = TestModel::new(Arch::Speech, true, 3);
        let a = t.bytes();
        let mut blob = t.blob();
        blob.network.arch = Arch::Text;
        let b = encode_vec(&blob);
        let at = (HEADER_LEN..a.len()).find(|&i| a[i] != b[i]).unwrap();
        let mut bad = a.clone();
        bad[at] = 7;
        let crc = crc32(&bad[HEADER_LEN..]);
        bad[12..16].copy_from_slice(&crc.to_le_bytes());
        assert!(matches!(
            Model::from_bytes(&bad),
            Err(Error::UnsupportedOperator { .. })
        ));
    }

    #[test]
    fn random_damage_never_panics() {
        // Mutations behind a valid checksum reach the decoder and the checks.
        let t = TestModel::new(Arch::Multimodal, true, 4);
        let good = t.bytes();
        let mut rng = Lcg(99);
        let mut loaded = 0;
        for _ in 0..3000 {
            let mut b = good.clone();
            for _ in 0..1 + rng.next() % 4 {
                let i = HEADER_LEN + rng.next() as usize % (b.len() - HEADER_LEN);
                b[i] = rng.next() as u8;
            }
            let crc = crc32(&b[HEADER_LEN..]);
            b[12..16].copy_from_slice(&crc.to_le_bytes());
            if Model::from_bytes(&b).is_ok() {
                loaded += 1;
            }
        }
        // Most single-byte changes land in weights, which are any value but −128.
        assert!(loaded > 100, "{loaded}");
    }
}

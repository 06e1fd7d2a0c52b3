//! Reading WAV files (with `hound`): mono PCM at a supported rate, nothing resampled.

use std::path::{Path, PathBuf};

use speechface::mfsc::{SUPPORTED_SAMPLE_RATES, Samples};

use crate::Error;

/// Audio samples as stored: 16-bit files stay integers (the runtime divides by 32768), every
/// other format becomes `f32` in `[-1, 1)`.
#[derive(Debug, Clone, PartialEq)]
pub enum Pcm {
    /// 16-bit integer PCM.
    I16(Vec<i16>),
    /// Float samples (from 8/24/32-bit integer or 32-bit float files).
    F32(Vec<f32>),
}

/// A mono recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Audio {
    /// Where it was read from (for error messages).
    pub path: PathBuf,
    /// Sample rate in Hz: one of the runtime's supported rates.
    pub sample_rate: u32,
    /// The samples.
    pub pcm: Pcm,
}

impl Audio {
    /// The samples, as the runtime takes them.
    pub fn samples(&self) -> Samples<'_> {
        match &self.pcm {
            Pcm::I16(s) => Samples::I16(s),
            Pcm::F32(s) => Samples::F32(s),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples().len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The samples as `f64` in `[-1, 1)`, as the runtime reads them (16-bit divided by 32768).
    pub fn to_f64(&self) -> Vec<f64> {
        match &self.pcm {
            Pcm::I16(s) => s.iter().map(|&v| f64::from(v) / 32768.0).collect(),
            Pcm::F32(s) => s.iter().map(|&v| f64::from(v)).collect(),
        }
    }

    /// Duration in seconds.
    pub fn seconds(&self) -> f64 {
        self.len() as f64 / f64::from(self.sample_rate)
    }
}

/// Reads a mono WAV file, checking its rate against the runtime's supported set, its length
/// against its header, and float samples for NaN and infinity.
pub fn read(path: &Path) -> Result<Audio, Error> {
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    read_from(std::io::BufReader::new(file), path)
}

/// [`read`] on a WAV file's bytes (`path` names it in errors). Whatever the bytes, the result is
/// audio or an error, never a panic (fuzzed and mutation-tested).
pub fn parse(bytes: &[u8], path: &Path) -> Result<Audio, Error> {
    read_from(std::io::Cursor::new(bytes), path)
}

fn read_from<R: std::io::Read>(source: R, path: &Path) -> Result<Audio, Error> {
    let wav_err = |source| Error::Wav {
        path: path.to_owned(),
        source,
    };
    let reader = hound::WavReader::new(source).map_err(|e| match e {
        // A header cut short is a bad WAV file, not an I/O failure.
        e if is_short_read(&e) => wav_err(e),
        hound::Error::IoError(source) => Error::Io {
            path: path.to_owned(),
            source,
        },
        other => wav_err(other),
    })?;
    let spec = reader.spec();
    if spec.channels != 1 {
        return Err(Error::NotMono {
            path: path.to_owned(),
            channels: spec.channels,
        });
    }
    if !SUPPORTED_SAMPLE_RATES.contains(&spec.sample_rate) {
        return Err(Error::Runtime {
            path: path.to_owned(),
            source: speechface::Error::UnsupportedSampleRate {
                rate: spec.sample_rate,
            },
        });
    }
    let declared = u64::from(reader.len());
    let truncated = |read: usize| Error::TruncatedWav {
        path: path.to_owned(),
        declared,
        read: read as u64,
    };
    let pcm = match (spec.sample_format, spec.bits_per_sample) {
        (hound::SampleFormat::Int, 16) => {
            Pcm::I16(collect(reader.into_samples::<i16>(), &truncated, &wav_err)?)
        }
        (hound::SampleFormat::Int, bits @ (8 | 24 | 32)) => {
            let scale = 1.0 / f64::from(1u32 << (bits - 1));
            let ints = collect(reader.into_samples::<i32>(), &truncated, &wav_err)?;
            Pcm::F32(
                ints.into_iter()
                    .map(|s| (f64::from(s) * scale) as f32)
                    .collect(),
            )
        }
        (hound::SampleFormat::Float, 32) => {
            let floats = collect(reader.into_samples::<f32>(), &truncated, &wav_err)?;
            if let Some((index, &value)) = floats.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::NonFiniteSample {
                    path: path.to_owned(),
                    index,
                    seconds: index as f64 / f64::from(spec.sample_rate),
                    value,
                });
            }
            Pcm::F32(floats)
        }
        (format, bits) => {
            let format = if format == hound::SampleFormat::Int {
                "integer"
            } else {
                "float"
            };
            return Err(Error::SampleFormat {
                path: path.to_owned(),
                bits,
                format,
            });
        }
    };
    Ok(Audio {
        path: path.to_owned(),
        sample_rate: spec.sample_rate,
        pcm,
    })
}

fn collect<T, R: std::io::Read>(
    samples: hound::WavIntoSamples<R, T>,
    truncated: &dyn Fn(usize) -> Error,
    other: &dyn Fn(hound::Error) -> Error,
) -> Result<Vec<T>, Error>
where
    T: hound::Sample,
{
    let mut out = Vec::new();
    for s in samples {
        match s {
            Ok(v) => out.push(v),
            Err(e) if is_short_read(&e) => return Err(truncated(out.len())),
            Err(e) => return Err(other(e)),
        }
    }
    Ok(out)
}

/// Whether hound's error means the data ended early: it says "Failed to read enough bytes."
/// (an `io::Error` of kind `Other`) or reports an unexpected end of file.
fn is_short_read(e: &hound::Error) -> bool {
    match e {
        hound::Error::IoError(io) => {
            io.kind() == std::io::ErrorKind::UnexpectedEof
                || io.to_string().contains("enough bytes")
        }
        _ => false,
    }
}

/// Writes 16-bit mono PCM (for tests and tools that make audio).
pub fn write_i16(path: &Path, sample_rate: u32, samples: &[i16]) -> Result<(), Error> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let io = |e: hound::Error| match e {
        hound::Error::IoError(source) => Error::Io {
            path: path.to_owned(),
            source,
        },
        other => Error::Wav {
            path: path.to_owned(),
            source: other,
        },
    };
    let mut w = hound::WavWriter::create(path, spec).map_err(io)?;
    for &s in samples {
        w.write_sample(s).map_err(io)?;
    }
    w.finalize().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_files::tmp_path as tmp;

    fn write_spec(
        path: &Path,
        spec: hound::WavSpec,
        f: impl FnOnce(&mut hound::WavWriter<std::io::BufWriter<std::fs::File>>),
    ) {
        let mut w = hound::WavWriter::create(path, spec).unwrap();
        f(&mut w);
        w.finalize().unwrap();
    }

    fn spec(rate: u32, channels: u16, bits: u16, format: hound::SampleFormat) -> hound::WavSpec {
        hound::WavSpec {
            channels,
            sample_rate: rate,
            bits_per_sample: bits,
            sample_format: format,
        }
    }

    #[test]
    fn sixteen_bit_round_trips() {
        let p = tmp("a.wav");
        write_i16(&p, 16_000, &[0, 1, -2, i16::MAX, i16::MIN]).unwrap();
        let a = read(&p).unwrap();
        assert_eq!(a.sample_rate, 16_000);
        assert_eq!(a.pcm, Pcm::I16(vec![0, 1, -2, i16::MAX, i16::MIN]));
    }

    #[test]
    fn other_formats_become_unit_floats() {
        let p = tmp("b.wav");
        write_spec(&p, spec(44_100, 1, 24, hound::SampleFormat::Int), |w| {
            for s in [0i32, 1 << 22, -(1 << 23)] {
                w.write_sample(s).unwrap();
            }
        });
        assert_eq!(read(&p).unwrap().pcm, Pcm::F32(vec![0.0, 0.5, -1.0]));
    }

    #[test]
    fn bad_files_give_errors_that_name_them() {
        let p = tmp("stereo.wav");
        write_spec(&p, spec(16_000, 2, 16, hound::SampleFormat::Int), |w| {
            w.write_sample(0i16).unwrap();
            w.write_sample(0i16).unwrap();
        });
        let e = read(&p).unwrap_err();
        assert!(matches!(e, Error::NotMono { channels: 2, .. }));
        assert!(e.to_string().contains("stereo.wav") && e.to_string().contains("sox"));

        let p = tmp("rate.wav");
        write_i16(&p, 12_345, &[0; 10]).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(
            e.contains("rate.wav") && e.contains("12345") && e.contains("16000"),
            "{e}"
        );

        let p = tmp("nan.wav");
        write_spec(&p, spec(16_000, 1, 32, hound::SampleFormat::Float), |w| {
            for s in [0.0f32, 0.5, f32::NAN, 0.1] {
                w.write_sample(s).unwrap();
            }
        });
        let e = read(&p).unwrap_err();
        assert!(matches!(e, Error::NonFiniteSample { index: 2, .. }), "{e}");

        let p = tmp("short.wav");
        write_i16(&p, 16_000, &[7; 1000]).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() - 501]).unwrap();
        let e = read(&p).unwrap_err();
        assert!(
            matches!(
                e,
                Error::TruncatedWav {
                    declared: 1000,
                    read: 749,
                    ..
                }
            ),
            "{e}"
        );

        let p = tmp("garbage.wav");
        std::fs::write(&p, b"RIFF\x10\0\0\0WAVEjunkjunk").unwrap();
        assert!(matches!(read(&p).unwrap_err(), Error::Wav { .. }));

        let e = read(Path::new("/nonexistent/x.wav")).unwrap_err();
        assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("/nonexistent/x.wav"));
    }
}

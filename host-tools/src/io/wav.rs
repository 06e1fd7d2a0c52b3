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
    Reader::open(path)?.read_all()
}

/// [`read`] on a WAV file's bytes (`path` names it in errors). Whatever the bytes, the result is
/// audio or an error, never a panic (fuzzed and mutation-tested).
pub fn parse(bytes: &[u8], path: &Path) -> Result<Audio, Error> {
    Reader::new(std::io::Cursor::new(bytes), path)?.read_all()
}

/// How a file's samples come out: 16-bit as integers, the rest as `f32` scaled by this.
#[derive(Debug, Clone, Copy)]
enum Kind {
    I16,
    Int(f64),
    F32,
}

/// A WAV file read a chunk at a time, with [`read`]'s checks, so memory does not grow with the
/// recording (what `animate` streams through).
pub struct Reader<R: std::io::Read> {
    inner: hound::WavReader<R>,
    path: PathBuf,
    kind: Kind,
    sample_rate: u32,
    declared: u64,
    done: u64,
}

impl Reader<std::io::BufReader<std::fs::File>> {
    /// Opens `path` and checks its header (mono, a supported rate, a sample format the runtime
    /// reads).
    pub fn open(path: &Path) -> Result<Self, Error> {
        let file = std::fs::File::open(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Reader::new(std::io::BufReader::new(file), path)
    }
}

impl<R: std::io::Read> Reader<R> {
    /// Reads the header from `source` (`path` names it in errors).
    pub fn new(source: R, path: &Path) -> Result<Self, Error> {
        let wav_err = |source| Error::Wav {
            path: path.to_owned(),
            source,
        };
        let inner = hound::WavReader::new(source).map_err(|e| match e {
            // A header cut short is a bad WAV file, not an I/O failure.
            e if is_short_read(&e) => wav_err(e),
            hound::Error::IoError(source) => Error::Io {
                path: path.to_owned(),
                source,
            },
            other => wav_err(other),
        })?;
        let spec = inner.spec();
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
        let kind = match (spec.sample_format, spec.bits_per_sample) {
            (hound::SampleFormat::Int, 16) => Kind::I16,
            (hound::SampleFormat::Int, bits @ (8 | 24 | 32)) => {
                Kind::Int(1.0 / f64::from(1u32 << (bits - 1)))
            }
            (hound::SampleFormat::Float, 32) => Kind::F32,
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
        Ok(Reader {
            sample_rate: spec.sample_rate,
            declared: u64::from(inner.len()),
            inner,
            path: path.to_owned(),
            kind,
            done: 0,
        })
    }

    /// Sample rate in Hz (one of the runtime's).
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Samples the header declares.
    pub fn declared(&self) -> u64 {
        self.declared
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// An empty buffer of the kind [`Reader::next_chunk`] fills: `I16` for 16-bit files.
    pub fn buffer(&self) -> Pcm {
        match self.kind {
            Kind::I16 => Pcm::I16(Vec::new()),
            _ => Pcm::F32(Vec::new()),
        }
    }

    /// Replaces `buf`'s samples with the next `n` (fewer at the end; none once all are read).
    /// Fails on a file shorter than its header says and on a NaN or infinite float sample.
    pub fn next_chunk(&mut self, n: usize, buf: &mut Pcm) -> Result<usize, Error> {
        let left = self.declared - self.done;
        let n = (n as u64).min(left) as usize;
        let fits = matches!(
            (self.kind, &*buf),
            (Kind::I16, Pcm::I16(_)) | (Kind::Int(_) | Kind::F32, Pcm::F32(_))
        );
        if !fits {
            *buf = self.buffer();
        }
        let (path, declared, done) = (&self.path, self.declared, self.done);
        let wav_err = |source| Error::Wav {
            path: path.to_owned(),
            source,
        };
        let truncated = |read: usize| Error::TruncatedWav {
            path: path.to_owned(),
            declared,
            read: done + read as u64,
        };
        match (self.kind, buf) {
            (Kind::I16, Pcm::I16(out)) => {
                out.clear();
                take(self.inner.samples::<i16>(), n, out, &truncated, &wav_err)?;
            }
            (Kind::Int(scale), Pcm::F32(out)) => {
                out.clear();
                let mut ints = Vec::with_capacity(n);
                take(
                    self.inner.samples::<i32>(),
                    n,
                    &mut ints,
                    &truncated,
                    &wav_err,
                )?;
                out.extend(ints.into_iter().map(|s| (f64::from(s) * scale) as f32));
            }
            (Kind::F32, Pcm::F32(out)) => {
                out.clear();
                take(self.inner.samples::<f32>(), n, out, &truncated, &wav_err)?;
                if let Some((i, &value)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    let index = (done as usize).saturating_add(i);
                    return Err(Error::NonFiniteSample {
                        path: path.to_owned(),
                        index,
                        seconds: index as f64 / f64::from(self.sample_rate),
                        value,
                    });
                }
            }
            // Made to fit above.
            _ => {}
        }
        self.done += n as u64;
        Ok(n)
    }

    /// Every remaining sample, as one recording.
    pub fn read_all(mut self) -> Result<Audio, Error> {
        // Chunks of a second at most, so a header declaring billions of samples costs only
        // what the file holds.
        let mut pcm = self.buffer();
        let mut chunk = self.buffer();
        while self.next_chunk(1 << 16, &mut chunk)? > 0 {
            match (&mut pcm, &chunk) {
                (Pcm::I16(all), Pcm::I16(c)) => all.extend_from_slice(c),
                (Pcm::F32(all), Pcm::F32(c)) => all.extend_from_slice(c),
                _ => {}
            }
        }
        Ok(Audio {
            path: self.path,
            sample_rate: self.sample_rate,
            pcm,
        })
    }
}

/// Appends up to `n` samples of `samples` to `out`.
fn take<T: hound::Sample, S: Iterator<Item = hound::Result<T>>>(
    samples: S,
    n: usize,
    out: &mut Vec<T>,
    truncated: &dyn Fn(usize) -> Error,
    other: &dyn Fn(hound::Error) -> Error,
) -> Result<(), Error> {
    for s in samples.take(n) {
        match s {
            Ok(v) => out.push(v),
            Err(e) if is_short_read(&e) => return Err(truncated(out.len())),
            Err(e) => return Err(other(e)),
        }
    }
    Ok(())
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
    fn a_reader_gives_the_file_in_chunks_and_finds_a_short_file_where_it_ends() {
        let p = tmp("chunks.wav");
        let x: Vec<i16> = (0..10_007)
            .map(|i| (i * 37 % 60_000 - 30_000) as i16)
            .collect();
        write_i16(&p, 16_000, &x).unwrap();
        let mut r = Reader::open(&p).unwrap();
        assert_eq!((r.sample_rate(), r.declared()), (16_000, 10_007));
        let (mut all, mut buf) = (Vec::new(), r.buffer());
        // A buffer of the wrong kind is replaced, not misread.
        let mut wrong = Pcm::F32(vec![1.0]);
        assert_eq!(r.next_chunk(7, &mut wrong).unwrap(), 7);
        assert_eq!(wrong, Pcm::I16(x[..7].to_vec()));
        all.extend_from_slice(&x[..7]);
        while r.next_chunk(1000, &mut buf).unwrap() > 0 {
            let Pcm::I16(c) = &buf else { panic!("16-bit") };
            assert!(c.len() <= 1000);
            all.extend_from_slice(c);
        }
        assert_eq!(all, x);
        // Cut the data short: the chunk that reaches the cut reports how much was there.
        let bytes = std::fs::read(&p).unwrap();
        let cut = tmp("chunks-cut.wav");
        std::fs::write(&cut, &bytes[..44 + 2 * 5000]).unwrap();
        let mut r = Reader::open(&cut).unwrap();
        let mut buf = r.buffer();
        let mut got = 0;
        let e = loop {
            match r.next_chunk(1000, &mut buf) {
                Ok(n) => got += n,
                Err(e) => break e,
            }
        };
        assert_eq!(got, 5000);
        assert!(
            matches!(
                e,
                Error::TruncatedWav {
                    declared: 10_007,
                    read: 5000,
                    ..
                }
            ),
            "{e}"
        );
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

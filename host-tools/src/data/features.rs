//! Training features: the runtime's MFSC over whole files, and their CSV form.

use std::io::Write;
use std::path::Path;

use speechface::mfsc::{self, MfscConfig};

use crate::Error;
use crate::io::wav::Audio;

/// MFSC frames of one recording, row-major (`frames × bands`).
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    /// Bands per frame.
    pub bands: usize,
    /// Audio frames per video frame.
    pub ratio: usize,
    /// `frames × bands` values.
    pub data: Vec<f32>,
}

impl Features {
    /// Number of audio frames.
    pub fn frames(&self) -> usize {
        self.data.len().checked_div(self.bands).unwrap_or(0)
    }

    /// Frame `j`'s bands.
    pub fn frame(&self, j: usize) -> &[f32] {
        &self.data[j * self.bands..(j + 1) * self.bands]
    }

    /// The first `rows` frames z-scored per band, `(v − mean) / std` in `f32` (the definition the
    /// runtime's `Model::normalise` shares), rows past the end repeating the last frame;
    /// `[rows, bands]` row-major.
    pub fn zscored(&self, rows: usize, mean: &[f32], std: &[f32]) -> Vec<f32> {
        let mut out = Vec::with_capacity(rows * self.bands);
        for j in 0..rows {
            let frame = self.frame(j.min(self.frames().saturating_sub(1)));
            out.extend(
                frame
                    .iter()
                    .zip(mean)
                    .zip(std)
                    .map(|((v, m), s)| (v - m) / s),
            );
        }
        out
    }

    /// Writes one row per audio frame, the band values comma-separated, no header. Each value is
    /// written with at least 6 decimals and with as many as it needs to read back as the same
    /// `f32`: the CSV is lossless.
    pub fn write_csv(&self, path: &Path) -> Result<(), Error> {
        let io = |source| Error::Io {
            path: path.to_owned(),
            source,
        };
        let file = std::fs::File::create(path).map_err(io)?;
        let mut out = std::io::BufWriter::new(file);
        for j in 0..self.frames() {
            let mut line = String::with_capacity(self.bands * 11);
            for (b, v) in self.frame(j).iter().enumerate() {
                if b > 0 {
                    line.push(',');
                }
                push_lossless(&mut line, *v);
            }
            line.push('\n');
            out.write_all(line.as_bytes()).map_err(io)?;
        }
        out.flush().map_err(io)
    }
}

/// Computes the MFSC frames of `audio` with `config` (whose sample rate must be the audio's).
pub fn compute(audio: &Audio, config: &MfscConfig) -> Result<Features, Error> {
    let runtime = |source| Error::Runtime {
        path: audio.path.clone(),
        source,
    };
    if config.sample_rate != audio.sample_rate {
        return Err(runtime(speechface::Error::UnsupportedSampleRate {
            rate: audio.sample_rate,
        }));
    }
    let geometry = config.geometry().map_err(runtime)?;
    let mut data =
        Vec::with_capacity(geometry.frames_for(audio.len() as u64) as usize * geometry.bands);
    mfsc::extract(config, audio.samples(), |f| data.extend_from_slice(f.bands)).map_err(runtime)?;
    Ok(Features {
        bands: geometry.bands,
        ratio: geometry.ratio,
        data,
    })
}

/// Appends `v` with at least 6 decimals, losslessly (Rust's shortest round-trip form, padded).
fn push_lossless(line: &mut String, v: f32) {
    let shortest = v.to_string();
    let decimals = shortest.split_once('.').map_or(0, |(_, d)| d.len());
    if decimals >= 6 {
        line.push_str(&shortest);
    } else {
        line.push_str(&format!("{v:.6}"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_values_read_back_exactly() {
        for v in [
            -23.02585_f32,
            -12.5,
            0.0,
            1e-10,
            3.4028235e38,
            -0.000_123_456_79,
            7.0000005,
        ] {
            let mut s = String::new();
            push_lossless(&mut s, v);
            assert!(s.split_once('.').unwrap().1.len() >= 6, "{s}");
            assert_eq!(s.parse::<f32>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
    }
}

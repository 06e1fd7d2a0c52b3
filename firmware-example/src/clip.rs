//! Where audio comes from: [`AudioSource`], the trait a board's I2S or ADC driver implements,
//! and [`ClipSource`], which plays a WAV file from flash (the bundled clip, in QEMU).

/// A source of 16-bit mono samples at the model's rate, read in chunks as they arrive.
pub trait AudioSource {
    /// Why a read failed.
    type Error: defmt::Format;

    /// Fills the start of `buf` with the next samples and returns how many it wrote: `0` at the
    /// end of the signal. A driver blocks (or is called from its DMA interrupt) until a chunk is
    /// ready.
    fn read(&mut self, buf: &mut [i16]) -> Result<usize, Self::Error>;
}

/// What is wrong with a WAV file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, defmt::Format)]
pub enum WavError {
    /// Not RIFF/WAVE.
    NotWave,
    /// A chunk runs past the end of the file.
    Truncated,
    /// Not 16-bit PCM mono.
    Format,
    /// No `fmt ` or `data` chunk.
    Missing,
}

/// A 16-bit mono PCM WAV file in memory.
#[derive(Debug, Clone, Copy)]
pub struct Wav<'a> {
    /// Sample rate, Hz.
    pub sample_rate: u32,
    /// The sample bytes (little-endian `i16`).
    data: &'a [u8],
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes([*b.get(at)?, *b.get(at + 1)?]))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes([
        *b.get(at)?,
        *b.get(at + 1)?,
        *b.get(at + 2)?,
        *b.get(at + 3)?,
    ]))
}

impl<'a> Wav<'a> {
    /// Checks the header and finds the samples.
    pub fn parse(bytes: &'a [u8]) -> Result<Wav<'a>, WavError> {
        if bytes.get(0..4) != Some(b"RIFF") || bytes.get(8..12) != Some(b"WAVE") {
            return Err(WavError::NotWave);
        }
        let (mut at, mut rate, mut data) = (12usize, None, None);
        while at + 8 <= bytes.len() {
            let id = bytes.get(at..at + 4).ok_or(WavError::Truncated)?;
            let len = u32_at(bytes, at + 4).ok_or(WavError::Truncated)? as usize;
            let body = bytes.get(at + 8..at + 8 + len).ok_or(WavError::Truncated)?;
            match id {
                b"fmt " => {
                    let format = u16_at(body, 0).ok_or(WavError::Format)?;
                    let channels = u16_at(body, 2).ok_or(WavError::Format)?;
                    let bits = u16_at(body, 14).ok_or(WavError::Format)?;
                    if format != 1 || channels != 1 || bits != 16 {
                        return Err(WavError::Format);
                    }
                    rate = u32_at(body, 4);
                }
                b"data" => data = Some(body),
                _ => {}
            }
            at += 8 + len + (len & 1);
        }
        match (rate, data) {
            (Some(sample_rate), Some(data)) => Ok(Wav { sample_rate, data }),
            _ => Err(WavError::Missing),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.len() / 2
    }
}

/// Plays a [`Wav`] as an [`AudioSource`].
pub struct ClipSource<'a> {
    wav: Wav<'a>,
    next: usize,
}

impl<'a> ClipSource<'a> {
    /// From the first sample.
    pub fn new(wav: Wav<'a>) -> Self {
        ClipSource { wav, next: 0 }
    }
}

impl AudioSource for ClipSource<'_> {
    type Error = core::convert::Infallible;

    fn read(&mut self, buf: &mut [i16]) -> Result<usize, Self::Error> {
        let n = buf.len().min(self.wav.len().saturating_sub(self.next));
        let bytes = self
            .wav
            .data
            .get(2 * self.next..2 * (self.next + n))
            .unwrap_or(&[]);
        for (s, b) in buf.iter_mut().zip(bytes.chunks_exact(2)) {
            *s = i16::from_le_bytes([b[0], b[1]]);
        }
        self.next += n;
        Ok(n)
    }
}

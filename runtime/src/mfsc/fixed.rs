//! The integer front-end: the same MFSC as [`Mfsc`](super::Mfsc), computed without floating
//! point, for cores without an FPU (Cortex-M0+, M3, RISC-V RV32IMC), where every `f32`
//! operation is a library call.
//!
//! # Arithmetic
//! The steps of the [definition](super) in integers (every rounding is a floor or a stated
//! round-half-up, so the bits are the same on every machine, whatever multiplier it has):
//!
//! 1. **Samples** as Q15 integers (`i16` as is; `f32` repaired as the float path does, then
//!    `round(x·32768)` clamped to the `i16` range).
//! 2. **Pre-emphasis**, exact: `y·2³⁰ = 32 768·x[n] − 31 785·x[n−1]` (31 785/32 768 = 0.969 998
//!    for 0.97), in an `i32`. (Rounding `y` to Q15 here would add white noise at the input's own
//!    quantisation level after the filter that takes 30 dB off the low bands: their error on
//!    quiet frames reached 4 ln units that way.)
//! 3. **Window**, block floating point: the frame's samples shifted so that the largest has 28
//!    bits (`y·2^s`, `s = 28 − bits(peak)`, the peak's bits from `y ^ (y >> 31)`, so
//!    `−2²⁸ ≤ y·2^s < 2²⁸`), then `⌊y·2^s·w / 2¹⁶⌋` with the Hamming window in Q15
//!    (`round(w·32768)`, at most 32 767): below 2²⁷.
//! 4. **FFT**: the `N`-point real FFT as an `N/2`-point complex radix-2 FFT of the sample pairs
//!    (decimation in time; the windowed values are written straight to their bit-reversed
//!    places) and the real split, in 32-bit integers with Q15 twiddles (`round(·32768)`,
//!    clamped to ±32 767). The one product is `mulw(x, c) = ⌊x·c / 2¹⁶⌋` (half of `x·c`: Armv7E-M's
//!    `SMULWB`, a high-word multiply elsewhere, two 32-bit products on Armv6-M); a butterfly of `a`
//!    and `b` with `w` takes `t = (mulw(b_re, w_re) − mulw(b_im, w_im), mulw(b_re, w_im) +
//!    mulw(b_im, w_re))` (`b >> 1` for `w = 1`) and gives `(a >> 1) ± t`: each stage halves, so
//!    no value passes 29 bits. The split gives `X[k] = (E >> 1) − i·t` from `E = Z[k] + conj
//!    Z[N/2−k]` and `t` the same half product of `O = Z[k] − conj Z[N/2−k]` and `W^k`
//!    ([`crate::kernels::reference`] defines each step; on Armv7E-M `kernels::arm::fixed` runs
//!    them two stages at a time, the same bits).
//! 5. **Power** from the bins' components shifted so that the largest of the frame (its bits
//!    from `v ^ (v >> 31)`) has at most `(48 − log₂(N/2)) / 2` bits (20 at 512 points): `p =
//!    re² + im²` exact in 64 bits; the **filterbank** with Q14 weights (`w` and `16 384 − w`),
//!    summed exactly (each power's 32-bit halves apart, then joined): below 2⁶³.
//! 6. **Log**: `log₂` of each band from its leading bit and a 129-entry table of `log₂(1 + f)`
//!    (Q22, linear interpolation on 14 bits), plus the frame's exponent, times `ln 2` (Q30, the
//!    high word of one 32 × 32-bit product): `ln(E_b)` in Q20 (`2⁻²⁰` steps), handed out as
//!    `f32` (the conversion and the scaling by `2⁻²⁰` are correctly rounded: the same bits
//!    everywhere). Bands at or below the float path's floor `1e-10` give the float path's
//!    `ln(1e-10)` exactly.
//!
//! Against the `f32` front-end on the 16 bundled real clips the mean absolute difference is
//! about 1.2·10⁻⁴ ln units and the largest 0.032 (`tests/tests/mfsc_fixed.rs`; docs/mfsc.md).
//! On the Cortex-M4F it takes 29 544 instructions per frame (2026-12-18; 102 826 with the
//! first, radix-2 code in plain Rust).

use super::config::{ENERGY_FLOOR, Geometry, MAX_BANDS, MfscConfig};
use super::extractor::{Frame, Repairs};
use super::filterbank::{self, NO_SEGMENT};
use crate::Error;
use crate::kernels::reference::{self, mulw, ones_abs, reversed};
use crate::kernels::{Aligned, fast};

/// The pre-emphasis coefficient in Q15: 31 785 / 32 768 = 0.969 998.
const PREEMPHASIS_Q15: i32 = 31_785;
/// Entries of the `log₂(1 + f)` table, `f = i / (LOG_TABLE − 1)`.
const LOG_TABLE: usize = 129;
/// Fraction bits of the table and of `log₂` values.
const LOG2_BITS: u32 = 22;
/// Fraction bits of the `ln` values handed out.
const LN_BITS: u32 = 20;
/// `ln 2` in Q30.
const LN2_Q30: i64 = 744_261_118;
/// Bits of the pre-emphasised samples after the frame's block-floating-point shift
/// (`−2²⁸ ≤ y < 2²⁸`), so that the windowed values going into the FFT stay below 2²⁷.
const SAMPLE_BITS: u32 = 28;
/// The largest Q15 window value, 32 767, so that each is a signed 16-bit operand (`SMULWB`'s).
const Q15_MAX: f64 = 32767.0;
/// Fraction bits of the filterbank's weights (`w` and `2¹⁴ − w`).
const WEIGHT_BITS: u32 = 14;
/// Bits of the largest spectral component squared into the band powers, for an `n`-point FFT:
/// a power is then at most `2^(2·bits + 1)`, and a band's sum of them, weighted by at most
/// `2^WEIGHT_BITS` over at most `n/2` bins, stays below 2⁶³ (20 bits at 512 points).
const fn component_bits(n: usize) -> u32 {
    (63 - WEIGHT_BITS - (n / 2).trailing_zeros() - 1) / 2
}

/// Streaming integer MFSC extractor for an FFT of `N` points: the API of
/// [`Mfsc`](super::Mfsc), the same framing and streaming guarantees (chunking never changes a
/// bit), integer arithmetic throughout (see the [module docs](self)). Its state is about
/// `14·N + 14·MAX_BANDS` bytes and a 516-byte log table (9 600 B for `N = 512`; the `f32` one's
/// is 9.2 KB).
#[derive(Clone)]
pub struct MfscFixed<const N: usize> {
    geometry: Geometry,
    /// Hamming window in Q15, `W` values then zeros.
    window: Aligned<[u16; N]>,
    /// The twiddles `W_N^k = (cos, −sin)(2πk/N)` for `k < N/2` in Q15, interleaved
    /// (`round(·32768)`; `k = 0`, which would need 32 768, is never read: it is the trivial
    /// butterfly).
    twiddles: Aligned<[i16; N]>,
    /// The Nyquist bin's filterbank segment (`NO_SEGMENT` when it is outside the filterbank);
    /// the interior bins' segments are `runs`.
    nyq_segment: u8,
    /// Per bin: the weight towards the upper filter of its segment, Q14 (`0 ..= 16384`).
    rise: [u16; N],
    /// Per segment `s ≤ bands`: the end of its interior bins (segment `s` is bins
    /// `runs[s − 1] .. runs[s]`, segment 0 from `inside.0`; an empty segment ends where the one
    /// before it does).
    runs: [u16; MAX_BANDS + 1],
    /// The interior bins (`1 ≤ k < N/2`) inside the filterbank: `inside.0 .. inside.1`.
    inside: (u16, u16),
    /// `log₂(1 + i/128)` in Q24.
    log2: [u32; LOG_TABLE],
    /// The last `N` pre-emphasised samples (Q15); sample `t` lives at `t mod N`.
    ring: [i32; N],
    /// FFT work buffer: `N/2` complex values as (re, im) pairs.
    fft: [i32; N],
    /// Band energies of the frame being computed.
    sums: [u64; MAX_BANDS],
    /// Their logarithms, handed out.
    bands: [f32; MAX_BANDS],
    /// `ln(1e-10)` as the float path computes it.
    floor_ln: f32,
    /// The previous (repaired) input sample, Q15.
    prev: i32,
    pushed: u64,
    next: u64,
    next_end: u64,
    last_repaired: Option<u64>,
    repairs: Repairs,
}

impl<const N: usize> MfscFixed<N> {
    /// Checks `config` and builds the extractor ([`Error::FftLenMismatch`] when the
    /// configuration needs another `N`).
    pub fn new(config: &MfscConfig) -> Result<Self, Error> {
        let geometry = Self::checked(config)?;
        let mut mfsc = Self::blank();
        mfsc.fill(config, geometry);
        Ok(mfsc)
    }

    /// [`new`](Self::new), built in place in `slot`: never moved, no temporary copy on the stack.
    pub fn new_in<'s>(
        slot: &'s mut Option<Self>,
        config: &MfscConfig,
    ) -> Result<&'s mut Self, Error> {
        let geometry = Self::checked(config)?;
        let mfsc = slot.insert(Self::blank());
        mfsc.fill(config, geometry);
        Ok(mfsc)
    }

    pub(crate) fn checked(config: &MfscConfig) -> Result<Geometry, Error> {
        let geometry = config.geometry()?;
        if geometry.fft_len != N {
            return Err(Error::FftLenMismatch {
                required: geometry.fft_len as u32,
                compiled: N as u32,
            });
        }
        Ok(geometry)
    }

    pub(crate) const fn blank() -> Self {
        MfscFixed {
            geometry: Geometry {
                hop: 1,
                window: 0,
                fft_len: N,
                offset: 0,
                ratio: 1,
                bands: 0,
            },
            window: Aligned([0; N]),
            twiddles: Aligned([0; N]),
            nyq_segment: NO_SEGMENT,
            rise: [0; N],
            runs: [0; MAX_BANDS + 1],
            inside: (0, 0),
            log2: [0; LOG_TABLE],
            ring: [0; N],
            fft: [0; N],
            sums: [0; MAX_BANDS],
            bands: [0.0; MAX_BANDS],
            floor_ln: 0.0,
            prev: 0,
            pushed: 0,
            next: 0,
            next_end: 0,
            last_repaired: None,
            repairs: Repairs {
                non_finite: 0,
                clipped: 0,
            },
        }
    }

    pub(crate) fn fill(&mut self, config: &MfscConfig, geometry: Geometry) {
        let w = geometry.window;
        let denom = (w - 1) as f64;
        self.window = Aligned([0; N]);
        for (n, v) in self.window.0.iter_mut().take(w).enumerate() {
            let phase = 2.0 * core::f64::consts::PI * n as f64 / denom;
            *v = libm::round((0.54 - 0.46 * libm::cos(phase)) * 32768.0).min(Q15_MAX) as u16;
        }
        self.twiddles = Aligned([0; N]);
        reference::twiddles_fixed(&mut self.twiddles.0);
        let mut rise = [0.0f32; N];
        // Each bin's segment, needed only here: tabulated into the FFT buffer's bytes (reset
        // below), not kept.
        let segment: &mut [u8] = bytemuck::cast_slice_mut(&mut self.fft[..]);
        let segment = segment.get_mut(..N).unwrap_or(&mut []);
        segment.fill(NO_SEGMENT);
        filterbank::tabulate(
            segment,
            &mut rise,
            N,
            config.sample_rate,
            geometry.bands,
            f64::from(config.f_lo),
            f64::from(config.f_hi_hz()),
        );
        for (r, &f) in self.rise.iter_mut().zip(&rise) {
            *r = libm::round(f64::from(f) * f64::from(1u32 << WEIGHT_BITS)) as u16;
        }
        let half = N / 2;
        self.nyq_segment = segment.get(half).copied().unwrap_or(NO_SEGMENT);
        let seg = segment.get(..half).unwrap_or(&[]);
        let lo = seg.iter().position(|&s| s != NO_SEGMENT).unwrap_or(half);
        let hi = seg
            .iter()
            .rposition(|&s| s != NO_SEGMENT)
            .map_or(lo, |k| k + 1)
            .max(lo);
        self.inside = (lo as u16, hi as u16);
        // The filterbank's segments only grow with the bin, and inside it every bin has one.
        self.runs = [lo as u16; MAX_BANDS + 1];
        for (k, &s) in seg.iter().enumerate().take(hi).skip(lo) {
            if let Some(end) = self.runs.get_mut(usize::from(s)) {
                *end = (k + 1) as u16;
            }
        }
        for s in 1..self.runs.len() {
            self.runs[s] = self.runs[s].max(self.runs[s - 1]);
        }
        for (i, v) in self.log2.iter_mut().enumerate() {
            let f = 1.0 + i as f64 / (LOG_TABLE - 1) as f64;
            *v = libm::round(libm::log2(f) * f64::from(1u32 << LOG2_BITS)) as u32;
        }
        self.floor_ln = libm::logf(ENERGY_FLOOR);
        self.geometry = geometry;
        self.ring = [0; N];
        self.fft = [0; N];
        self.reset();
    }

    /// The frame geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// Samples pushed since the start of the current signal.
    pub fn samples_pushed(&self) -> u64 {
        self.pushed
    }

    /// Frames emitted since the start of the current signal.
    pub fn frames_emitted(&self) -> u64 {
        self.next
    }

    /// Samples repaired since the extractor was created or reset.
    pub fn repairs(&self) -> Repairs {
        self.repairs
    }

    /// Forgets the current signal and the repair counts.
    pub fn reset(&mut self) {
        self.restart();
        self.repairs = Repairs::default();
    }

    fn restart(&mut self) {
        self.prev = 0;
        self.pushed = 0;
        self.next = 0;
        self.next_end = self.end_of(0);
        self.last_repaired = None;
    }

    /// Pushes 16-bit PCM samples; calls `on_frame` for every frame they complete. Returns the
    /// number of frames emitted.
    pub fn push_i16(&mut self, samples: &[i16], mut on_frame: impl FnMut(Frame<'_>)) -> usize {
        let mut rest = samples;
        let mut emitted = 0;
        while !rest.is_empty() {
            let (now, later) = rest.split_at(self.wanted(rest.len()));
            for &s in now {
                self.ingest(i32::from(s));
            }
            rest = later;
            emitted += self.emit_if_complete(&mut on_frame);
        }
        emitted
    }

    /// Pushes `f32` samples (nominally in `[-1, 1)`, repaired as [`Mfsc`](super::Mfsc) does,
    /// then rounded to Q15); calls `on_frame` for every frame they complete.
    pub fn push_f32(&mut self, samples: &[f32], mut on_frame: impl FnMut(Frame<'_>)) -> usize {
        let mut rest = samples;
        let mut emitted = 0;
        while !rest.is_empty() {
            let (now, later) = rest.split_at(self.wanted(rest.len()));
            for &x in now {
                let x = self.repair(x);
                let q = libm::roundf(x * 32768.0).clamp(-32768.0, 32767.0) as i32;
                self.ingest(q);
            }
            rest = later;
            emitted += self.emit_if_complete(&mut on_frame);
        }
        emitted
    }

    /// Ends the signal: emits the frames that reach past its end, then starts a new signal.
    pub fn finish(&mut self, mut on_frame: impl FnMut(Frame<'_>)) -> usize {
        let total = self.geometry.frames_for(self.pushed);
        let mut emitted = 0;
        while self.next < total {
            self.emit(&mut on_frame);
            emitted += 1;
        }
        self.restart();
        emitted
    }

    fn end_of(&self, j: u64) -> u64 {
        let end = self.geometry.frame_start(j) + self.geometry.window as i64;
        end.max(1) as u64
    }

    fn wanted(&self, available: usize) -> usize {
        let need = self.next_end.saturating_sub(self.pushed).max(1);
        if need < available as u64 {
            need as usize
        } else {
            available
        }
    }

    fn repair(&mut self, x: f32) -> f32 {
        if x.abs() <= 1.0 {
            return x;
        }
        self.last_repaired = Some(self.pushed);
        if x.is_finite() {
            self.repairs.clipped += 1;
            if x > 0.0 { 1.0 } else { -1.0 }
        } else {
            self.repairs.non_finite += 1;
            0.0
        }
    }

    /// Pre-emphasises one Q15 sample into the ring.
    #[inline]
    fn ingest(&mut self, x: i32) {
        // Exact: y · 2³⁰ (|y| < 2³¹).
        let y = x * 32768 - PREEMPHASIS_Q15 * self.prev;
        self.prev = x;
        if let Some(slot) = self.ring.get_mut(self.pushed as usize & (N - 1)) {
            *slot = y;
        }
        self.pushed += 1;
    }

    fn emit_if_complete(&mut self, on_frame: &mut impl FnMut(Frame<'_>)) -> usize {
        if self.pushed == self.next_end {
            self.emit(on_frame);
            1
        } else {
            0
        }
    }

    fn emit(&mut self, on_frame: &mut impl FnMut(Frame<'_>)) {
        let j = self.next;
        let start = self.geometry.frame_start(j);
        let repaired = self.last_repaired.is_some_and(|t| t as i64 >= start - 1);
        self.compute(start);
        let r = self.geometry.ratio as u64;
        self.next += 1;
        self.next_end = self.end_of(self.next);
        let bands = self.bands.get(..self.geometry.bands).unwrap_or(&[]);
        on_frame(Frame {
            index: j,
            video_frame: j / r,
            sub_frame: (j % r) as u32,
            bands,
            repaired,
        });
    }

    /// Window, FFT, power, filterbank and log of the frame starting at sample `start`.
    fn compute(&mut self, start: i64) {
        let bands = self.geometry.bands;
        let sums = self.sums.get_mut(..bands).unwrap_or(&mut []);
        sums.fill(0);
        // 1. The window's samples that exist: positions lo..hi; position t is the sample
        //    start + t, at (start + t) mod N in the ring.
        let w = self.geometry.window.min(N);
        let lo = (-start).clamp(0, w as i64) as usize;
        let hi = (self.pushed as i64 - start).clamp(lo as i64, w as i64) as usize;
        let base = start as u64 as usize;
        let ring = &self.ring;
        let at = |t: usize| ring[base.wrapping_add(t) & (N - 1)];
        // 2. Block floating point from the samples' peak: y·2^s has SAMPLE_BITS bits, and the
        //    windowed value ⌊y·2^s·w / 2¹⁶⌋ one less. `exponent`: data = true value · 2^exponent
        //    (y is true · 2³⁰, w true · 2¹⁵).
        //    The peak's bits from `ones_abs` (`−2^b ≤ y < 2^b`), over the window's samples in
        //    the ring: to its end, then from its start.
        let (wrapped, head) = ring.split_at(base.wrapping_add(lo) & (N - 1));
        let head = head.get(..hi - lo).unwrap_or(head);
        let wrapped = wrapped.get(..hi - lo - head.len()).unwrap_or(&[]);
        let peak_of = |run: &[i32]| run.iter().fold(0u32, |p, &y| p | ones_abs(y));
        let mut peak = peak_of(head) | peak_of(wrapped);
        if peak == 0 {
            if head.iter().chain(wrapped).all(|&y| y == 0) {
                let floor = self.floor_ln;
                self.bands.iter_mut().for_each(|b| *b = floor);
                return;
            }
            peak = 1; // only −1s
        }
        let s = SAMPLE_BITS as i32 - (32 - peak.leading_zeros() as i32);
        let (left, right) = (s.max(0) as u32, (-s).max(0) as u32);
        let mut exponent = 29 + s;
        // 3. The windowed values go straight to the bit-reversed places of their pairs (pairs
        //    of samples are the complex FFT's inputs); the rest is zero.
        let n = N / 2;
        let bits = n.trailing_zeros();
        let window = &self.window.0;
        let fft = &mut self.fft;
        let first = base & (N - 1);
        if lo == 0 && hi == w && w.is_multiple_of(2) && first.is_multiple_of(2) {
            // The whole window, in its two runs of whole pairs.
            let (w_head, w_wrapped) = window.split_at(head.len().min(N));
            let shift = (left, right);
            fast::window_fixed(head, w_head, shift, fft, 0, bits);
            fast::window_fixed(wrapped, w_wrapped, shift, fft, head.len() / 2, bits);
            for i in w / 2..n {
                let r = reversed(i, bits) & (n - 1);
                if let Some(slot) = fft.get_mut(2 * r..2 * r + 2) {
                    slot.fill(0);
                }
            }
        } else {
            let value = |t: usize| mulw((at(t) << left) >> right, i32::from(window[t & (N - 1)]));
            let get = |t: usize| if (lo..hi).contains(&t) { value(t) } else { 0 };
            for i in 0..n {
                let r = reversed(i, bits) & (n - 1);
                fft[2 * r] = get(2 * i);
                fft[2 * r + 1] = get(2 * i + 1);
            }
        }
        // 4. FFT (every stage halves), then the split, which also gathers the bins' largest
        //    component.
        exponent -= fast::fft_fixed::<N>(&mut self.fft, &self.twiddles.0);
        let mut top = split::<N>(&mut self.fft, &self.twiddles.0);
        // 5. Power and filterbank: the bins inside the filterbank, their components shifted so
        //    that the largest (of all bins) has at most `component_bits(N)` bits, so that a
        //    band's weighted sum of their powers stays below 2⁶³; bin by bin, each segment's
        //    two sums (its upper band's rising edge, its lower band's falling edge) in
        //    registers, added to the bands when the segment ends.
        let half = N / 2;
        let in_lo = usize::from(self.inside.0);
        let nyquist = self.fft.get(1).copied().unwrap_or(0);
        let nyq_segment = self.nyq_segment;
        if nyq_segment != NO_SEGMENT {
            top |= ones_abs(nyquist);
        }
        let drop = (32 - top.leading_zeros()).saturating_sub(component_bits(N));
        let total = |(lo, hi): (u64, u32)| lo + (u64::from(hi) << 32);
        let mut add = |s: usize, [up, down]: [(u64, u32); 2]| {
            if let Some(v) = sums.get_mut(s) {
                *v += total(up);
            }
            if let Some(v) = s.checked_sub(1).and_then(|b| sums.get_mut(b)) {
                *v += total(down);
            }
        };
        let mut k = in_lo;
        for (s, &end) in self.runs.iter().enumerate().take(bands + 1) {
            let end = usize::from(end);
            if end > k {
                let bins = self.fft.get(2 * k..2 * end).unwrap_or(&[]);
                let rise = self.rise.get(k..end).unwrap_or(&[]);
                add(s, fast::band_run_fixed(bins, rise, drop));
                k = end;
            }
        }
        if nyq_segment != NO_SEGMENT {
            let rise = self.rise.get(half..=half).unwrap_or(&[]);
            let run = reference::band_run_fixed(&[nyquist, 0], rise, drop);
            add(usize::from(nyq_segment), run);
        }
        // E_int = E_true · 2^(2·(exponent − drop) + WEIGHT_BITS)
        exponent = 2 * (exponent - drop as i32) + WEIGHT_BITS as i32;
        // 6. Logarithms.
        for (out, &e) in self.bands.iter_mut().zip(sums.iter()) {
            *out = ln(e, exponent, &self.log2, self.floor_ln);
        }
    }
}

/// `ln(e · 2^−exponent)` in Q20 as `f32`, or `floor` at or below `ln(1e-10)`: `log₂` from the
/// leading bit and the table (Q22, linear interpolation on the 14 bits below the index), times
/// `ln 2` (Q30) in one 32 × 32 → 64-bit product's high word; every step in 32-bit integers but
/// that one (`|log₂| < 2⁹`, so the Q22 value fits).
fn ln(e: u64, exponent: i32, table: &[u32; LOG_TABLE], floor: f32) -> f32 {
    if e == 0 {
        return floor;
    }
    let lead = 63 - e.leading_zeros() as i32;
    // The mantissa in [1, 2) as Q31 above its leading one: 7 bits of index, 24 of fraction.
    let m = if lead >= 31 {
        (e >> (lead - 31)) as u32
    } else {
        (e << (31 - lead)) as u32
    };
    let f = m & 0x7FFF_FFFF;
    let i = (f >> 24) as usize;
    let frac = (f >> 10) & 0x3FFF;
    let (a, b) = (
        table.get(i).copied().unwrap_or(0),
        table.get(i + 1).copied().unwrap_or(0),
    );
    let interp = a + (((b - a) * frac) >> 14);
    let log2 = ((lead - exponent) << LOG2_BITS) + interp as i32;
    // Q22 · Q30 → Q52 → Q20.
    let ln_q20 = ((i64::from(log2) * LN2_Q30) >> (LOG2_BITS + 30 - LN_BITS)) as i32;
    let v = ln_q20 as f32 * (1.0 / (1u32 << LN_BITS) as f32);
    if v > floor { v } else { floor }
}

/// The real split: from `Z`, the `N/2`-point complex FFT of the sample pairs, to `X[k]` for
/// `k = 0..N/2` (`X[0]` real in `buf[0]`, `X[N/2]` real in `buf[1]`), in place. With
/// `E = Z[k] + conj Z[N/2−k]`, `O = Z[k] − conj Z[N/2−k]` and `t = cmulw(O, W^k)` (half of
/// `W^k·O`): `X[k] = E/2 − i·t` and `X[N/2−k] = conj(E/2 + i·t)`, `E/2` as `E >> 1`; `X[N/4] =
/// conj Z[N/4]`. Returns the [`ones_abs`] of every component of `X[1] … X[N/2 − 1]`, or-ed.
fn split<const N: usize>(buf: &mut [i32; N], twiddles: &[i16; N]) -> u32 {
    let n = N / 2;
    let get = |buf: &[i32; N], i: usize| buf.get(i).copied().unwrap_or(0);
    let (z0r, z0i) = (get(buf, 0), get(buf, 1));
    // X[0] = Re Z0 + Im Z0, X[N/2] = Re Z0 − Im Z0.
    if let Some(s) = buf.get_mut(0..2) {
        s.copy_from_slice(&[z0r + z0i, z0r - z0i]);
    }
    let mut top = 0;
    if n >= 2
        && let Some([re, im]) = buf.get_mut(n..n + 2)
    {
        *im = -*im;
        top = ones_abs(*re) | ones_abs(*im);
    }
    let (low, high) = buf.split_at_mut(n);
    top |= fast::split_fixed(low, high, twiddles);
    top
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_reversal_reverses() {
        assert_eq!(reversed(0, 0), 0);
        for i in 0..256usize {
            assert_eq!(reversed(i, 8), (i as u8).reverse_bits() as usize, "{i}");
            assert_eq!(reversed(reversed(i, 8), 8), i);
        }
    }

    #[test]
    fn the_twiddles_are_the_unit_circle() {
        let mut f = MfscFixed::<512>::blank();
        f.fill(
            &MfscConfig::grid(16_000),
            MfscConfig::grid(16_000).geometry().unwrap(),
        );
        // Rounded to Q15 and clamped to ±32 767 (one step off where |cos| or |sin| is 1).
        for k in 1..256 {
            let (c, s) = (f.twiddles.0[2 * k], f.twiddles.0[2 * k + 1]);
            assert!(
                c.unsigned_abs() <= 32_767 && s.unsigned_abs() <= 32_767,
                "{k}"
            );
            let phase = 2.0 * core::f64::consts::PI * k as f64 / 512.0;
            assert!(
                (f64::from(c) / 32768.0 - libm::cos(phase)).abs() <= 1.0 / 32768.0,
                "cos {k}"
            );
            assert!(
                (f64::from(s) / 32768.0 + libm::sin(phase)).abs() <= 1.0 / 32768.0,
                "sin {k}"
            );
        }
    }
}

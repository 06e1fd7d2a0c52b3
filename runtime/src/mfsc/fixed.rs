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
//! 3. **Window**: `y·w` with the Hamming window in Q15 (`round(w·32768)`), exact in 47 bits,
//!    shifted (block floating point) by `bits(max |y|) + 15 − 27`: no value passes 27 bits.
//! 4. **FFT**: the `N`-point real FFT as an `N/2`-point complex radix-2 FFT of the sample pairs
//!    (decimation in time; the windowed values are written straight to their bit-reversed
//!    places) and the real split, in 32-bit integers with Q15 twiddles (`round(·32768)`). Each
//!    stage halves its outputs, so no value ever needs more than 30 bits; a complex product is
//!    `(⌊(a·c − b·d) / 2¹⁵⌋, ⌊(a·d + b·c) / 2¹⁵⌋)`, taken in 32-bit products on Armv6-M (no
//!    32 × 32 → 64-bit multiply there), in 64-bit ones elsewhere.
//! 5. **Power** `(2X_re)² + (2X_im)²` in 64 bits, shifted right so that `2·max²` of the frame's
//!    largest component fits `63 − 15 − log₂(N/2)` bits (40 at 512 points); the **filterbank**
//!    with Q15 weights (`w` and `32 768 − w`), summed exactly in 64 bits.
//! 6. **Log**: `log₂` of each band from its leading bit and a 129-entry table of `log₂(1 + f)`
//!    (Q24, linear interpolation), plus the frame's exponent, times `ln 2` (Q30): `ln(E_b)` in
//!    Q20 (`2⁻²⁰` steps), handed out as `f32` (the conversion and the scaling by `2⁻²⁰` are
//!    correctly rounded: the same bits everywhere). Bands at or below the float path's floor
//!    `1e-10` give the float path's `ln(1e-10)` exactly.
//!
//! Against the `f32` front-end on the 16 bundled real clips the mean absolute difference is
//! about 10⁻⁴ ln units and the largest 0.03 (`tests/tests/mfsc_fixed.rs`; docs/mfsc.md).

use super::config::{ENERGY_FLOOR, Geometry, MAX_BANDS, MfscConfig};
use super::extractor::{Frame, Repairs};
use super::filterbank::{self, NO_SEGMENT};
use crate::Error;

/// The pre-emphasis coefficient in Q15: 31 785 / 32 768 = 0.969 998.
const PREEMPHASIS_Q15: i32 = 31_785;
/// Entries of the `log₂(1 + f)` table, `f = i / (LOG_TABLE − 1)`.
const LOG_TABLE: usize = 129;
/// Fraction bits of the table and of `log₂` values.
const LOG2_BITS: u32 = 24;
/// Fraction bits of the `ln` values handed out.
const LN_BITS: u32 = 20;
/// `ln 2` in Q30.
const LN2_Q30: i64 = 744_261_118;
/// Bits of the largest windowed value going into the FFT.
const FFT_INPUT_BITS: u32 = 27;
/// Bits of the largest bin power summed into the bands for an `n`-point FFT: weighted by at
/// most 2¹⁵ and summed over at most `n/2` bins, a band stays below 2⁶³ (40 bits at 512 points).
const fn power_bits(n: usize) -> u32 {
    63 - 15 - (n / 2).trailing_zeros()
}

/// `x·w / 2¹⁵` rounded down, with `x = (xr, xi)` a value (`|xr|, |xi| < 2²⁹`) and `w = (wr, wi)`
/// a Q15 twiddle (`|wr|, |wi| ≤ 2¹⁵`): `(⌊(xr·wr − xi·wi) / 2¹⁵⌋, ⌊(xr·wi + xi·wr) / 2¹⁵⌋)`,
/// with 64-bit products where the core has a 32 × 32 → 64-bit multiply.
#[inline(always)]
#[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn cmul_q15(xr: i32, xi: i32, wr: i32, wi: i32) -> (i32, i32) {
    let (xr, xi, wr, wi) = (i64::from(xr), i64::from(xi), i64::from(wr), i64::from(wi));
    (
        ((xr * wr - xi * wi) >> 15) as i32,
        ((xr * wi + xi * wr) >> 15) as i32,
    )
}

/// [`cmul_q15`] on Armv6-M, which multiplies 32 × 32 → 32 bits only (of the Arm targets, only
/// Armv6-M lacks 32-bit atomics, hence the `cfg`): [`cmul_q15_halves`]. The same values
/// (tested).
#[inline(always)]
#[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
fn cmul_q15(xr: i32, xi: i32, wr: i32, wi: i32) -> (i32, i32) {
    cmul_q15_halves(xr, xi, wr, wi)
}

/// [`cmul_q15`] in 32-bit products: with `x = h·2¹⁵ + l`, `0 ≤ l < 2¹⁵`, `(a·w − b·v) / 2¹⁵ =
/// (h_a·w − h_b·v) + (l_a·w − l_b·v) / 2¹⁵`, whose first part is an integer, so the floor is
/// `(h_a·w − h_b·v) + ⌊(l_a·w − l_b·v) / 2¹⁵⌋`; no product or sum passes 2³¹.
#[inline(always)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
fn cmul_q15_halves(xr: i32, xi: i32, wr: i32, wi: i32) -> (i32, i32) {
    let (hr, lr) = (xr >> 15, xr & 0x7FFF);
    let (hi, li) = (xi >> 15, xi & 0x7FFF);
    (
        (hr * wr - hi * wi) + ((lr * wr - li * wi) >> 15),
        (hr * wi + hi * wr) + ((lr * wi + li * wr) >> 15),
    )
}

/// Streaming integer MFSC extractor for an FFT of `N` points: the API of
/// [`Mfsc`](super::Mfsc), the same framing and streaming guarantees (chunking never changes a
/// bit), integer arithmetic throughout (see the [module docs](self)). Its state is about
/// `15·N + 12·MAX_BANDS` bytes and a 516-byte log table (9.7 KB for `N = 512`; the `f32` one's
/// is 9.2 KB).
#[derive(Clone)]
pub struct MfscFixed<const N: usize> {
    geometry: Geometry,
    /// Hamming window in Q15, `W` values then zeros.
    window: [u16; N],
    /// The twiddles `W_N^k = (cos, −sin)(2πk/N)` for `k < N/2` in Q15, interleaved
    /// (`round(·32768)`; `k = 0`, which would need 32 768, is never read: it is the trivial
    /// butterfly).
    twiddles: [i16; N],
    /// Per bin `k = 0..=N/2`: its filterbank segment.
    segment: [u8; N],
    /// Per bin: the weight towards the upper filter of its segment, Q15 (`0 ..= 32768`).
    rise: [u16; N],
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
            window: [0; N],
            twiddles: [0; N],
            segment: [NO_SEGMENT; N],
            rise: [0; N],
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
        self.window = [0; N];
        for (n, v) in self.window.iter_mut().take(w).enumerate() {
            let phase = 2.0 * core::f64::consts::PI * n as f64 / denom;
            *v = libm::round((0.54 - 0.46 * libm::cos(phase)) * 32768.0) as u16;
        }
        self.twiddles = [0; N];
        let q15 = |v: f64| libm::round(v * 32768.0).clamp(-32768.0, 32767.0) as i16;
        for (k, pair) in self.twiddles.chunks_exact_mut(2).enumerate().skip(1) {
            let phase = 2.0 * core::f64::consts::PI * k as f64 / N as f64;
            pair.copy_from_slice(&[q15(libm::cos(phase)), q15(-libm::sin(phase))]);
        }
        let mut rise = [0.0f32; N];
        self.segment = [NO_SEGMENT; N];
        filterbank::tabulate(
            &mut self.segment,
            &mut rise,
            N,
            config.sample_rate,
            geometry.bands,
            f64::from(config.f_lo),
            f64::from(config.f_hi_hz()),
        );
        for (r, &f) in self.rise.iter_mut().zip(&rise) {
            *r = libm::round(f64::from(f) * 32768.0) as u16;
        }
        let half = N / 2;
        let seg = self.segment.get(..half).unwrap_or(&[]);
        let lo = seg.iter().position(|&s| s != NO_SEGMENT).unwrap_or(half);
        let hi = seg
            .iter()
            .rposition(|&s| s != NO_SEGMENT)
            .map_or(lo, |k| k + 1)
            .max(lo);
        self.inside = (lo as u16, hi as u16);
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
        // 1. The window's samples that exist: positions lo..hi, sample t = start + n at t mod N.
        let w = self.geometry.window.min(N) as i64;
        let lo = (-start).clamp(0, w) as usize;
        let hi = (self.pushed as i64 - start).clamp(lo as i64, w) as usize;
        let first = (start + lo as i64) as u64 as usize & (N - 1);
        let (tail, head) = self.ring.split_at_checked(first).unwrap_or((&[], &[]));
        // The ring from `first` to its end, then from its start: the samples in window order.
        let samples = head.iter().chain(tail).take(hi - lo);
        // 2. Block floating point from the samples' peak: y·w has at most bits(y) + 15 bits;
        //    shifted to FFT_INPUT_BITS. `exponent`: data = true value · 2^exponent (y·w is
        //    true · 2^45).
        let peak = samples.clone().fold(0u32, |p, &y| p | y.unsigned_abs());
        let mut exponent: i32 = 45;
        if peak == 0 {
            let floor = self.floor_ln;
            self.bands.iter_mut().for_each(|b| *b = floor);
            return;
        }
        let shift = (32 - peak.leading_zeros() as i32) + 15 - FFT_INPUT_BITS as i32;
        exponent -= shift;
        // 3. The windowed values go straight to their bit-reversed places (pairs of samples are
        //    the complex FFT's inputs); everything else is zero.
        self.fft = [0; N];
        let n = N / 2;
        let window = self.window.get(lo..hi).unwrap_or(&[]);
        let mut rev = BitReversed::new(n, lo / 2);
        for (k, (&y, &win)) in samples.zip(window).enumerate() {
            let v = i64::from(y) * i64::from(win);
            let v = if shift >= 0 { v >> shift } else { v << -shift } as i32;
            let pos = lo + k;
            if let Some(slot) = self.fft.get_mut(2 * rev.at(pos / 2) + (pos & 1)) {
                *slot = v;
            }
        }
        // 4. FFT (every stage halves), then the split (2X).
        exponent -= fft_halving::<N>(&mut self.fft, &self.twiddles);
        exponent += 1;
        split::<N>(&mut self.fft, &self.twiddles);
        // 5. Power and filterbank: the bins inside the filterbank, their power shifted so the
        //    largest fits `power_bits(N)` bits (from the largest component: p ≤ 2·max²), so that a
        //    band's weighted sum of them stays below 2⁶⁴.
        let half = N / 2;
        let (in_lo, in_hi) = (usize::from(self.inside.0), usize::from(self.inside.1));
        let bins = self.fft.get(2 * in_lo..2 * in_hi).unwrap_or(&[]);
        let nyquist = self.fft.get(1).copied().unwrap_or(0);
        let nyq_inside = self.segment.get(half).is_some_and(|&s| s != NO_SEGMENT);
        let mut top = bins.iter().fold(0u32, |p, v| p | v.unsigned_abs());
        if nyq_inside {
            top |= nyquist.unsigned_abs();
        }
        let drop = (2 * (32 - top.leading_zeros()) + 1).saturating_sub(power_bits(N));
        let segment = self.segment.get(in_lo..in_hi).unwrap_or(&[]);
        let rise = self.rise.get(in_lo..in_hi).unwrap_or(&[]);
        for ((pair, &seg), &up) in bins.chunks_exact(2).zip(segment).zip(rise) {
            let p = (square(pair[0]) + square(pair[1])) >> drop;
            add_bin(sums, seg, up, p);
        }
        if nyq_inside {
            let p = square(nyquist) >> drop;
            let seg = self.segment.get(half).copied().unwrap_or(NO_SEGMENT);
            let up = self.rise.get(half).copied().unwrap_or(0);
            add_bin(sums, seg, up, p);
        }
        // E_int = E_true · 2^(2·exponent − drop + 15)
        exponent = 2 * exponent - drop as i32 + 15;
        // 6. Logarithms.
        for (out, &e) in self.bands.iter_mut().zip(sums.iter()) {
            *out = ln(e, exponent, &self.log2, self.floor_ln);
        }
    }
}

/// Adds a bin of power `p` in segment `seg` (weight `up` in Q15 towards band `seg`, the rest
/// towards band `seg − 1`) to the band sums.
#[inline(always)]
fn add_bin(sums: &mut [u64], seg: u8, up: u16, p: u64) {
    let seg = usize::from(seg);
    if let Some(s) = sums.get_mut(seg) {
        *s += mul_u64_u16(p, up);
    }
    if let Some(s) = seg.checked_sub(1).and_then(|b| sums.get_mut(b)) {
        *s += mul_u64_u16(p, 32768 - up);
    }
}

/// `x²` for `|x| < 2³¹`, exactly, in 64 bits.
#[inline(always)]
fn square(x: i32) -> u64 {
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        let m = u64::from(x.unsigned_abs());
        m * m
    }
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        square_halves(x)
    }
}

/// [`square`] on Armv6-M: three 32-bit products of the 16-bit halves of `|x|`.
#[inline(always)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
fn square_halves(x: i32) -> u64 {
    let m = x.unsigned_abs();
    let (h, l) = (m >> 16, m & 0xFFFF);
    (u64::from(h * h) << 32) + (u64::from(h * l) << 17) + u64::from(l * l)
}

/// `p·w` exactly (`p < 2⁴⁸`, `w ≤ 2¹⁵`: below 2⁶³).
#[inline(always)]
fn mul_u64_u16(p: u64, w: u16) -> u64 {
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        p * u64::from(w)
    }
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_u64_u16_pieces(p, w)
    }
}

/// [`mul_u64_u16`] on Armv6-M: three 32-bit products of the 16-bit pieces of `p`.
#[inline(always)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
fn mul_u64_u16_pieces(p: u64, w: u16) -> u64 {
    let w = u32::from(w);
    let (a, b, c) = (
        (p >> 32) as u32,
        ((p >> 16) & 0xFFFF) as u32,
        (p & 0xFFFF) as u32,
    );
    (u64::from(a * w) << 32) + (u64::from(b * w) << 16) + u64::from(c * w)
}

/// Indices `0..n` (a power of two) in bit-reversed order, from a start, one step at a time:
/// `at(i)` for `i` counting up from the start is the reversal of `i`.
struct BitReversed {
    i: usize,
    r: usize,
    n: usize,
}

impl BitReversed {
    fn new(n: usize, from: usize) -> Self {
        let bits = n.trailing_zeros();
        let r = if bits == 0 {
            0
        } else {
            from.reverse_bits() >> (usize::BITS - bits)
        };
        BitReversed { i: from, r, n }
    }

    /// The reversal of `i` (`i` equal to the last one asked for, or one more).
    #[inline(always)]
    fn at(&mut self, i: usize) -> usize {
        if i != self.i {
            // One more: add one at the top of the reversed counter, carrying downwards.
            let mut bit = self.n >> 1;
            while bit != 0 && self.r & bit != 0 {
                self.r ^= bit;
                bit >>= 1;
            }
            self.r |= bit;
            self.i = i;
        }
        self.r
    }
}

/// `ln(e · 2^−exponent)` in Q20 as `f32`, or `floor` at or below `ln(1e-10)`.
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
    let frac = u64::from(f & 0x00FF_FFFF);
    let (a, b) = (
        u64::from(table.get(i).copied().unwrap_or(0)),
        u64::from(table.get(i + 1).copied().unwrap_or(0)),
    );
    let interp = a + (((b - a) * frac) >> 24);
    let log2 = (i64::from(lead - exponent) << LOG2_BITS) + interp as i64;
    // Q24 · Q30 → Q54 → Q20.
    let ln_q20 = (log2 * LN2_Q30) >> (LOG2_BITS + 30 - LN_BITS);
    let v = ln_q20 as f32 * (1.0 / (1u32 << LN_BITS) as f32);
    if v > floor { v } else { floor }
}

/// The `N/2`-point complex FFT of `buf` (pairs, **already in bit-reversed order**), in place,
/// each stage halving: returns the number of halvings (`log₂(N/2)`), so the output is the DFT
/// divided by `2^that`. `twiddles`: `W_N^k` for `k < N/2`, interleaved.
fn fft_halving<const N: usize>(buf: &mut [i32; N], twiddles: &[i16; N]) -> i32 {
    let n = N / 2;
    let mut stages = 0;
    let mut m = 1;
    while m < n {
        // Butterflies of span m; position p's twiddle W_{2m}^p = W_N^{p·step}; p = 0 is 1.
        let step = N / (2 * m);
        for group in buf.chunks_exact_mut(4 * m) {
            let (top, bottom) = group.split_at_mut(2 * m);
            let mut pairs = top.chunks_exact_mut(2).zip(bottom.chunks_exact_mut(2));
            if let Some((a, b)) = pairs.next() {
                let (ar, ai, br, bi) = (a[0], a[1], b[0], b[1]);
                a[0] = (ar + br) >> 1;
                a[1] = (ai + bi) >> 1;
                b[0] = (ar - br) >> 1;
                b[1] = (ai - bi) >> 1;
            }
            let ws = twiddles.chunks_exact(2).step_by(step).skip(1);
            for ((a, b), w) in pairs.zip(ws) {
                let (ar, ai, br, bi) = (a[0], a[1], b[0], b[1]);
                let (tr, ti) = cmul_q15(br, bi, i32::from(w[0]), i32::from(w[1]));
                a[0] = (ar + tr) >> 1;
                a[1] = (ai + ti) >> 1;
                b[0] = (ar - tr) >> 1;
                b[1] = (ai - ti) >> 1;
            }
        }
        m *= 2;
        stages += 1;
    }
    stages
}

/// The real split: from `Z`, the `N/2`-point complex FFT of the sample pairs, to `2X[k]` for
/// `k = 0..N/2` (`2X[0]` real in `buf[0]`, `2X[N/2]` real in `buf[1]`), in place.
fn split<const N: usize>(buf: &mut [i32; N], twiddles: &[i16; N]) {
    let n = N / 2;
    let get = |buf: &[i32; N], i: usize| buf.get(i).copied().unwrap_or(0);
    let (z0r, z0i) = (get(buf, 0), get(buf, 1));
    // 2X[0] = 2(Re Z0 + Im Z0), 2X[N/2] = 2(Re Z0 − Im Z0).
    if let Some(s) = buf.get_mut(0..2) {
        s.copy_from_slice(&[2 * (z0r + z0i), 2 * (z0r - z0i)]);
    }
    for k in 1..=n / 2 {
        let j = n - k;
        let (zkr, zki, zjr, zji) = (
            get(buf, 2 * k),
            get(buf, 2 * k + 1),
            get(buf, 2 * j),
            get(buf, 2 * j + 1),
        );
        // E = Z[k] + conj Z[j], O = Z[k] − conj Z[j]; 2X[k] = E − i·W^k·O.
        let (er, ei) = (zkr + zjr, zki - zji);
        let (or, oi) = (zkr - zjr, zki + zji);
        let w = |k: usize, i: usize| i32::from(twiddles.get(2 * k + i).copied().unwrap_or(0));
        let (wr, wi) = (w(k, 0), w(k, 1));
        // W·O, then −i·(W·O) = (Im, −Re).
        let (tr, ti) = cmul_q15(or, oi, wr, wi);
        let (xkr, xki) = (er + ti, ei - tr);
        // 2X[j] = conj(E) − i·W^j·conj(O)·… : by symmetry, 2X[N/2 − k] = conj(E') where
        // E' = Z[j] + conj Z[k] = conj(E) … computed directly from its own pair.
        let (er2, ei2) = (zjr + zkr, zji - zki);
        let (or2, oi2) = (zjr - zkr, zji + zki);
        let (vr, vi) = (w(j, 0), w(j, 1));
        let (tr2, ti2) = cmul_q15(or2, oi2, vr, vi);
        let (xjr, xji) = (er2 + ti2, ei2 - tr2);
        if let Some(s) = buf.get_mut(2 * k..2 * k + 2) {
            s.copy_from_slice(&[xkr, xki]);
        }
        if let Some(s) = buf.get_mut(2 * j..2 * j + 2) {
            s.copy_from_slice(&[xjr, xji]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_of_the_q15_product_agree() {
        let mut seed = 0x1234_5678u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        let wide = |xr: i32, xi: i32, wr: i32, wi: i32| {
            let (xr, xi, wr, wi) = (i64::from(xr), i64::from(xi), i64::from(wr), i64::from(wi));
            (
                ((xr * wr - xi * wi) >> 15) as i32,
                ((xr * wi + xi * wr) >> 15) as i32,
            )
        };
        let edges = [
            0,
            1,
            -1,
            0x7FFF,
            -0x8000,
            (1 << 29) - 1,
            -(1 << 29) + 1,
            12_345_678,
        ];
        let ws = [
            (-32768, 0),
            (0, -32768),
            (32767, -1),
            (23_170, -23_170),
            (1, 1),
        ];
        for &x in &edges {
            for &y in &edges {
                for (wr, wi) in ws {
                    assert_eq!(cmul_q15_halves(x, y, wr, wi), wide(x, y, wr, wi));
                }
            }
        }
        for _ in 0..200_000 {
            let (x, y) = ((next() as i32) >> 3, (next() as i32) >> 3); // |x| < 2^29
            let wr = ((next() % 65_536) as i32) - 32_768;
            let wi = ((next() % 65_536) as i32) - 32_768;
            assert_eq!(
                cmul_q15_halves(x, y, wr, wi),
                wide(x, y, wr, wi),
                "{x} {y} {wr} {wi}"
            );
            assert_eq!(cmul_q15(x, y, wr, wi), wide(x, y, wr, wi));
        }
    }

    #[test]
    fn the_armv6m_forms_of_the_wide_products_are_exact() {
        // The forms `square` and `mul_u64_u16` take on Armv6-M, against u64/u128 arithmetic.
        let (square_halves, mul_pieces) = (square_halves, mul_u64_u16_pieces);
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for x in [0, 1, -1, i32::MAX, -i32::MAX, 0xFFFF, 0x1_0000, -0x1_0000] {
            assert_eq!(square_halves(x), square(x), "{x}");
        }
        for _ in 0..200_000 {
            let x = next() as i32 >> 1;
            assert_eq!(
                square_halves(x),
                (i64::from(x) * i64::from(x)) as u64,
                "{x}"
            );
            let p = next() >> 16; // < 2^48
            let w = (next() % 32_769) as u16;
            assert_eq!(
                u128::from(mul_pieces(p, w)),
                u128::from(p) * u128::from(w),
                "{p} {w}"
            );
            assert_eq!(mul_pieces(p, w), mul_u64_u16(p, w));
        }
    }

    #[test]
    fn bit_reversal_counts_in_reversed_order_from_any_start() {
        for from in [0usize, 1, 5, 100, 255] {
            let mut r = BitReversed::new(256, from);
            for i in from..256 {
                assert_eq!(r.at(i), i.reverse_bits() >> (usize::BITS - 8), "{i}");
                assert_eq!(r.at(i), i.reverse_bits() >> (usize::BITS - 8), "{i} again");
            }
        }
    }

    #[test]
    fn the_twiddles_are_the_unit_circle() {
        let mut f = MfscFixed::<512>::blank();
        f.fill(
            &MfscConfig::grid(16_000),
            MfscConfig::grid(16_000).geometry().unwrap(),
        );
        for k in 1..256 {
            let (c, s) = (f.twiddles[2 * k], f.twiddles[2 * k + 1]);
            let phase = 2.0 * core::f64::consts::PI * k as f64 / 512.0;
            assert!(
                (f64::from(c) / 32768.0 - libm::cos(phase)).abs() < 2e-5,
                "cos {k}"
            );
            assert!(
                (f64::from(s) / 32768.0 + libm::sin(phase)).abs() < 2e-5,
                "sin {k}"
            );
        }
    }
}

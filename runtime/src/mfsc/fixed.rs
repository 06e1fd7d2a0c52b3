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
//! 3. **Window**: `y·w` with the Hamming window in Q15 (`round(w·32768)`), exact in 47 bits;
//!    the frame is then shifted (block floating point) so that its largest value has 27 bits.
//! 4. **FFT**: the `N`-point real FFT as an `N/2`-point complex radix-2 FFT of the sample pairs
//!    (decimation in time, bit-reversed input) and the real split, in 32-bit integers with Q15
//!    twiddles (`round(cos·32768)` from a quarter-wave table). Each stage halves its outputs, so
//!    no value ever needs more than 30 bits; a product `x·w` is `⌊x·w / 2¹⁵⌋`, taken as two
//!    32-bit products on Armv6-M (no 32 × 32 → 64-bit multiply there), one 64-bit elsewhere.
//! 5. **Power** `(2X_re)² + (2X_im)²` in 64 bits, shifted right so the frame's largest bin fits 32
//!    bits; the **filterbank** with Q15 weights (`w` and `32 768 − w`), summed exactly in 64 bits.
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

/// `⌊x·w / 2¹⁵⌋` for a value `|x| < 2²⁹` and a Q15 twiddle `|w| ≤ 2¹⁵`: one 64-bit product
/// where the core has a 32 × 32 → 64-bit multiply.
#[inline(always)]
#[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn mul_q15(x: i32, w: i32) -> i32 {
    ((i64::from(x) * i64::from(w)) >> 15) as i32
}

/// `⌊x·w / 2¹⁵⌋` on Armv6-M, which multiplies 32 × 32 → 32 bits only (of the Arm targets, only
/// Armv6-M lacks 32-bit atomics, hence the `cfg`): [`mul_q15_halves`]. The same values (tested).
#[inline(always)]
#[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
fn mul_q15(x: i32, w: i32) -> i32 {
    mul_q15_halves(x, w)
}

/// `⌊x·w / 2¹⁵⌋` in two 32-bit products: with `x = h·2¹⁵ + l`, `0 ≤ l < 2¹⁵`, it is
/// `h·w + ⌊l·w / 2¹⁵⌋` exactly (`h·w` is an integer), and neither product passes 2³⁰.
#[inline(always)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
fn mul_q15_halves(x: i32, w: i32) -> i32 {
    let h = x >> 15;
    let l = x & 0x7FFF;
    h * w + ((l * w) >> 15)
}

/// `W_N^k = (cos, −sin)(2πk/N)` in Q15 for `k < N/2`, from the quarter-wave table `cos` of
/// `cos(2πi/N)`, `i = 0..=N/4` (`0 ..= 32768`).
#[inline(always)]
fn twiddle(cos: &[u16], quarter: usize, k: usize) -> (i32, i32) {
    let at = |i: usize| i32::from(cos.get(i).copied().unwrap_or(0));
    if k <= quarter {
        (at(k), -at(quarter - k))
    } else {
        (-at(2 * quarter - k), -at(k - quarter))
    }
}

/// Streaming integer MFSC extractor for an FFT of `N` points: the API of
/// [`Mfsc`](super::Mfsc), the same framing and streaming guarantees (chunking never changes a
/// bit), integer arithmetic throughout (see the [module docs](self)). Its state is about
/// `15·N + 9·MAX_BANDS` bytes (8.4 KB for `N = 512`).
#[derive(Clone)]
pub struct MfscFixed<const N: usize> {
    geometry: Geometry,
    /// Hamming window in Q15, `W` values then zeros.
    window: [u16; N],
    /// `cos(2πi/N)` in Q15 for `i = 0..=N/4` (the rest unused): every twiddle of the complex
    /// FFT and of the real split, by symmetry.
    cos: [u16; N],
    /// Per bin `k = 0..=N/2`: its filterbank segment.
    segment: [u8; N],
    /// Per bin: the weight towards the upper filter of its segment, Q15 (`0 ..= 32768`).
    rise: [u16; N],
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
            cos: [0; N],
            segment: [NO_SEGMENT; N],
            rise: [0; N],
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
        self.cos = [0; N];
        for (i, c) in self.cos.iter_mut().enumerate().take(N / 4 + 1) {
            let phase = 2.0 * core::f64::consts::PI * i as f64 / N as f64;
            *c = libm::round(libm::cos(phase) * 32768.0) as u16;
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
        // 1. The windowed frame (zeros outside the signal and past the window), exact.
        let w = self.geometry.window.min(N) as i64;
        let lo = (-start).clamp(0, w) as usize;
        let hi = (self.pushed as i64 - start).clamp(lo as i64, w) as usize;
        self.fft = [0; N];
        // The window product is exact in 47 bits; first its peak, then the frame scaled.
        let product = |n: usize, ring: &[i32; N], window: &[u16; N]| -> i64 {
            let t = (start + n as i64) as u64 as usize & (N - 1);
            let y = ring.get(t).copied().unwrap_or(0);
            i64::from(y) * i64::from(window.get(n).copied().unwrap_or(0))
        };
        let mut peak = 0u64;
        for n in lo..hi {
            peak |= product(n, &self.ring, &self.window).unsigned_abs();
        }
        // 2. Block floating point: the largest value to FFT_INPUT_BITS bits. `exponent` counts
        //    the scaling: data = true value · 2^exponent (the window product is true · 2^45).
        let mut exponent: i32 = 45;
        let bits = 64 - peak.leading_zeros() as i32;
        let sums = self.sums.get_mut(..bands).unwrap_or(&mut []);
        sums.fill(0);
        if peak != 0 {
            let shift = bits - FFT_INPUT_BITS as i32;
            for n in lo..hi {
                let v = product(n, &self.ring, &self.window);
                let v = if shift > 0 { v >> shift } else { v << -shift };
                if let Some(slot) = self.fft.get_mut(n) {
                    *slot = v as i32;
                }
            }
            exponent -= shift;
            // 3. FFT: every stage halves; the split doubles (2X).
            exponent -= fft_halving::<N>(&mut self.fft, &self.cos);
            exponent += 1;
            split::<N>(&mut self.fft, &self.cos);
            // 4. Power and filterbank.
            let half = N / 2;
            let power = |k: usize, fft: &[i32; N]| -> u64 {
                let (re, im) = match k {
                    0 => (0, 0),
                    k if k == half => (fft.get(1).copied().unwrap_or(0), 0),
                    k => (
                        fft.get(2 * k).copied().unwrap_or(0),
                        fft.get(2 * k + 1).copied().unwrap_or(0),
                    ),
                };
                let (re, im) = (i64::from(re), i64::from(im));
                (re * re + im * im) as u64
            };
            let mut top = 0u64;
            for k in 1..=half {
                if self.segment.get(k).is_some_and(|&s| s != NO_SEGMENT) {
                    top |= power(k, &self.fft);
                }
            }
            let drop = (64 - top.leading_zeros()).saturating_sub(32);
            for k in 1..=half {
                let Some(&seg) = self.segment.get(k) else {
                    continue;
                };
                if seg == NO_SEGMENT {
                    continue;
                }
                let p = power(k, &self.fft) >> drop;
                let up = u64::from(self.rise.get(k).copied().unwrap_or(0));
                let seg = usize::from(seg);
                if let Some(s) = sums.get_mut(seg) {
                    *s += p * up;
                }
                if let Some(s) = seg.checked_sub(1).and_then(|b| sums.get_mut(b)) {
                    *s += p * (32768 - up);
                }
            }
            // E_int = E_true · 2^(2·exponent − drop + 15)
            exponent = 2 * exponent - drop as i32 + 15;
        }
        // 5. Logarithms.
        for (out, &e) in self.bands.iter_mut().zip(sums.iter()) {
            *out = ln(e, exponent, &self.log2, self.floor_ln);
        }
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

/// The `N/2`-point complex FFT of `buf` (pairs), in place, each stage halving: returns the
/// number of halvings (`log₂(N/2)`), so the output is the DFT divided by `2^that`.
fn fft_halving<const N: usize>(buf: &mut [i32; N], cos: &[u16; N]) -> i32 {
    let n = N / 2;
    if n < 2 {
        return 0;
    }
    // Bit-reversed order of the complex values.
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            buf.swap(2 * i, 2 * j);
            buf.swap(2 * i + 1, 2 * j + 1);
        }
    }
    let mut stages = 0;
    let mut m = 1;
    while m < n {
        // Butterflies of span m; twiddle of position p: W_{2m}^p = W_N^{p·N/(2m)}.
        let step = N / (2 * m);
        for p in 0..m {
            let (wr, wi) = twiddle(cos, N / 4, p * step);
            let mut a = 2 * p;
            while a < N {
                let b = a + 2 * m;
                let (Some(&ar), Some(&ai), Some(&br), Some(&bi)) =
                    (buf.get(a), buf.get(a + 1), buf.get(b), buf.get(b + 1))
                else {
                    break;
                };
                let tr = mul_q15(br, wr) - mul_q15(bi, wi);
                let ti = mul_q15(br, wi) + mul_q15(bi, wr);
                if let Some(s) = buf.get_mut(a..a + 2) {
                    s.copy_from_slice(&[(ar + tr) >> 1, (ai + ti) >> 1]);
                }
                if let Some(s) = buf.get_mut(b..b + 2) {
                    s.copy_from_slice(&[(ar - tr) >> 1, (ai - ti) >> 1]);
                }
                a += 4 * m;
            }
        }
        m *= 2;
        stages += 1;
    }
    stages
}

/// The real split: from `Z`, the `N/2`-point complex FFT of the sample pairs, to `2X[k]` for
/// `k = 0..N/2` (`2X[0]` real in `buf[0]`, `2X[N/2]` real in `buf[1]`), in place.
fn split<const N: usize>(buf: &mut [i32; N], cos: &[u16; N]) {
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
        let (wr, wi) = twiddle(cos, N / 4, k);
        // W·O, then −i·(W·O) = (Im, −Re).
        let (tr, ti) = (
            mul_q15(or, wr) - mul_q15(oi, wi),
            mul_q15(or, wi) + mul_q15(oi, wr),
        );
        let (xkr, xki) = (er + ti, ei - tr);
        // 2X[j] = conj(E) − i·W^j·conj(O)·… : by symmetry, 2X[N/2 − k] = conj(E') where
        // E' = Z[j] + conj Z[k] = conj(E) … computed directly from its own pair.
        let (er2, ei2) = (zjr + zkr, zji - zki);
        let (or2, oi2) = (zjr - zkr, zji + zki);
        let (vr, vi) = twiddle(cos, N / 4, j);
        let (tr2, ti2) = (
            mul_q15(or2, vr) - mul_q15(oi2, vi),
            mul_q15(or2, vi) + mul_q15(oi2, vr),
        );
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
        let wide = |x: i32, w: i32| ((i64::from(x) * i64::from(w)) >> 15) as i32;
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
        for &x in &edges {
            for w in [-32768, 32768, 32767, -32767, 0, 1, -1, 23_170] {
                assert_eq!(mul_q15_halves(x, w), wide(x, w), "{x} · {w}");
            }
        }
        for _ in 0..200_000 {
            let x = (next() as i32) >> 3; // |x| < 2^29
            let w = ((next() % 65_537) as i32) - 32_768;
            assert_eq!(mul_q15_halves(x, w), wide(x, w), "{x} · {w}");
        }
    }

    #[test]
    fn twiddles_from_the_quarter_table_are_the_unit_circle() {
        let mut f = MfscFixed::<512>::blank();
        f.fill(
            &MfscConfig::grid(16_000),
            MfscConfig::grid(16_000).geometry().unwrap(),
        );
        for k in 0..256 {
            let (c, s) = twiddle(&f.cos, 128, k);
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

//! A float64 reference of the MFSC definition (see `speechface::mfsc`), written straight from
//! its text: no ring buffer, no tables, no streaming; `rustfft` for the spectrum.

use rustfft::{FftPlanner, num_complex::Complex64};
use speechface::mfsc::MfscConfig;

fn round_half_away(v: f64) -> f64 {
    v.signum() * (v.abs() + 0.5).floor()
}

fn mel(f: f64) -> f64 {
    1127.0 * (1.0 + f / 700.0).ln()
}

/// MFSC frames of `x` (samples in `[-1, 1)`) under `config`, in float64.
pub fn mfsc(x: &[f64], config: &MfscConfig) -> Vec<Vec<f64>> {
    let r = f64::from(config.sample_rate);
    let hop = round_half_away(r / (f64::from(config.fps) * f64::from(config.ratio))) as i64;
    let win = round_half_away(f64::from(config.window_ms) * r / 1000.0) as usize;
    let n_fft = win.next_power_of_two();
    let bands = usize::from(config.bands);
    let f_hi = config.f_hi.map_or(r / 2.0, f64::from);
    let (m_lo, m_hi) = (mel(f64::from(config.f_lo)), mel(f_hi));
    let delta = (m_hi - m_lo) / (bands as f64 + 1.0);

    // y[n] = x[n] − 0.97·x[n−1], x[−1] = 0
    let y: Vec<f64> = (0..x.len())
        .map(|n| x[n] - 0.97 * if n > 0 { x[n - 1] } else { 0.0 })
        .collect();
    let frames = (x.len() as i64 + hop - 1) / hop;
    let fft = FftPlanner::<f64>::new().plan_fft_forward(n_fft);
    (0..frames)
        .map(|j| {
            let start = j * hop + hop / 2 - (win / 2) as i64;
            let mut buf = vec![Complex64::new(0.0, 0.0); n_fft];
            for (n, b) in buf.iter_mut().enumerate().take(win) {
                let t = start + n as i64;
                let v = if t >= 0 && (t as usize) < y.len() {
                    y[t as usize]
                } else {
                    0.0
                };
                let w =
                    0.54 - 0.46 * (2.0 * std::f64::consts::PI * n as f64 / (win - 1) as f64).cos();
                *b = Complex64::new(v * w, 0.0);
            }
            fft.process(&mut buf);
            (0..bands)
                .map(|b| {
                    let centre = m_lo + (b as f64 + 1.0) * delta;
                    let e: f64 = (1..=n_fft / 2)
                        .map(|k| {
                            let m = mel(k as f64 * r / n_fft as f64);
                            let w = (1.0 - (m - centre).abs() / delta).max(0.0);
                            w * buf[k].norm_sqr()
                        })
                        .sum();
                    e.max(1e-10).ln()
                })
                .collect()
        })
        .collect()
}

#!/usr/bin/env python3
"""Regenerates the independent MFSC golden files in tests/data/ from kaldi's filterbank.

The reference is kaldi-native-fbank (k2-fsa's C++ port of Kaldi's `compute-fbank-feats`), whose
filterbank is this project's definition: triangles linear in the HTK mel scale 1127·ln(1+f/700),
evaluated at each FFT bin's frequency, symmetric Hamming window, zero-padding to a power of two,
power spectrum, natural log. Where Kaldi's conventions differ, this script bridges them and the
differences are listed in docs/mfsc.md:

- Kaldi pre-emphasises within each frame (the first sample of a frame uses itself as its
  predecessor); the definition pre-emphasises the continuous signal. So the script pre-emphasises
  the signal (float64) and runs Kaldi with preemph_coeff = 0.
- Kaldi's frames start at j·H (snip_edges); the definition's start at j·H + ⌊H/2⌋ − ⌊W/2⌋ with
  zeros outside the signal. So the script pads zeros in front (or drops samples) and at the end.
- Kaldi floors energies at FLT_EPSILON (1.19e-7), the definition at 1e-10. The script scales the
  samples by 32768 and subtracts 2·ln(32768) from Kaldi's logs: Kaldi's floor then sits at
  1.1e-16 in our units, below anything but digital silence (which the test skips and counts).
- Dither off, DC removal off.

It also prints how much Kaldi's own per-frame pre-emphasis would change the values (for the docs).

Setup: python3 -m pip install kaldi-native-fbank==1.22.4 numpy scipy
Usage (from the repository root): python3 tests/data/regen_mfsc_golden.py
"""
import math
import os
import wave

import kaldi_native_fbank as knf
import numpy as np
from scipy.signal import resample_poly

HERE = os.path.dirname(os.path.abspath(__file__))
SCALE = 32768.0

# name, wav, video fps, ratio
CASES = [
    ("a0009_grid", "arctic_a0009.wav", 25.0, 4),
    ("a0007_savee", "arctic_a0007.wav", 60.0, 2),
    ("a0007_44k1_grid", "arctic_a0007_44k1.wav", 25.0, 4),
]


def read_wav(path):
    w = wave.open(path)
    assert w.getnchannels() == 1 and w.getsampwidth() == 2
    x = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2").astype(np.float64) / 32768.0
    return w.getframerate(), x


def write_wav(path, rate, x_i16):
    w = wave.open(path, "wb")
    w.setnchannels(1)
    w.setsampwidth(2)
    w.setframerate(rate)
    w.writeframes(x_i16.astype("<i2").tobytes())
    w.close()


def round_half_away(v):
    return int(math.floor(abs(v) + 0.5)) * (1 if v >= 0 else -1)


def kaldi_fbank(signal, rate, hop, win, preemph):
    opts = knf.FbankOptions()
    fo = opts.frame_opts
    fo.samp_freq = float(rate)
    # Kaldi truncates samp_freq·0.001·ms to an integer: aim at the middle of the sample.
    fo.frame_shift_ms = (hop + 0.5) * 1000.0 / rate
    fo.frame_length_ms = (win + 0.5) * 1000.0 / rate
    fo.dither = 0.0
    fo.preemph_coeff = preemph
    fo.remove_dc_offset = False
    fo.window_type = "hamming"
    fo.round_to_power_of_two = True
    fo.snip_edges = True
    opts.mel_opts.num_bins = 40
    opts.mel_opts.low_freq = 0.0
    opts.mel_opts.high_freq = 0.0  # 0 means the Nyquist frequency
    opts.use_energy = False
    opts.use_log_fbank = True
    opts.use_power = True
    fb = knf.OnlineFbank(opts)
    fb.accept_waveform(float(rate), (signal * SCALE).tolist())
    fb.input_finished()
    out = np.array([fb.get_frame(i) for i in range(fb.num_frames_ready)])
    return out - 2.0 * math.log(SCALE)


def definition_framed(x, rate, fps, ratio):
    """Pre-emphasised signal, laid out so that Kaldi's frame j is the definition's frame j."""
    hop = round_half_away(rate / (fps * ratio))
    win = round_half_away(25.0 * rate / 1000.0)
    offset = hop // 2 - win // 2
    frames = -(-len(x) // hop)
    y = x.copy()
    y[1:] -= 0.97 * x[:-1]
    if offset < 0:
        y = np.concatenate([np.zeros(-offset), y])
    else:
        y = y[offset:]
    need = (frames - 1) * hop + win
    y = np.concatenate([y, np.zeros(max(0, need - len(y)))])[:need]
    return y, hop, win, frames


def main():
    # A real-speech fixture at 44.1 kHz: ARCTIC a0007 upsampled by 441/160 (polyphase, Kaiser).
    rate, x = read_wav(os.path.join(HERE, "arctic_a0007.wav"))
    up = resample_poly(x[: 2 * rate], 441, 160)
    write_wav(
        os.path.join(HERE, "arctic_a0007_44k1.wav"),
        44100,
        np.clip(np.round(up * 32768.0), -32768, 32767),
    )
    for name, wav, fps, ratio in CASES:
        rate, x = read_wav(os.path.join(HERE, wav))
        y, hop, win, frames = definition_framed(x, rate, fps, ratio)
        feats = kaldi_fbank(y, rate, hop, win, 0.0)
        assert feats.shape == (frames, 40), (name, feats.shape, frames)
        path = os.path.join(HERE, f"kaldi_fbank_{name}.csv")
        np.savetxt(path, feats, fmt="%.7f", delimiter=",")
        # Kaldi's own per-frame pre-emphasis, on the same frames, for the docs.
        xf = np.concatenate([np.zeros(max(0, -(hop // 2 - win // 2))), x])
        xf = np.concatenate([xf, np.zeros(max(0, len(y) - len(xf)))])[: len(y)]
        own = kaldi_fbank(xf, rate, hop, win, 0.97)
        d = np.abs(own - feats)
        print(f"{name}: {frames} frames (H={hop}, W={win}) -> {os.path.basename(path)}; "
              f"Kaldi's per-frame pre-emphasis would change values by mean {d.mean():.4f}, "
              f"max {d.max():.4f}")


if __name__ == "__main__":
    main()

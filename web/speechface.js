// speechface in JavaScript: the runtime's WebAssembly build (web/src/lib.rs) behind a small
// class. Works in browsers (an AudioWorklet can feed it) and in Node.
//
//   import { Speechface } from "./speechface.js";
//   const sf = await Speechface.load(wasmBytes, modelBytes);
//   for (const f of sf.pushI16(int16Samples)) draw(f.landmarks, f.blendshapes, f.viseme);
//   sf.finish();
//
// Samples must be mono at the model's rate (`sf.sampleRate`, 16 kHz for the shipped models);
// `Speechface.resample` converts other rates (linear interpolation).

/** The ARKit blendshape names, in the order of the weights (speechface::blendshapes::NAMES). */
export const BLENDSHAPES = [
  "jawOpen", "mouthClose", "mouthFunnel", "mouthPucker", "mouthSmileLeft", "mouthSmileRight",
  "mouthStretchLeft", "mouthStretchRight", "mouthRollLower", "mouthRollUpper", "mouthPressLeft",
  "mouthPressRight", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft",
  "mouthUpperUpRight",
];

/** The OVR visemes, in the order of the weights (speechface::visemes::NAMES). */
export const VISEMES = [
  "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou",
];

const LANDMARKS = 36;

/**
 * The samples of a 16-bit PCM WAV file (an ArrayBuffer or typed array): `{ rate, channels,
 * samples }`, `samples` an Int16Array interleaved as stored. Throws, naming what is wrong, for
 * anything else. Browsers' `decodeAudioData` divides positive samples by 32767 and negative
 * ones by 32768, which is not what the runtime does (every sample / 32768): read WAVs with this
 * to compute what the host and the device compute.
 */
export function readWav(bytes) {
  const b = new Uint8Array(bytes.buffer ?? bytes, bytes.byteOffset ?? 0, bytes.byteLength);
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const tag = (at) => String.fromCharCode(...b.subarray(at, at + 4));
  if (b.length < 12 || tag(0) !== "RIFF" || tag(8) !== "WAVE") throw new Error("not a WAV file");
  let at = 12, fmt = null;
  while (at + 8 <= b.length) {
    const id = tag(at), size = v.getUint32(at + 4, true);
    if (id === "fmt ") {
      fmt = { format: v.getUint16(at + 8, true), channels: v.getUint16(at + 10, true),
        rate: v.getUint32(at + 12, true), bits: v.getUint16(at + 22, true) };
    } else if (id === "data") {
      if (!fmt) throw new Error("WAV data before its format chunk");
      if (fmt.bits !== 16 || (fmt.format !== 1 && fmt.format !== 0xfffe)) {
        throw new Error(`WAV of ${fmt.bits}-bit samples (format ${fmt.format}): 16-bit PCM only`);
      }
      const end = Math.min(b.length, at + 8 + size) & ~1;
      const samples = new Int16Array((end - at - 8) / 2);
      for (let i = 0; i < samples.length; i++) samples[i] = v.getInt16(at + 8 + 2 * i, true);
      return { rate: fmt.rate, channels: fmt.channels, samples };
    }
    at += 8 + size + (size & 1);
  }
  throw new Error("WAV without a data chunk");
}

export class Speechface {
  /** Instantiates the module and loads a model file (an ArrayBuffer or typed array). */
  static async load(wasmBytes, modelBytes) {
    const { instance } = await WebAssembly.instantiate(wasmBytes, {});
    const sf = new Speechface(instance.exports);
    sf.#write(new Uint8Array(modelBytes.buffer ?? modelBytes, modelBytes.byteOffset ?? 0,
      modelBytes.byteLength));
    if (sf.x.sf_load() !== 0) throw new Error(sf.#error());
    return sf;
  }

  constructor(exports) {
    this.x = exports;
  }

  /** The model's sample rate, video frame rate, lookahead (ms) and whether it reads phones.
   * `frameRate` is the frames' rate on the audio's clock, which frame times use: `fps` where
   * the hop divides the sample rate (25 at 16 kHz), else close to it (60.150… for 60 fps). */
  get sampleRate() { return this.x.sf_sample_rate(); }
  get fps() { return this.x.sf_fps(); }
  get frameRate() { return this.x.sf_frame_rate(); }
  get lookaheadMs() { return this.x.sf_lookahead_ms(); }
  get readsPhones() { return this.x.sf_reads_phones() === 1; }

  /** Places the landmarks: `scale` times the model's 150 px frame, offset by (x, y). */
  setViewport(scale, x, y) { this.x.sf_set_viewport(scale, x, y); }

  /** Pushes 16-bit samples (an Int16Array); returns the frames they complete. */
  pushI16(samples) {
    this.#write(new Uint8Array(samples.buffer, samples.byteOffset, samples.byteLength));
    return this.#frames(this.x.sf_push_i16());
  }

  /** Pushes float samples in [-1, 1] (a Float32Array); returns the frames they complete. */
  pushF32(samples) {
    this.#write(new Uint8Array(samples.buffer, samples.byteOffset, samples.byteLength));
    return this.#frames(this.x.sf_push_f32());
  }

  /** Queues a phone (index in the 41-phone inventory) starting at `start` seconds. */
  pushPhone(phone, start) {
    if (this.x.sf_push_phone(phone, start) !== 0) throw new Error(this.#error());
  }

  /** Ends the signal: the frames still in the lookahead. The animator is then reset. */
  finish() { return this.#frames(this.x.sf_finish()); }

  /** Linear resampling of a Float32Array from `from` Hz to `to` Hz (for microphones). */
  static resample(samples, from, to) {
    if (from === to) return samples;
    const n = Math.floor(samples.length * to / from);
    const out = new Float32Array(n);
    for (let i = 0; i < n; i++) {
      const t = i * from / to, k = Math.floor(t), f = t - k;
      const a = samples[k], b = samples[Math.min(k + 1, samples.length - 1)];
      out[i] = a + (b - a) * f;
    }
    return out;
  }

  #write(bytes) {
    const ptr = this.x.sf_input(bytes.length);
    new Uint8Array(this.x.memory.buffer, ptr, bytes.length).set(bytes);
  }

  #error() {
    const ptr = this.x.sf_error(), len = this.x.sf_error_len();
    return new TextDecoder().decode(new Uint8Array(this.x.memory.buffer, ptr, len));
  }

  /** The `made` newest frames, copied out of the module's output, which is then emptied. */
  #frames(made) {
    if (made < 0) throw new Error(this.#error());
    const per = this.x.sf_frame_floats();
    const total = this.x.sf_output_frames();
    const all = new Float32Array(this.x.memory.buffer, this.x.sf_output(), total * per);
    const frames = [];
    for (let i = total - made; i < total; i++) {
      const f = all.subarray(i * per, (i + 1) * per);
      const index = f[0];
      const shapes = 2 + 2 * LANDMARKS, visemes = shapes + BLENDSHAPES.length;
      const weights = Float32Array.from(f.subarray(visemes, visemes + VISEMES.length));
      let best = 0;
      weights.forEach((w, k) => { if (w > weights[best]) best = k; });
      frames.push({
        index,
        time: (index + 0.5) / this.frameRate,
        phone: f[1],
        landmarks: Float32Array.from(f.subarray(2, shapes)),
        blendshapes: Float32Array.from(f.subarray(shapes, visemes)),
        visemes: weights,
        viseme: VISEMES[best],
      });
    }
    this.x.sf_clear_output();
    return frames;
  }
}

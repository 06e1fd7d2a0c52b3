// speechface in JavaScript: the runtime's WebAssembly build (web/src/lib.rs) behind a small
// class. Works in browsers (an AudioWorklet can feed it) and in Node.
//
//   import { Speechface } from "./speechface.js";
//   const sf = await Speechface.load(wasmBytes, modelBytes);
//   for (const f of sf.pushI16(int16Samples)) draw(f.landmarks, f.blendshapes);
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

const LANDMARKS = 36;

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

  /** The model's sample rate, video frame rate, lookahead (ms) and whether it reads phones. */
  get sampleRate() { return this.x.sf_sample_rate(); }
  get fps() { return this.x.sf_fps(); }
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
      frames.push({
        index,
        time: (index + 0.5) / this.fps,
        phone: f[1],
        landmarks: Float32Array.from(f.subarray(2, 2 + 2 * LANDMARKS)),
        blendshapes: Float32Array.from(f.subarray(2 + 2 * LANDMARKS)),
      });
    }
    this.x.sf_clear_output();
    return frames;
  }
}

// The WebAssembly build computes what the host computes, bit for bit: a clip pushed through
// speechface.js in 10 ms chunks (as an AudioWorklet would), every frame's landmarks and
// blendshapes compared with `speechface animate`'s landmarks.json for the same model and clip.
//
//   node web/test/node_check.mjs WASM MODEL.sfm CLIP.wav LANDMARKS.json
// (web/check.sh builds the pieces and runs it; CI runs that.) Exits non-zero on any difference.
import { readFileSync } from "node:fs";
import { Speechface, BLENDSHAPES } from "../speechface.js";

const [wasmPath, modelPath, wavPath, jsonPath] = process.argv.slice(2);
if (!jsonPath) {
  console.error("usage: node_check.mjs WASM MODEL.sfm CLIP.wav LANDMARKS.json");
  process.exit(2);
}

/** The 16-bit mono samples of a WAV file. */
function readWav(path) {
  const b = readFileSync(path);
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  let at = 12, fmt = null;
  while (at + 8 <= b.length) {
    const id = b.toString("ascii", at, at + 4), size = v.getUint32(at + 4, true);
    if (id === "fmt ") {
      fmt = { channels: v.getUint16(at + 10, true), rate: v.getUint32(at + 12, true),
        bits: v.getUint16(at + 22, true) };
    } else if (id === "data") {
      if (!fmt || fmt.channels !== 1 || fmt.bits !== 16) throw new Error(`${path}: not 16-bit mono`);
      const copy = b.subarray(at + 8, at + 8 + size);
      const samples = new Int16Array(copy.length / 2);
      for (let i = 0; i < samples.length; i++) samples[i] = copy.readInt16LE(2 * i);
      return { rate: fmt.rate, samples };
    }
    at += 8 + size + (size & 1);
  }
  throw new Error(`${path}: no data chunk`);
}

const sf = await Speechface.load(readFileSync(wasmPath), readFileSync(modelPath));
const wav = readWav(wavPath);
if (wav.rate !== sf.sampleRate) throw new Error(`clip at ${wav.rate} Hz, model at ${sf.sampleRate}`);
const chunk = sf.sampleRate / 100;
const frames = [];
for (let i = 0; i < wav.samples.length; i += chunk) {
  frames.push(...sf.pushI16(wav.samples.subarray(i, i + chunk)));
}
frames.push(...sf.finish());

const want = JSON.parse(readFileSync(jsonPath, "utf8")).frames;
let bad = 0;
const same = (a, b) => Math.fround(b) === a;
if (frames.length !== want.length) {
  console.error(`FAIL ${frames.length} frames from WebAssembly, ${want.length} from the host`);
  process.exit(1);
}
for (let i = 0; i < want.length; i++) {
  const [f, w] = [frames[i], want[i]];
  const lm = w.landmarks.flat();
  const ok = f.index === w.frame
    && lm.every((v, k) => same(f.landmarks[k], v))
    && BLENDSHAPES.every((name, k) => same(f.blendshapes[k], w.blendshapes[name]));
  if (!ok && bad++ < 3) console.error(`FAIL frame ${i} differs`, f, w);
}
if (bad) {
  console.error(`FAIL ${bad} of ${want.length} frames differ`);
  process.exit(1);
}
const jaw = frames.map((f) => f.blendshapes[0]);
console.log(`ok   WebAssembly = host on ${frames.length} frames (landmarks and ${BLENDSHAPES.length} ` +
  `blendshapes, bit for bit); lookahead ${sf.lookaheadMs} ms; jawOpen ${Math.min(...jaw).toFixed(2)}` +
  `–${Math.max(...jaw).toFixed(2)}`);

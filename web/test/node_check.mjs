// The WebAssembly build computes what the host computes, bit for bit: a clip pushed through
// speechface.js in 10 ms chunks (as an AudioWorklet would), every frame's landmarks and
// blendshapes compared with `speechface animate`'s landmarks.json for the same model and clip.
//
//   node web/test/node_check.mjs WASM MODEL.sfm CLIP.wav LANDMARKS.json
// (web/check.sh builds the pieces and runs it; CI runs that.) Exits non-zero on any difference.
import { readFileSync } from "node:fs";
import { Speechface, BLENDSHAPES, readWav } from "../speechface.js";

const [wasmPath, modelPath, wavPath, jsonPath] = process.argv.slice(2);
if (!jsonPath) {
  console.error("usage: node_check.mjs WASM MODEL.sfm CLIP.wav LANDMARKS.json");
  process.exit(2);
}

const sf = await Speechface.load(readFileSync(wasmPath), readFileSync(modelPath));
const wav = readWav(readFileSync(wavPath));
if (wav.channels !== 1) throw new Error(`${wavPath}: not mono`);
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

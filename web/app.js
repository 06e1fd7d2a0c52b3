// The speechface web page: a microphone or a dropped WAV file through the page's AudioWorklet
// (capture.js) into the runtime's WebAssembly build (speechface.js), the lower face drawn as
// the frames come, with the ARKit blendshape weights and the model's lookahead.
//
// `index.html?test=CLIP.wav&model=MODEL.sfm` runs the clip through the same audio path in an
// OfflineAudioContext instead, draws the widest-open frame, and writes every frame into the
// element `#result` (JSON) for web/test/browser_check.py; `?test=microphone&model=M` runs the
// live path from the microphone for 3 s (the test gives Chromium a fake one) and reports it.
import { Speechface, BLENDSHAPES, readWav } from "./speechface.js";

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const wasmBytes = fetch("speechface_web.wasm").then((r) => checked(r).arrayBuffer());

function checked(response) {
  if (!response.ok) throw new Error(`${response.url}: HTTP ${response.status}`);
  return response;
}

/** A new animator for the model file `name` (next to the page). */
async function load(name) {
  const model = await fetch(name).then((r) => checked(r).arrayBuffer());
  return Speechface.load(await wasmBytes, model);
}

// ---- drawing --------------------------------------------------------------------------------

/** Landmark index ranges (speechface::landmarks): jaw, nose, outer and inner lips. */
const JAW = [0, 11], NOSE = [11, 16], OUTER = [16, 28], INNER = [28, 36];
/** The model's frame is 150 px; the canvas shows it at this scale. */
const SCALE = 2;

function path(ctx, lm, [from, to], close) {
  ctx.beginPath();
  for (let i = from; i < to; i++) {
    const [x, y] = [lm[2 * i] * SCALE, lm[2 * i + 1] * SCALE];
    if (i === from) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  }
  if (close) ctx.closePath();
}

/** Draws one frame's 36 landmarks: jaw and nose lines, lips filled, the mouth opening dark. */
function drawFace(lm) {
  const canvas = $("face"), ctx = canvas.getContext("2d");
  ctx.fillStyle = "#f6efe6";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!lm) return;
  ctx.lineWidth = 3;
  ctx.lineJoin = ctx.lineCap = "round";
  ctx.strokeStyle = "#8a6f5a";
  path(ctx, lm, JAW, false); ctx.stroke();
  path(ctx, lm, NOSE, false); ctx.stroke();
  ctx.fillStyle = "#c0505a";
  path(ctx, lm, OUTER, true); ctx.fill();
  ctx.fillStyle = "#3a1418";
  path(ctx, lm, INNER, true); ctx.fill();
  ctx.fillStyle = "#222";
  for (let i = 0; i < 36; i++) {
    ctx.beginPath();
    ctx.arc(lm[2 * i] * SCALE, lm[2 * i + 1] * SCALE, 2, 0, 2 * Math.PI);
    ctx.fill();
  }
}

/** The blendshape table: one bar per ARKit weight. */
function makeBars() {
  const table = $("weights");
  for (const name of BLENDSHAPES) {
    const row = table.insertRow();
    row.insertCell().textContent = name;
    const bar = document.createElement("div");
    bar.className = "bar";
    row.insertCell().append(bar);
    row.insertCell().className = "value";
  }
}

function showWeights(weights) {
  const rows = $("weights").rows;
  BLENDSHAPES.forEach((_, k) => {
    const w = weights ? weights[k] : 0;
    rows[k].cells[1].firstChild.style.width = `${(100 * w).toFixed(1)}%`;
    rows[k].cells[2].textContent = w.toFixed(2);
  });
}

function show(frame) {
  drawFace(frame?.landmarks);
  showWeights(frame?.blendshapes);
  $("time").textContent = frame ? `frame ${frame.index} · ${frame.time.toFixed(2)} s` : "";
  $("viseme").textContent = frame ? frame.viseme : "–";
}

// ---- the audio path -------------------------------------------------------------------------

/**
 * Feeds the worklet's blocks into an animator. Blocks at another rate than the model's are
 * resampled (linear interpolation, continuous across blocks): browsers that cannot run a
 * microphone at 16 kHz give 44.1 or 48 kHz.
 */
class Feeder {
  constructor(sf, rate) {
    this.sf = sf;
    this.step = rate / sf.sampleRate; // input samples per output sample
    this.t = 0; // position of the next output sample, in input samples since `last`
    this.last = 0; // the input sample before the current block
  }

  push(block) {
    if (this.step === 1) return this.sf.pushF32(block);
    const out = [];
    while (this.t < block.length) {
      const k = Math.floor(this.t), f = this.t - k;
      const a = k === 0 ? this.last : block[k - 1], b = block[k];
      out.push(a + (b - a) * f);
      this.t += this.step;
    }
    this.t -= block.length;
    this.last = block[block.length - 1];
    return this.sf.pushF32(Float32Array.from(out));
  }
}

/**
 * An audio context at the model's rate if the browser allows it, else its own rate (`?rate=R`
 * asks for R instead: the test runs the resampling path with it).
 */
function context(rate) {
  try {
    const sampleRate = Number(params.get("rate")) || rate;
    return new AudioContext({ sampleRate, latencyHint: "interactive" });
  } catch {
    return new AudioContext({ latencyHint: "interactive" });
  }
}

/**
 * An AudioBuffer of a sound file for `ctx`. 16-bit PCM WAVs are read here, each sample / 32768
 * as the host and the device read them (channels averaged), so a mono clip at the model's rate
 * gives exactly the host's frames; anything else goes through the browser's decoder.
 */
async function decode(ctx, bytes) {
  let wav = null;
  try {
    wav = readWav(bytes);
  } catch {
    return ctx.decodeAudioData(bytes);
  }
  const n = wav.samples.length / wav.channels;
  const buffer = new AudioBuffer({ length: Math.max(n, 1), sampleRate: wav.rate, numberOfChannels: 1 });
  const data = new Float32Array(buffer.length);
  for (let i = 0; i < n; i++) {
    let sum = 0;
    for (let c = 0; c < wav.channels; c++) sum += wav.samples[i * wav.channels + c];
    data[i] = sum / wav.channels / 32768;
  }
  buffer.copyToChannel(data, 0);
  return buffer;
}

let running = null; // { ctx, stop() } of the current microphone or file

async function stop() {
  if (!running) return;
  const r = running;
  running = null;
  await r.stop();
  $("status").textContent = "stopped";
}

/**
 * Runs `source` (an AudioNode factory) through the worklet into the animator, live; `onFrames`,
 * if given, sees every batch of frames.
 */
async function animateLive(makeSource, label, onFrames) {
  await stop();
  const sf = await load($("model").value);
  describe(sf);
  const ctx = context(sf.sampleRate);
  await ctx.audioWorklet.addModule("capture.js");
  const node = new AudioWorkletNode(ctx, "speechface-capture");
  const feeder = new Feeder(sf, ctx.sampleRate);
  let latest = null, shown = null;
  node.port.onmessage = (e) => {
    const frames = feeder.push(e.data);
    if (frames.length) latest = frames[frames.length - 1];
    onFrames?.(frames, ctx);
  };
  let source;
  try {
    source = await makeSource(ctx, sf);
  } catch (e) {
    await ctx.close(); // no microphone, or a file the browser cannot decode
    throw e;
  }
  source.connect(node);
  node.connect(ctx.destination);
  const draw = () => {
    if (!running || running.ctx !== ctx) return;
    if (latest !== shown) show((shown = latest));
    requestAnimationFrame(draw);
  };
  running = {
    ctx,
    stop: async () => {
      source.disconnect();
      node.disconnect();
      source.mediaStream?.getTracks().forEach((t) => t.stop());
      await ctx.close();
    },
  };
  $("status").textContent = `${label} · audio at ${ctx.sampleRate} Hz`;
  requestAnimationFrame(draw);
}

function microphone(onFrames) {
  return animateLive(async (ctx) => {
    const stream = await navigator.mediaDevices.getUserMedia({
      audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
    });
    return new MediaStreamAudioSourceNode(ctx, { mediaStream: stream });
  }, "microphone", onFrames);
}

/** Plays a WAV file with its sound delayed by the model's lookahead, so face and voice agree. */
function playFile(file) {
  return animateLive(async (ctx, sf) => {
    const buffer = await decode(ctx, await file.arrayBuffer());
    const src = new AudioBufferSourceNode(ctx, { buffer });
    const delay = new DelayNode(ctx, { delayTime: sf.lookaheadMs / 1000, maxDelayTime: 1 });
    src.connect(delay).connect(ctx.destination);
    // At the end (and the delayed sound's end), stop — unless something else runs by then.
    src.onended = () => setTimeout(() => running?.ctx === ctx && stop(), sf.lookaheadMs + 200);
    src.start();
    return src;
  }, `${file.name}, sound delayed by the lookahead`);
}

function describe(sf) {
  $("lookahead").textContent =
    `${sf.lookaheadMs} ms of future audio: the face lags the voice by that plus the audio ` +
    `device's latency (live); ${sf.fps} frames per second, audio at ${sf.sampleRate} Hz`;
}

// ---- the test path --------------------------------------------------------------------------

/**
 * The clip through the page's own audio path, offline: decoded at the model's rate, played by
 * an AudioBufferSourceNode into the capture worklet, every block into the animator.
 */
async function runTest(clip, modelName) {
  const sf = await load(modelName);
  describe(sf);
  const bytes = await fetch(clip).then((r) => checked(r).arrayBuffer());
  const decoded = await decode(new OfflineAudioContext(1, 1, sf.sampleRate), bytes);
  const n = decoded.length;
  const ctx = new OfflineAudioContext(1, n, sf.sampleRate);
  await ctx.audioWorklet.addModule("capture.js");
  const node = new AudioWorkletNode(ctx, "speechface-capture");
  const src = new AudioBufferSourceNode(ctx, { buffer: decoded });
  src.connect(node);
  node.connect(ctx.destination);
  const frames = [];
  let got = 0;
  const all = new Promise((resolve) => {
    node.port.onmessage = (e) => {
      const take = Math.min(e.data.length, n - got);
      if (take > 0) frames.push(...sf.pushF32(e.data.subarray(0, take)));
      got += take;
      if (got >= n) resolve();
    };
  });
  src.start();
  await ctx.startRendering();
  await all;
  frames.push(...sf.finish());
  const widest = frames.reduce((a, f) => (f.blendshapes[0] > a.blendshapes[0] ? f : a));
  show(widest);
  $("status").textContent = `test: ${clip} through ${modelName}, ${frames.length} frames`;
  const rect = $("face").getBoundingClientRect();
  $("result").textContent = JSON.stringify({
    model: modelName,
    clip,
    samples: n,
    lookahead_ms: sf.lookaheadMs,
    shown: widest.index,
    canvas: { x: rect.x, y: rect.y, width: rect.width, height: rect.height },
    frames: frames.map((f) => ({
      frame: f.index,
      landmarks: Array.from(f.landmarks),
      blendshapes: Array.from(f.blendshapes),
      visemes: Array.from(f.visemes),
      viseme: f.viseme,
    })),
  });
  document.body.dataset.state = "done";
}

/**
 * The live path for `seconds`: the microphone (a browser's fake one in the test) through the
 * worklet; reports how many frames came, at what rate, and whether every value was finite.
 */
async function runMicTest(modelName, seconds) {
  $("model").value = modelName;
  let frames = 0, finite = true, first = null, last = null;
  await microphone((batch, ctx) => {
    for (const f of batch) {
      frames++;
      finite &&= f.landmarks.every(Number.isFinite) && f.blendshapes.every(Number.isFinite);
      first ??= { index: f.index, at: ctx.currentTime };
      last = { index: f.index, at: ctx.currentTime };
    }
  });
  const rate = running.ctx.sampleRate;
  await new Promise((r) => setTimeout(r, seconds * 1000));
  await stop();
  const fps = last && last.at > first.at ? (last.index - first.index) / (last.at - first.at) : 0;
  $("result").textContent = JSON.stringify({ model: modelName, mic: true, frames, finite,
    context_rate: rate, frames_per_second: fps });
  document.body.dataset.state = "done";
}

// ---- the page -------------------------------------------------------------------------------

makeBars();
show(null);
const fail = (e) => {
  $("status").textContent = `error: ${e.message ?? e}`;
  document.body.dataset.state = "error";
  $("result").textContent = JSON.stringify({ error: String(e.message ?? e) });
};
if (params.get("test") === "microphone") {
  document.body.classList.add("test");
  runMicTest(params.get("model") ?? "tiny-audio-live.sfm", 3).catch(fail);
} else if (params.has("test")) {
  document.body.classList.add("test");
  runTest(params.get("test"), params.get("model") ?? "tiny-audio-live.sfm").catch(fail);
} else {
  $("mic").onclick = () => microphone().catch(fail);
  $("stop").onclick = () => stop().catch(fail);
  $("file").onchange = (e) => e.target.files[0] && playFile(e.target.files[0]).catch(fail);
  document.body.ondragover = (e) => e.preventDefault();
  document.body.ondrop = (e) => {
    e.preventDefault();
    const file = e.dataTransfer.files[0];
    if (file) playFile(file).catch(fail);
  };
  load($("model").value).then(describe).catch(fail);
  $("model").onchange = () => load($("model").value).then(describe).catch(fail);
}

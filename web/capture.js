// The page's audio path: an AudioWorklet processor that hands every render quantum (128
// samples of the first input channel, at the context's rate) to the page, which animates it.
// It outputs silence, so that it can be connected to the destination and always be pulled.
class SpeechfaceCapture extends AudioWorkletProcessor {
  process(inputs, outputs) {
    const channel = inputs[0] && inputs[0][0];
    // Without an input connected (or before it starts) a quantum of silence keeps time moving.
    const block = channel ? Float32Array.from(channel) : new Float32Array(128);
    this.port.postMessage(block, [block.buffer]);
    for (const out of outputs[0] ?? []) out.fill(0);
    return true;
  }
}

registerProcessor("speechface-capture", SpeechfaceCapture);

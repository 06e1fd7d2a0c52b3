#!/usr/bin/env python3
"""Exports the Keras ONNX fixtures: the paper's networks written in Keras, channels last (Keras's
`Conv1D` default), converted with tf2onnx, plus the outputs Keras itself computes on a few inputs
(`NAME_io.json`), so the Rust tests can check the importer and tract against the framework that
made the file.

- `multimodal_keras.onnx`: the multimodal network with the tiny test sizes of
  `export_torch.py` (text 2 x 32 tanh; speech Conv1D(8, 7) tanh MaxPooling1D(4, 2), Conv1D(8, 5)
  tanh MaxPooling1D(2, 2), Flatten, 32 tanh; concatenation text first; linear output). Input
  `mfsc` is `[N, bands, r*Ka]`: the 40 bands are the steps the convolution slides along and the
  28 frames its channels, as channels-last Keras has them.
- `speech_keras_permute.onnx`: the audio-only network taking `mfsc` as `[N, r*Ka, bands]` (the
  runtime's and PyTorch's order) through a `Permute((2, 1))` layer, with `Activation` layers
  after bias-free convolutions, concatenation-free.

tf2onnx writes each `Conv1D` as Unsqueeze -> Transpose -> 2-D Conv (kernel 1 x K) -> Squeeze and
the flatten position-major (Transpose then Reshape), which is what the importer must map.

In the `_io.json` files `mfsc` is stored in the runtime's order, `[N, r*Ka, bands]`, whatever
the model's input layout (Keras was given the transpose where its input is channels last), and
`phonemes` is there also for the audio-only model, which ignores it.

Regenerate (needs tensorflow-cpu, tf2onnx and onnx; nothing else reads this script):
    python3 -m venv /tmp/tfenv && /tmp/tfenv/bin/pip install tensorflow-cpu tf2onnx onnx
    /tmp/tfenv/bin/python tests/data/onnx/export_keras.py
(made with tensorflow-cpu 2.22.0, tf2onnx 1.17.0, onnx 1.23.2, opset 17)
"""
import json
import os

os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")

import numpy as np  # noqa: E402
import tensorflow as tf  # noqa: E402
import tf2onnx  # noqa: E402
from tensorflow import keras  # noqa: E402

L = keras.layers
KP, ROWS, BANDS, KV, K = 11, 28, 40, 5, 18


def init(scale=1.0):
    return dict(
        kernel_initializer=keras.initializers.VarianceScaling(scale, "fan_in", "uniform"),
        bias_initializer=keras.initializers.RandomNormal(stddev=0.1),
    )


def multimodal():
    ph = keras.Input((41 * KP,), name="phonemes")
    mf = keras.Input((BANDS, ROWS), name="mfsc")
    t = L.Dense(32, activation="tanh", **init())(ph)
    t = L.Dropout(0.5)(t)
    t = L.Dense(32, activation="tanh", **init())(t)
    s = L.Conv1D(8, 7, activation="tanh", **init())(mf)
    s = L.MaxPooling1D(4, 2)(s)
    s = L.Conv1D(8, 5, activation="tanh", **init())(s)
    s = L.MaxPooling1D(2, 2)(s)
    s = L.Flatten()(s)
    s = L.Dense(32, activation="tanh", **init())(s)
    o = L.Dense(K * KV, **init(16.0))(L.Concatenate()([t, s]))
    return keras.Model([ph, mf], o), True


def speech_permute():
    mf = keras.Input((ROWS, BANDS), name="mfsc")
    s = L.Permute((2, 1))(mf)
    s = L.Conv1D(8, 7, use_bias=False, **init())(s)
    s = L.Activation("tanh")(s)
    s = L.MaxPooling1D(4, 2)(s)
    s = L.Conv1D(8, 5, use_bias=False, **init())(s)
    s = L.Activation("tanh")(s)
    s = L.MaxPooling1D(2, 2)(s)
    s = L.Flatten()(s)
    s = L.Dense(32, activation="tanh", **init())(s)
    o = L.Dense(K * KV, **init(16.0))(s)
    return keras.Model([mf], o), False


def export(build, name, phones, mfsc, here):
    model, channels_last = build()
    audio = np.transpose(mfsc, (0, 2, 1)) if channels_last else mfsc
    uses_phones = len(model.inputs) == 2
    args = [phones, audio] if uses_phones else [audio]
    pca = model(args, training=False).numpy()
    spec = []
    if uses_phones:
        spec.append(tf.TensorSpec((None, 41 * KP), tf.float32, name="phonemes"))
    spec.append(tf.TensorSpec((None,) + audio.shape[1:], tf.float32, name="mfsc"))

    @tf.function(input_signature=spec)
    def forward(*xs):
        return {"pca": model(list(xs), training=False)}

    tf2onnx.convert.from_function(
        forward,
        input_signature=spec,
        opset=17,
        output_path=os.path.join(here, f"{name}.onnx"),
    )
    with open(os.path.join(here, f"{name}_io.json"), "w") as f:
        json.dump(
            {
                "tensorflow": tf.__version__,
                "tf2onnx": tf2onnx.__version__,
                "phonemes": phones.tolist(),
                "mfsc": mfsc.tolist(),
                "pca": pca.tolist(),
            },
            f,
        )


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    rng = np.random.default_rng(7)
    n = 2
    phones = np.zeros((n, 41 * KP), np.float32)
    for i in range(n):
        for f in range(KP):
            phones[i, f * 41 + rng.integers(0, 41)] = 1.0
    mfsc = rng.standard_normal((n, ROWS, BANDS)).astype(np.float32)
    keras.utils.set_random_seed(20261215)
    export(multimodal, "multimodal_keras", phones, mfsc, here)
    keras.utils.set_random_seed(20261216)
    export(speech_permute, "speech_keras_permute", phones, mfsc, here)


if __name__ == "__main__":
    main()

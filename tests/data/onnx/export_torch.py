#!/usr/bin/env python3
"""Exports the ONNX fixture `multimodal_torch.onnx`: the paper's multimodal network, tiny sizes,
written in PyTorch and exported with `torch.onnx.export`, plus the outputs PyTorch itself computes
on a few inputs (`multimodal_torch_io.json`), so the Rust tests can check the importer and tract
against the framework that made the file. A second fixture, `multimodal_matmul_torch.onnx`, writes
the same network with MatMul + Add, Reshape and the branches concatenated speech first;
`tiny_preset_torch.onnx` has the tiny preset's sizes (the benchmark's model); `relu_torch.onnx` uses
an operator the runtime lacks (the importer must say so).

Sizes match the GRID-like test fixture's pipeline: phone window Kp = 11 (41 symbols), audio
window r*Ka = 28 frames of 40 bands, output window Kv = 5 of k = 18 PCA parameters. Layers:
text 2 x 32 tanh; speech Conv1d(28, 8, 7) tanh MaxPool(4, 2), Conv1d(8, 8, 5) tanh MaxPool(2, 2),
flatten, 32 tanh; concatenation (text first); linear output. Weights: PyTorch's default
initialisation from seed 20261214, the output layer scaled to give outputs of a few pixels.

Regenerate (needs torch and onnx; nothing else reads this script):
    python3 -m venv /tmp/torchenv && /tmp/torchenv/bin/pip install torch onnx onnxscript
    /tmp/torchenv/bin/python tests/data/onnx/export_torch.py
"""
import json
import os

import torch
from torch import nn

KP, ROWS, BANDS, KV, K = 11, 28, 40, 5, 18


class Multimodal(nn.Module):
    def __init__(self):
        super().__init__()
        self.text = nn.Sequential(
            nn.Linear(41 * KP, 32), nn.Tanh(), nn.Dropout(0.5),
            nn.Linear(32, 32), nn.Tanh(), nn.Dropout(0.5),
        )
        self.conv = nn.Sequential(
            nn.Conv1d(ROWS, 8, 7), nn.Tanh(), nn.MaxPool1d(4, 2),
            nn.Conv1d(8, 8, 5), nn.Tanh(), nn.MaxPool1d(2, 2),
        )
        self.speech = nn.Sequential(nn.Linear(8 * 6, 32), nn.Tanh(), nn.Dropout(0.5))
        self.out = nn.Linear(64, K * KV)

    def forward(self, phonemes, mfsc):
        t = self.text(phonemes)
        s = self.speech(torch.flatten(self.conv(mfsc), 1))
        return self.out(torch.cat([t, s], dim=1))


class MultimodalMatMul(nn.Module):
    """The same network written with bare parameters: `x @ W + b` exports as MatMul + Add,
    `reshape` as Reshape, and the branches are concatenated speech first."""

    def __init__(self):
        super().__init__()
        p = lambda *shape: nn.Parameter(torch.randn(*shape) * (1.0 / shape[0]) ** 0.5)
        self.t1, self.tb1 = p(41 * KP, 32), p(32)
        self.conv = nn.Sequential(
            nn.Conv1d(ROWS, 8, 7), nn.Tanh(), nn.MaxPool1d(4, 2),
            nn.Conv1d(8, 8, 5), nn.Tanh(), nn.MaxPool1d(2, 2),
        )
        self.s1, self.sb1 = p(48, 32), p(32)
        self.o, self.ob = p(64, K * KV), p(K * KV)

    def forward(self, phonemes, mfsc):
        t = torch.tanh(phonemes @ self.t1 + self.tb1)
        c = self.conv(mfsc)
        s = torch.tanh(c.reshape(c.shape[0], -1) @ self.s1 + self.sb1)
        return torch.cat([s, t], dim=1) @ self.o + self.ob


class TinyPreset(nn.Module):
    """The tiny preset's sizes (text 2 x 128; 16 x 7 and 32 x 5 filters; speech 2 x 128), GRID-like
    windows: the model the runtime-vs-tract benchmark runs."""

    def __init__(self):
        super().__init__()
        self.text = nn.Sequential(
            nn.Linear(41 * KP, 128), nn.Tanh(), nn.Linear(128, 128), nn.Tanh()
        )
        self.conv = nn.Sequential(
            nn.Conv1d(ROWS, 16, 7), nn.Tanh(), nn.MaxPool1d(4, 2),
            nn.Conv1d(16, 32, 5), nn.Tanh(), nn.MaxPool1d(2, 2),
        )
        self.speech = nn.Sequential(
            nn.Linear(32 * 6, 128), nn.Tanh(), nn.Linear(128, 128), nn.Tanh()
        )
        self.out = nn.Linear(256, K * KV)

    def forward(self, phonemes, mfsc):
        t = self.text(phonemes)
        s = self.speech(torch.flatten(self.conv(mfsc), 1))
        return self.out(torch.cat([t, s], dim=1))


class Relu(nn.Module):
    """A text model with ReLU: the importer must refuse it by name."""

    def __init__(self):
        super().__init__()
        self.l1, self.l2 = nn.Linear(41 * KP, 8), nn.Linear(8, K * KV)

    def forward(self, phonemes):
        return self.l2(torch.relu(self.l1(phonemes)))


def export(net, name, phones, mfsc, here):
    with torch.no_grad():
        pca = net(phones, mfsc)
    torch.onnx.export(
        net,
        (phones[:1], mfsc[:1]),
        os.path.join(here, f"{name}.onnx"),
        input_names=["phonemes", "mfsc"],
        output_names=["pca"],
        dynamic_axes={"phonemes": {0: "N"}, "mfsc": {0: "N"}, "pca": {0: "N"}},
        opset_version=17,
        dynamo=False,
    )
    with open(os.path.join(here, f"{name}_io.json"), "w") as f:
        json.dump(
            {
                "torch": torch.__version__,
                "phonemes": phones.tolist(),
                "mfsc": mfsc.tolist(),
                "pca": pca.tolist(),
            },
            f,
        )


def main():
    torch.manual_seed(20261214)
    net = Multimodal().eval()
    with torch.no_grad():
        net.out.weight.mul_(4.0)
    here = os.path.dirname(os.path.abspath(__file__))
    n = 2
    gen = torch.Generator().manual_seed(7)
    phones = torch.zeros(n, 41 * KP)
    for i in range(n):
        for f in range(KP):
            phones[i, f * 41 + int(torch.randint(0, 41, (1,), generator=gen))] = 1.0
    mfsc = torch.randn(n, ROWS, BANDS, generator=gen)
    export(net, "multimodal_torch", phones, mfsc, here)
    torch.manual_seed(20261215)
    export(MultimodalMatMul().eval(), "multimodal_matmul_torch", phones, mfsc, here)
    torch.manual_seed(20261216)
    export(TinyPreset().eval(), "tiny_preset_torch", phones, mfsc, here)
    torch.manual_seed(1)
    torch.onnx.export(
        Relu().eval(),
        (phones[:1],),
        os.path.join(here, "relu_torch.onnx"),
        input_names=["phonemes"],
        output_names=["pca"],
        opset_version=17,
        dynamo=False,
    )


if __name__ == "__main__":
    main()

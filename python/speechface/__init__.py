"""speechface: speech to lower-face landmarks, ARKit blendshapes and OVR visemes.

The speechface runtime — the same code, and the same bits, as the microcontroller, the
browser build and the ``speechface`` CLI — and its model converter, from Python::

    import numpy as np, speechface
    model = speechface.Model("models/tiny-audio-live.sfm")
    anim = model.animator()
    frames = anim.push(samples_int16)       # any chunk size; frames as they complete
    frames += anim.finish()                 # the frames still in the lookahead
    frames.landmarks                        # (n, 36, 2) float32, the model's 150 px frame
    frames.blendshapes                      # (n, 16) float32 in [0, 1], BLENDSHAPES order
    frames.viseme                           # the strongest OVR viseme of each frame

    speechface.animate(model, "clip.wav")   # a WAV file as `speechface animate` runs it
    data, report = speechface.convert("net.onnx", "prepared/", quant="int8")
    speechface.parity("net.sfm", "net.onnx", ["prepared/"])

Samples are mono at ``model.sample_rate`` (16 kHz for the shipped models): ``int16`` arrays as
they are, float arrays as values in [-1, 1].
"""

from __future__ import annotations

import json
import os
from typing import Iterable, List, Optional, Sequence, Union

import numpy as np

from . import _speechface as _native

__all__ = [
    "BLENDSHAPES",
    "VISEMES",
    "PHONES",
    "Model",
    "Animator",
    "Frames",
    "animate",
    "convert",
    "parity",
]

#: The 16 ARKit blendshape names, in the order of ``Frames.blendshapes``' columns.
BLENDSHAPES = tuple(_native.BLENDSHAPES)
#: The 15 OVR viseme names, in the order of ``Frames.visemes``' columns.
VISEMES = tuple(_native.VISEMES)
#: The 41-phone inventory (``push_phone`` takes these names).
PHONES = tuple(_native.PHONES)
__version__ = _native.VERSION

_LANDMARKS = 36
_FLOATS = _native.FRAME_FLOATS

PathLike = Union[str, "os.PathLike[str]"]


class Frames:
    """Animated video frames, as arrays (one row per frame).

    Attributes: ``index`` (int64), ``time`` (float64, s, the frame's centre on the audio's clock,
    ``(index + 0.5) / fps`` with ``fps`` the model's ``frame_rate``), ``phone`` (the
    phone at the centre, ``"sil"`` for audio-only models), ``landmarks`` ((n, 36, 2) float32),
    ``blendshapes`` ((n, 16) float32), ``visemes`` ((n, 15) float32, rows summing to 1) and
    ``viseme`` (the strongest of each row).
    """

    def __init__(self, raw: bytes, fps: float):
        self.fps = fps
        a = np.frombuffer(raw, dtype="<f4").reshape(-1, _FLOATS)
        self.index = a[:, 0].astype(np.int64)
        self.time = (self.index + 0.5) / fps
        self.phone = [PHONES[int(p)] for p in a[:, 1]]
        lm = 2 + 2 * _LANDMARKS
        bs = lm + len(BLENDSHAPES)
        self.landmarks = a[:, 2:lm].reshape(-1, _LANDMARKS, 2).astype(np.float32)
        self.blendshapes = a[:, lm:bs].astype(np.float32)
        self.visemes = a[:, bs:bs + len(VISEMES)].astype(np.float32)
        self.viseme = [VISEMES[int(k)] for k in np.argmax(self.visemes, axis=1)] if len(a) else []

    def __len__(self) -> int:
        return len(self.index)

    def __add__(self, other: "Frames") -> "Frames":
        out = Frames(b"", self.fps)
        for name in ("index", "time", "landmarks", "blendshapes", "visemes"):
            setattr(out, name, np.concatenate([getattr(self, name), getattr(other, name)]))
        out.phone = self.phone + other.phone
        out.viseme = self.viseme + other.viseme
        return out

    def blendshape(self, name: str) -> np.ndarray:
        """One blendshape's weights over the frames, by its ARKit name."""
        return self.blendshapes[:, BLENDSHAPES.index(name)]

    def __repr__(self) -> str:
        span = f", {self.time[0]:.2f}–{self.time[-1]:.2f} s" if len(self) else ""
        return f"<speechface.Frames: {len(self)} frames{span}>"


class Model:
    """A speechface model file (``.sfm``), checked on loading.

    ``Model(path)`` or ``Model(data=bytes)``. Attributes: ``name``, ``sample_rate``, ``fps`` (the
    nominal video frame rate), ``frame_rate`` (the frames' rate on the audio's clock,
    ``sample_rate / (ratio · hop)``: ``fps`` where the hop divides the sample rate, as at 16 kHz
    and 25 fps, else close to it, 60.150… for 60 fps at 16 kHz; frame times use it),
    ``lookahead_ms``, ``reads_phones``, ``precision`` (``"int8"`` or ``"f32"``),
    ``parameters``.
    """

    def __init__(self, path: Optional[PathLike] = None, *, data: Optional[bytes] = None):
        if (path is None) == (data is None):
            raise TypeError("Model(path) or Model(data=bytes)")
        if path is not None:
            where = os.fspath(path)
            with open(where, "rb") as f:
                data = f.read()
        else:
            where = "model bytes"
        self.path = where
        self._native = _native.Model(bytes(data), where)
        for name in ("name", "sample_rate", "fps", "frame_rate", "lookahead_ms", "reads_phones",
                     "precision", "parameters"):
            setattr(self, name, getattr(self._native, name))

    def animator(self) -> "Animator":
        """A new streaming animator."""
        return Animator(self)

    def __repr__(self) -> str:
        return (f"<speechface.Model {self.name!r}: {self.precision}, {self.sample_rate} Hz, "
                f"{self.fps:g} fps, lookahead {self.lookahead_ms} ms>")


class Animator:
    """Streams audio (and, for models that read them, phone events) into frames."""

    def __init__(self, model: Model):
        self.model = model
        self._native = _native.Animator(model._native)

    def push(self, samples: np.ndarray) -> Frames:
        """Pushes mono samples (``int16``, or floats in [-1, 1]); the frames they complete."""
        a = np.asarray(samples)
        if a.ndim != 1:
            raise ValueError(f"samples must be mono, one dimension (got shape {a.shape})")
        if a.dtype == np.int16:
            raw = self._native.push_i16(a.astype("<i2", copy=False).tobytes())
        elif np.issubdtype(a.dtype, np.floating):
            raw = self._native.push_f32(a.astype("<f4").tobytes())
        else:
            raise TypeError(f"samples must be int16 or float, not {a.dtype}")
        return Frames(raw, self.model.frame_rate)

    def push_phone(self, phone: str, start: float) -> None:
        """Queues a phone (one of ``PHONES``) starting at ``start`` seconds, in time order,
        before the audio that reaches it."""
        self._native.push_phone(phone, float(start))

    def set_viewport(self, scale: float, x: float = 0.0, y: float = 0.0) -> None:
        """Places the landmarks of the frames that follow: ``scale`` × the 150 px frame + (x, y)."""
        self._native.set_viewport(float(scale), float(x), float(y))

    def finish(self) -> Frames:
        """Ends the signal: the frames still in the lookahead. Then ready for a new signal."""
        return Frames(self._native.finish(), self.model.frame_rate)


def _model(model: Union[Model, PathLike]) -> Model:
    return model if isinstance(model, Model) else Model(model)


def animate(model: Union[Model, PathLike], wav: PathLike,
            phones: Optional[PathLike] = None) -> Frames:
    """A mono 16-bit (or float) WAV file, and its phone alignment for models that read phones
    (``.lab``, ``.TextGrid``, ``.tsv``), through the runtime as ``speechface animate`` runs it:
    the same frames as its ``landmarks.json``."""
    m = _model(model)
    raw = _native.animate(m._native, os.fspath(wav), None if phones is None else os.fspath(phones))
    return Frames(raw, m.frame_rate)


def convert(input: PathLike, pipeline: PathLike, out: Optional[PathLike] = None, *,
            quant: str = "int8", calibrate: Optional[PathLike] = None,
            calibration_frames: int = 4000, name: Optional[str] = None, colour: bool = False):
    """Converts a network — an ONNX file exported from PyTorch (``torch.onnx.export``) or Keras
    (tf2onnx), or a ``speechface train`` run folder in builds with training — and the pipeline
    it was trained with (``pipeline.json`` or its prepared folder) into a model file, as
    ``speechface convert`` does. int8 calibrates on prepared data (``calibrate``, default the
    pipeline's folder); ``colour=True`` stores the training speech's long-term spectrum, as
    ``--colour`` does. Returns ``(model bytes, report dict)``; writes ``out`` when given."""
    if name is None:
        name = os.path.splitext(os.path.basename(os.fspath(out)))[0] if out else "speechface model"
    data, report = _native.convert(os.fspath(input), os.fspath(pipeline), quant,
                                   None if calibrate is None else os.fspath(calibrate),
                                   int(calibration_frames), name, bool(colour))
    if out is not None:
        with open(out, "wb") as f:
            f.write(data)
    return data, json.loads(report)


def parity(model: PathLike, reference: PathLike, data: Sequence[PathLike]) -> dict:
    """Checks a model file against the float network it came from (an ONNX file), as
    ``speechface parity`` does, on one prepared folder or WAV files with phones beside them.
    Returns the report; ``report["passed"]`` says whether every bound held."""
    if isinstance(data, (str, bytes, os.PathLike)):
        data = [data]
    report = json.loads(_native.parity(os.fspath(model), os.fspath(reference),
                                       [os.fspath(d) for d in data]))
    report["passed"] = all(c["ok"] for c in report["checks"])
    return report

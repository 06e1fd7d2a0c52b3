"""The Python package against the CLI and the runtime's own promises.

Run by python/check.sh, which installs the package (`pip install ./python`), builds the CLI and
the ONNX fixture data, and passes them in:
  SPEECHFACE           the `speechface` CLI binary
  SPEECHFACE_PREPARED  prepared data with the ONNX exports' shapes (tests/examples/prepared_fixture.rs)
Each test that needs one of them fails, naming it, when it is missing: none is skipped.
"""

import json
import os
import subprocess
import wave
from pathlib import Path

import numpy as np
import pytest

import speechface

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT / "host-tools" / "assets" / "arctic_a0009.wav"
LAB = ROOT / "host-tools" / "assets" / "arctic_a0009_phone.lab"
MODELS = ROOT / "models"
ONNX = ROOT / "tests" / "data" / "onnx"


def need(var):
    value = os.environ.get(var)
    if not value:
        pytest.fail(f"set {var} (python/check.sh does)")
    return value


def read_wav(path):
    with wave.open(str(path)) as w:
        assert w.getnchannels() == 1 and w.getsampwidth() == 2
        return np.frombuffer(w.readframes(w.getnframes()), dtype="<i2"), w.getframerate()


def cli_frames(tmp_path, model, phones=None):
    out = tmp_path / model
    cmd = [need("SPEECHFACE"), "animate", str(MODELS / model), str(CLIP), "--no-video",
           "--out", str(out)]
    if phones:
        cmd += ["--phones", str(phones)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads((out / "landmarks.json").read_text())["frames"]


def assert_same_as_cli(frames, want):
    assert len(frames) == len(want)
    assert [f["frame"] for f in want] == list(frames.index)
    lm = np.array([f["landmarks"] for f in want], dtype=np.float32)
    bs = np.array([[f["blendshapes"][n] for n in speechface.BLENDSHAPES] for f in want],
                  dtype=np.float32)
    vs = np.array([[f["visemes"][n] for n in speechface.VISEMES] for f in want], dtype=np.float32)
    # Bit for bit: the JSON holds each f32's shortest decimal form.
    assert np.array_equal(frames.landmarks.view(np.uint32), lm.view(np.uint32))
    assert np.array_equal(frames.blendshapes.view(np.uint32), bs.view(np.uint32))
    assert np.array_equal(frames.visemes.view(np.uint32), vs.view(np.uint32))
    assert frames.viseme == [f["viseme"] for f in want]
    assert frames.phone == [f["phone"] for f in want]
    assert np.allclose(frames.time, [f["time"] for f in want])


@pytest.mark.parametrize("name", ["tiny-audio.sfm", "tiny-audio-live.sfm"])
def test_animate_and_streaming_give_the_clis_frames(tmp_path, name):
    want = cli_frames(tmp_path, name)
    model = speechface.Model(MODELS / name)
    assert model.sample_rate == 16000 and model.fps == 25 and not model.reads_phones
    assert model.frame_rate == 25  # 640 samples a frame: the audio's clock is the nominal one
    assert_same_as_cli(speechface.animate(model, CLIP), want)
    # Streaming in uneven chunks, as int16 and as floats (sample / 32768): the same bits.
    samples, rate = read_wav(CLIP)
    assert rate == model.sample_rate
    for as_float in (False, True):
        anim = model.animator()
        frames = speechface.Frames(b"", model.frame_rate)
        x = samples.astype(np.float32) / 32768 if as_float else samples
        for start in range(0, len(x), 1234):
            frames += anim.push(x[start:start + 1234])
        frames += anim.finish()
        assert_same_as_cli(frames, want)
        # After finish the animator starts afresh: the same frames again.
        again = anim.push(x) + anim.finish()
        assert np.array_equal(again.landmarks, frames.landmarks)


def test_a_multimodal_model_reads_phones_from_python_as_the_cli_does(tmp_path):
    want = cli_frames(tmp_path, "tiny-multimodal.sfm", LAB)
    model = speechface.Model(MODELS / "tiny-multimodal.sfm")
    assert model.reads_phones and model.precision == "int8"
    frames = speechface.animate(model, CLIP, phones=LAB)
    assert_same_as_cli(frames, want)
    # The lips close in the p of "sharply" (the bilabial in the labels).
    assert "p" in frames.phone
    with pytest.raises(ValueError, match="phones"):
        speechface.animate(model, CLIP)


def test_frames_are_arrays_with_the_documented_shapes_and_ranges():
    model = speechface.Model(MODELS / "tiny-audio-live.sfm")
    frames = speechface.animate(model, CLIP)
    n = len(frames)
    assert n == 78
    assert frames.landmarks.shape == (n, 36, 2) and frames.landmarks.dtype == np.float32
    assert frames.blendshapes.shape == (n, 16) and frames.visemes.shape == (n, 15)
    assert np.all((frames.blendshapes >= 0) & (frames.blendshapes <= 1))
    assert np.allclose(frames.visemes.sum(axis=1), 1, atol=1e-5)
    jaw = frames.blendshape("jawOpen")
    assert jaw.min() < 0.1 and jaw.max() > 0.9
    assert frames.viseme[0] == "sil" and "PP" in frames.viseme
    assert repr(model).startswith("<speechface.Model")


def test_bad_input_gets_clear_errors(tmp_path):
    bad = tmp_path / "bad.sfm"
    bad.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="bad.sfm.*refused"):
        speechface.Model(bad)
    model = speechface.Model(MODELS / "tiny-audio-live.sfm")
    anim = model.animator()
    with pytest.raises(ValueError, match="mono"):
        anim.push(np.zeros((10, 2), dtype=np.int16))
    with pytest.raises(TypeError, match="int16 or float"):
        anim.push(np.zeros(10, dtype=np.int32))
    with pytest.raises(ValueError, match="41 phones"):
        anim.push_phone("xx", 0.0)
    # NaN samples are repaired by the runtime, never NaN landmarks.
    frames = anim.push(np.full(16000, np.nan, dtype=np.float32)) + anim.finish()
    assert len(frames) == 25 and np.isfinite(frames.landmarks).all()
    with pytest.raises(ValueError, match="missing.wav"):
        speechface.animate(model, tmp_path / "missing.wav")


def test_a_pytorch_onnx_export_converts_keeps_parity_and_runs(tmp_path):
    prepared = need("SPEECHFACE_PREPARED")
    onnx = ONNX / "multimodal_torch.onnx"
    out = tmp_path / "torch.sfm"
    data, report = speechface.convert(onnx, prepared, out, quant="int8")
    assert out.read_bytes() == data
    assert report["parameters"] > 0
    model = speechface.Model(out)
    assert model.name == "torch" and model.reads_phones and model.precision == "int8"
    r = speechface.parity(out, onnx, [prepared])
    assert r["passed"], r
    # The converted network runs from Python, at its pipeline's rate (the fixture's 25 kHz),
    # from a file with phones and streamed, the same frames both ways.
    rate = model.sample_rate
    t = np.arange(int(1.2 * rate)) / rate
    tone = (8000 * np.sin(2 * np.pi * 150 * t) * np.sin(np.pi * t / 1.2)).astype("<i2")
    wav_path, tsv = tmp_path / "tone.wav", tmp_path / "tone.tsv"
    with wave.open(str(wav_path), "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate), w.writeframes(tone.tobytes())
    phones = [(0.0, 0.3, "sil"), (0.3, 0.5, "b"), (0.5, 0.9, "aa"), (0.9, 1.2, "sil")]
    tsv.write_text("".join(f"{a} {b} {p}\n" for a, b, p in phones))
    frames = speechface.animate(model, wav_path, phones=tsv)
    assert len(frames) == 30 and np.isfinite(frames.landmarks).all()
    anim = model.animator()
    for a, _, p in phones:
        anim.push_phone(p, a)
    streamed = anim.push(tone) + anim.finish()
    assert np.array_equal(streamed.landmarks.view(np.uint32), frames.landmarks.view(np.uint32))
    assert "b" in streamed.phone and "aa" in streamed.phone
    f32, _ = speechface.convert(onnx, prepared, quant="f32")
    assert speechface.Model(data=f32).precision == "f32"
    with pytest.raises(ValueError, match="quant"):
        speechface.convert(onnx, prepared, quant="int4")

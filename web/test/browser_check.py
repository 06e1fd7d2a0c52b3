#!/usr/bin/env python3
"""The web page in a real browser: headless Chromium loads web/dist/index.html?test=CLIP&model=M,
which runs the clip through the page's own audio path (decodeAudioData, an
AudioBufferSourceNode, the capture AudioWorklet, speechface.js); this script then checks

- every frame's landmarks, blendshapes and visemes against `speechface animate`'s landmarks.json
  for the same model and clip, as f32 bits (any difference fails);
- the page's screenshot against web/test/reference/MODEL.png: the face canvas must match to
  within 1 level of 255 per channel, the whole page on 99 % of its pixels (text may render
  differently on another machine's fonts);
- the live path, `index.html?test=microphone`: Chromium's fake microphone for 3 s through the
  AudioContext (at the model's rate, then at 48 kHz with the page's resampling), the worklet
  and the animator: at least 50 frames, 25 per second of audio time, every value finite.

Chromium is driven over the DevTools protocol on a pipe (--remote-debugging-pipe): nothing but
Python's standard library and the Debian `chromium` package.

    web/test/browser_check.py --dist DIST --model tiny-audio-live.sfm \
        --host-json OUT/landmarks.json --out OUT [--bless]

--bless writes the screenshot as the new reference instead of comparing (look at it first).
"""

import argparse
import base64
import functools
import http.server
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib

WIDTH, HEIGHT = 800, 600
CLIP = "arctic_a0009.wav"


def fail(msg):
    print(f"FAIL {msg}", file=sys.stderr)
    sys.exit(1)


class Chromium:
    """A headless Chromium with the DevTools protocol on fds 3 (to it) and 4 (from it)."""

    def __init__(self, binary):
        self.profile = tempfile.mkdtemp(prefix="sf-chromium-")
        to_r, self.to_w = os.pipe()
        self.from_r, from_w = os.pipe()
        args = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--mute-audio",
                "--no-first-run", "--disable-extensions", f"--user-data-dir={self.profile}",
                "--autoplay-policy=no-user-gesture-required", "--hide-scrollbars",
                "--force-device-scale-factor=1", "--use-fake-device-for-media-stream",
                "--use-fake-ui-for-media-stream", "--remote-debugging-pipe", "about:blank"]

        def fds():
            os.dup2(to_r, 3)
            os.dup2(from_w, 4)

        # close_fds=False: the child keeps the fds 3 and 4 made by dup2 (inheritable); every other
        # descriptor of this process is close-on-exec (Python's default).
        self.proc = subprocess.Popen(args, preexec_fn=fds, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, close_fds=False)
        os.close(to_r)
        os.close(from_w)
        self.buf = b""
        self.next_id = 0

    def call(self, method, params=None, session=None, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_w, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            while b"\0" not in self.buf:
                if time.time() > deadline:
                    fail(f"Chromium did not answer {method} within {timeout} s")
                chunk = os.read(self.from_r, 1 << 20)
                if not chunk:
                    fail(f"Chromium exited while answering {method}")
                self.buf += chunk
            raw, self.buf = self.buf.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    fail(f"Chromium: {method}: {reply['error']}")
                return reply["result"]

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except SystemExit:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def serve(folder):
    """A static HTTP server for `folder` on a free loopback port; returns the port."""
    handler = functools.partial(Quiet, directory=folder)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server.server_address[1]


class Quiet(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".js": "text/javascript", ".wasm": "application/wasm"}

    def log_message(self, *args):
        pass


def run_page(binary, url):
    """Loads `url`, waits for the page's test to finish, returns (result, screenshot PNG)."""
    chrome = Chromium(binary)
    try:
        target = chrome.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = chrome.call("Target.attachToTarget",
                              {"targetId": target, "flatten": True})["sessionId"]
        chrome.call("Emulation.setDeviceMetricsOverride",
                    {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False},
                    session)
        chrome.call("Page.enable", session=session)
        chrome.call("Page.navigate", {"url": url}, session)
        deadline = time.time() + 120
        while True:
            state = chrome.call("Runtime.evaluate",
                                {"expression": "document.body && document.body.dataset.state",
                                 "returnByValue": True}, session)["result"].get("value")
            if state in ("done", "error"):
                break
            if time.time() > deadline:
                fail(f"the page did not finish its test within 120 s (state {state!r})")
            time.sleep(0.2)
        text = chrome.call("Runtime.evaluate",
                           {"expression": "document.getElementById('result').textContent",
                            "returnByValue": True}, session)["result"]["value"]
        result = json.loads(text)
        if state == "error":
            fail(f"the page reports: {result.get('error')}")
        # Let the last frame paint before the screenshot.
        chrome.call("Runtime.evaluate", {
            "expression": "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))",
            "awaitPromise": True}, session)
        png = base64.b64decode(chrome.call("Page.captureScreenshot", {"format": "png"},
                                           session)["data"])
        return result, png
    finally:
        chrome.close()


def decode_png(data):
    """(width, height, channels, rows of bytes) of an 8-bit, non-interlaced PNG."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail("not a PNG")
    at, idat, head = 8, b"", None
    while at < len(data):
        (size,), kind = struct.unpack(">I", data[at:at + 4]), data[at + 4:at + 8]
        body = data[at + 8:at + 8 + size]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + size
    width, height, depth, colour, _, _, interlace = head
    channels = {0: 1, 2: 3, 4: 2, 6: 4}.get(colour)
    if depth != 8 or interlace or channels is None:
        fail(f"PNG kind not handled (depth {depth}, colour {colour}, interlace {interlace})")
    raw, stride, rows, prev = zlib.decompress(idat), width * channels, [], bytearray(width * channels)
    for y in range(height):
        line = raw[y * (stride + 1):(y + 1) * (stride + 1)]
        kind, row = line[0], bytearray(line[1:])
        for i in range(stride):
            a = row[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if kind == 1:
                row[i] = (row[i] + a) & 255
            elif kind == 2:
                row[i] = (row[i] + b) & 255
            elif kind == 3:
                row[i] = (row[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(row))
        prev = row
    return width, height, channels, rows


def compare_png(got, want, rect):
    """(largest channel difference inside `rect`, fraction of pixels differing elsewhere)."""
    gw, gh, gc, grows = decode_png(got)
    ww, wh, wc, wrows = decode_png(want)
    if (gw, gh, gc) != (ww, wh, wc):
        fail(f"screenshot is {gw}×{gh}×{gc}, the reference {ww}×{wh}×{wc}")
    x0, y0 = int(rect["x"]), int(rect["y"])
    x1, y1 = x0 + int(rect["width"]), y0 + int(rect["height"])
    inside, differing = 0, 0
    for y in range(gh):
        for x in range(gw):
            a, b = grows[y][x * gc:(x + 1) * gc], wrows[y][x * gc:(x + 1) * gc]
            d = max(abs(p - q) for p, q in zip(a, b))
            if x0 <= x < x1 and y0 <= y < y1:
                inside = max(inside, d)
            elif d > 0:
                differing += 1
    return inside, differing / (gw * gh)


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def compare_frames(got, want_path):
    want = json.load(open(want_path))["frames"]
    names = list(want[0]["blendshapes"]) if want else []
    visemes = list(want[0]["visemes"]) if want else []
    frames = got["frames"]
    if len(frames) != len(want):
        fail(f"{len(frames)} frames from the browser, {len(want)} from the host")
    bad = 0
    for f, w in zip(frames, want):
        lm = [v for p in w["landmarks"] for v in p]
        ok = (f["frame"] == w["frame"]
              and all(f32(a) == a and f32(a) == f32(b) for a, b in zip(f["landmarks"], lm))
              and all(f32(f["blendshapes"][k]) == f32(w["blendshapes"][n])
                      for k, n in enumerate(names))
              and all(f32(f["visemes"][k]) == f32(w["visemes"][n]) for k, n in enumerate(visemes))
              and f["viseme"] == w["viseme"])
        if not ok:
            bad += 1
            if bad <= 3:
                print(f"frame {f['frame']} differs: browser {f} host {w}", file=sys.stderr)
    if bad:
        fail(f"{bad} of {len(want)} frames differ between the browser and the host")
    return len(want)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dist", required=True, help="the page (web/build.sh's output)")
    ap.add_argument("--model", required=True, help="model file name inside DIST")
    ap.add_argument("--host-json", required=True, help="speechface animate's landmarks.json")
    ap.add_argument("--out", required=True, help="folder for the screenshot and the frames")
    ap.add_argument("--reference", default=os.path.join(os.path.dirname(__file__), "reference"))
    ap.add_argument("--bless", action="store_true", help="write the reference screenshot")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    args = ap.parse_args()

    port = serve(args.dist)
    url = f"http://127.0.0.1:{port}/index.html?test={CLIP}&model={args.model}"
    result, png = run_page(args.chromium, url)
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.splitext(args.model)[0]
    shot = os.path.join(args.out, f"{stem}.png")
    with open(shot, "wb") as f:
        f.write(png)
    with open(os.path.join(args.out, f"{stem}-browser.json"), "w") as f:
        json.dump(result, f)
    n = compare_frames(result, args.host_json)

    # The live path: Chromium's fake microphone (a beeping tone) for 3 s, with the audio
    # context at the model's rate and at 48 kHz (the page resamples).
    for rate in ("", "&rate=48000"):
        mic, _ = run_page(args.chromium, f"http://127.0.0.1:{port}/index.html?test=microphone"
                                         f"&model={args.model}{rate}")
        fps = mic["frames_per_second"]
        if not (mic["finite"] and mic["frames"] >= 50 and abs(fps - 25) < 2.5):
            fail(f"the microphone path with {args.model}{rate}: {mic}")
        print(f"ok   microphone path (Chromium's fake device, AudioContext at "
              f"{mic['context_rate']} Hz): {mic['frames']} frames in 3 s, {fps:.1f} per second "
              f"of audio, all finite")

    reference = os.path.join(args.reference, f"{stem}.png")
    if args.bless:
        os.makedirs(args.reference, exist_ok=True)
        shutil.copyfile(shot, reference)
        print(f"blessed {reference} (frame {result['shown']})")
        return
    if not os.path.exists(reference):
        fail(f"no reference screenshot {reference}: look at {shot}, then rerun with --bless")
    with open(reference, "rb") as f:
        inside, outside = compare_png(png, f.read(), result["canvas"])
    if inside > 1 or outside > 0.01:
        fail(f"screenshot {shot} differs from {reference}: canvas by up to {inside} levels, "
             f"{100 * outside:.2f} % of the other pixels")
    print(f"ok   browser (headless Chromium, the page's AudioWorklet path) = host on {n} frames "
          f"of {CLIP} with {args.model} (landmarks, blendshapes, visemes), bit for bit; screenshot matches its reference "
          f"(canvas within {inside} levels, {100 * outside:.2f} % of other pixels differ)")


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# The WebAssembly build against the host, in Node and in a real browser: builds web/ for
# wasm32-unknown-unknown, animates the bundled clip with `speechface animate`, then
#  - runs it through speechface.js in Node (web/test/node_check.mjs), and
#  - through the page's own audio path in headless Chromium (web/test/browser_check.py: the
#    page from web/build.sh, its AudioWorklet, a screenshot against web/test/reference/),
# and compares every frame's landmarks, blendshapes (and in the browser the visemes) bit for
# bit, for the f32 tiny-audio.sfm and the int8 tiny-audio-live.sfm.
# Needs the rustup target wasm32-unknown-unknown, Node 18 or later and Debian's `chromium`
# (.ci/check installs them).
# Usage: web/check.sh [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
cd "$root"
cargo build --release --locked -q -p speechface-web --target wasm32-unknown-unknown
wasm="${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/release/speechface_web.wasm"
clip=host-tools/assets/arctic_a0009.wav
web/build.sh "$out/dist" > /dev/null
for model in tiny-audio tiny-audio-live; do
    cargo run --locked -q -p speechface-host --bin speechface -- animate "models/$model.sfm" "$clip" \
        --no-video --out "$out/$model" > /dev/null
    node web/test/node_check.mjs "$wasm" "models/$model.sfm" "$clip" "$out/$model/landmarks.json"
    python3 web/test/browser_check.py --dist "$out/dist" --model "$model.sfm" \
        --host-json "$out/$model/landmarks.json" --out "$out/browser"
done

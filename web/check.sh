#!/usr/bin/env bash
# The WebAssembly build against the host: builds web/ for wasm32-unknown-unknown, animates the
# bundled clip with `speechface animate` and with speechface.js in Node, and compares every
# frame's landmarks and blendshapes bit for bit (web/test/node_check.mjs), for the f32
# tiny-audio.sfm and the int8 tiny-audio-live.sfm.
# Needs the rustup target wasm32-unknown-unknown and Node 18 or later (.ci/check installs both).
# Usage: web/check.sh [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
cd "$root"
cargo build --release --locked -q -p speechface-web --target wasm32-unknown-unknown
wasm="${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/release/speechface_web.wasm"
clip=host-tools/assets/arctic_a0009.wav
for model in tiny-audio tiny-audio-live; do
    cargo run --locked -q -p speechface-host --bin speechface -- animate "models/$model.sfm" "$clip" \
        --no-video --out "$out/$model" > /dev/null
    node web/test/node_check.mjs "$wasm" "models/$model.sfm" "$clip" "$out/$model/landmarks.json"
done

#!/usr/bin/env bash
# Assembles the static page in DIST (default web/dist): the page, its scripts, the runtime's
# WebAssembly build, the shipped audio models and the bundled clip. Serve DIST with any static
# server, e.g. `python3 -m http.server -d web/dist 8000`, and open http://localhost:8000/
# (a microphone needs localhost or https).
# Needs the rustup target wasm32-unknown-unknown.
# Usage: web/build.sh [DIST]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dist="${1:-$root/web/dist}"
cd "$root"
cargo build --release --locked -q -p speechface-web --target wasm32-unknown-unknown
wasm="${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/release/speechface_web.wasm"
mkdir -p "$dist"
cp web/index.html web/app.js web/capture.js web/speechface.js "$wasm" "$dist/"
cp models/tiny-audio.sfm models/tiny-audio-live.sfm host-tools/assets/arctic_a0009.wav "$dist/"
echo "$dist"

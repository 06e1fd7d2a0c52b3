#!/usr/bin/env bash
# The Python package: installs ./python into a fresh virtual environment (pip builds it with
# maturin, release), builds the CLI and the ONNX fixture data, and runs the pytest suite, which
# compares the package's frames with the CLI's bit for bit and converts a PyTorch ONNX export.
# Needs python3 with venv and pip, and the package registries (maturin, numpy, pytest from PyPI;
# pyo3 from crates.io).
# Usage: python/check.sh [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"
export CARGO_TARGET_DIR="$target"
venv="$out/venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
"$venv/bin/pip" install -q "./python[test]"
cargo build --release --locked -q -p speechface-host --bin speechface
cargo run --locked -q -p speechface-tests --example prepared_fixture -- "$out/prepared" > /dev/null
SPEECHFACE="$target/release/speechface" SPEECHFACE_PREPARED="$out/prepared" \
    "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests

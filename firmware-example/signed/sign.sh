#!/usr/bin/env bash
# Signs the shipped multimodal and live models with the demo key, for the firmware example's
# signed path (`Model::from_bytes_signed`). `models/regenerate.sh` runs the same; a test fails
# while a signed copy is stale.
#
# THE DEMO KEY IS PUBLIC: demo.secret is committed so that anyone can reproduce this file, and
# so anyone can sign with it. A real device holds its maker's public key, made with
#   speechface keygen --out NAME        (NAME.secret stays with the maker, never in a repository)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here/../.."
cargo build --release --locked -p speechface-host --bin speechface
bin="${CARGO_TARGET_DIR:-target}/release/speechface"
for name in tiny-multimodal tiny-audio-live; do
    "$bin" sign "models/$name.sfm" --key "$here/demo.secret" --out "$here/$name.sfm"
done

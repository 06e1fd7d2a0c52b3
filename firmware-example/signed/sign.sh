#!/usr/bin/env bash
# Signs the shipped multimodal model with the demo key, for the firmware example's signed path
# (`Model::from_bytes_signed`). Run it after `models/regenerate.sh`; a test fails until then.
#
# THE DEMO KEY IS PUBLIC: demo.secret is committed so that anyone can reproduce this file, and
# so anyone can sign with it. A real device holds its maker's public key, made with
#   speechface keygen --out NAME        (NAME.secret stays with the maker, never in a repository)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here/../.."
cargo run --release --locked -p speechface-host --bin speechface -- \
    sign models/tiny-multimodal.sfm --key "$here/demo.secret" --out "$here/tiny-multimodal.sfm"

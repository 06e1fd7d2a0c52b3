#!/usr/bin/env bash
# Regenerates the shipped models and their cards from scratch:
#   models/tiny-multimodal.sfm + .md   (multimodal, int8)
#   models/tiny-audio.sfm + .md        (audio only, int8)
# Steps: the tiny-preset study on the synthetic corpora (Festival speech, articulatory faces;
# `speechface study`), then `convert` of the GRID-like multimodal and speech runs, `parity` of
# each file against its float run on the test speaker, and `card`.
#
# Needs Festival (`apt-get install festival festvox-kallpc16k festvox-kdlpc16k
# festvox-us-slt-hts`) and the training build (burn: about 20 minutes the first time on 2 cores;
# the dev profile shares the test build's artefacts). About 10 minutes on 2 cores after that.
# Work files go to $WORK (default target/models-work).
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${WORK:-target/models-work}
mkdir -p "$WORK"

cargo build -p speechface-host --features train
# A copy, so that rebuilding the workspace meanwhile does not swap the binary under this script.
cp target/debug/speechface "$WORK/speechface"
B="$WORK/speechface"

STUDY=(study --out "$WORK/study" --preset tiny --epochs 30 --samples-per-epoch 16384 --seed 1)
"$B" "${STUDY[@]}"

GRID="$WORK/study/grid"
for pair in multimodal:multimodal speech:audio; do
    arch=${pair%%:*}
    name=tiny-${pair##*:}
    case $arch in
        multimodal) label="tiny multimodal" ;;
        speech) label="tiny audio-only" ;;
    esac
    "$B" convert "$GRID/run-$arch" --pipeline "$GRID/prepared" --out "models/$name.sfm" \
        --name "$label, GRID-like synthetic corpus, 16 kHz" --report "$WORK/$name-convert.json"
    "$B" parity "models/$name.sfm" --reference "$GRID/run-$arch" --data "$GRID/prepared" \
        --report "$WORK/$name-parity.json"
    "$B" card "models/$name.sfm" --run "$GRID/run-$arch" --eval "$GRID/report.json" \
        --parity "$WORK/$name-parity.json" --convert "$WORK/$name-convert.json" \
        --command "models/regenerate.sh (speechface ${STUDY[*]}, then convert, parity, card)" \
        --out "models/$name.md"
done
# The firmware example's signed copy (firmware-example/signed/sign.sh does the same).
"$B" sign models/tiny-multimodal.sfm --key firmware-example/signed/demo.secret \
    --out firmware-example/signed/tiny-multimodal.sfm
echo "regenerated: models/tiny-multimodal.{sfm,md} models/tiny-audio.{sfm,md}, firmware-example/signed/tiny-multimodal.sfm"

#!/usr/bin/env bash
# Regenerates the shipped models and their cards from scratch:
#   models/tiny-multimodal.sfm + .md   (multimodal, int8)
#   models/tiny-audio.sfm + .md        (audio only, f32, lookahead 127.5 ms)
#   models/tiny-audio-live.sfm + .md   (audio only, f32, lookahead 57.5 ms)
# Steps: the tiny-preset study on the synthetic corpora (Festival speech, articulatory faces;
# `speechface study`), then `convert` of its GRID-like multimodal run; for the audio models a
# 12-voice corpus of varied sentences whose faces close the lips in pauses (`corpus synth --text
# varied --rest closed`), prepared with one output frame, centred and with a 60 ms lookahead,
# and 300 epochs each; `parity` of each file against its float run on the test speaker, and
# `card`.
#
# Needs Festival (`apt-get install festival festvox-kallpc16k festvox-kdlpc16k
# festvox-us-slt-hts`), Flite (`apt-get install flite`: voices 9 to 12 of the audio models'
# corpus) and the training build (burn: about 20 minutes the first time on 2 cores; the dev
# profile shares the test build's artefacts). About 10 minutes on 2 cores after that for the
# study, and about 20 for each audio model (they train one after the other).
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
name=tiny-multimodal
"$B" convert "$GRID/run-multimodal" --pipeline "$GRID/prepared" --out "models/$name.sfm" \
    --name "tiny multimodal, GRID-like synthetic corpus, 16 kHz" --report "$WORK/$name-convert.json"
"$B" parity "models/$name.sfm" --reference "$GRID/run-multimodal" --data "$GRID/prepared" \
    --report "$WORK/$name-parity.json"
"$B" card "models/$name.sfm" --run "$GRID/run-multimodal" --eval "$GRID/report.json" \
    --parity "$WORK/$name-parity.json" --convert "$WORK/$name-convert.json" \
    --command "models/regenerate.sh (speechface ${STUDY[*]}, then convert, parity, card)" \
    --out "models/$name.md"

# The audio-only models: varied sentences, 8 Festival and 4 Flite voices, faces at rest in pauses.
V="$WORK/varied"
SYNTH=(corpus synth --preset grid --speakers 12 --seed 1 --text varied --rest closed --out "$V/raw")
TRAIN=(--arch speech --preset tiny --epochs 300 --patience 60 --samples-per-epoch 16384 --seed 1)
"$B" "${SYNTH[@]}"
"$B" corpus import "$V/raw" --format grid --out "$V/corpus"
"$B" corpus prepare "$V/corpus" --windows 28,11,1 --out "$V/prepared"
"$B" corpus prepare "$V/corpus" --windows 28,11,1 --lookahead-ms 60 --out "$V/prepared-live"
for pair in audio:prepared audio-live:prepared-live; do
    kind=${pair%%:*}
    prep="$V/${pair##*:}"
    run="$V/run-$kind"
    name=tiny-$kind
    case $kind in
        audio) label="tiny audio-only" ;;
        audio-live) label="tiny audio-only live (57.5 ms lookahead)" ;;
    esac
    "$B" train "$prep" "${TRAIN[@]}" --out "$run"
    "$B" eval "$prep" --run "$run" --out "$V/$name-eval"
    # f32: at int8 these saturated networks pass the 0.5 px parity bound on some frames
    # (0.83 and 1.0 px at most, 0.04 px on average; docs/training.md).
    "$B" convert "$run" --pipeline "$prep" --out "models/$name.sfm" --quant f32 \
        --name "$label, varied-text synthetic corpus, 16 kHz" --report "$WORK/$name-convert.json"
    "$B" parity "models/$name.sfm" --reference "$run" --data "$prep" \
        --report "$WORK/$name-parity.json"
    "$B" card "models/$name.sfm" --run "$run" --eval "$V/$name-eval.json" \
        --parity "$WORK/$name-parity.json" --convert "$WORK/$name-convert.json" \
        --command "models/regenerate.sh (speechface ${SYNTH[*]}; corpus import; corpus prepare --windows 28,11,1 [--lookahead-ms 60]; train ${TRAIN[*]}; then eval, convert --quant f32, parity, card)" \
        --out "models/$name.md"
done
# The firmware example's signed copy (firmware-example/signed/sign.sh does the same).
"$B" sign models/tiny-multimodal.sfm --key firmware-example/signed/demo.secret \
    --out firmware-example/signed/tiny-multimodal.sfm
echo "regenerated: models/tiny-multimodal.{sfm,md} models/tiny-audio{,-live}.{sfm,md}, firmware-example/signed/tiny-multimodal.sfm"

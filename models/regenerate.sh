#!/usr/bin/env bash
# Regenerates the shipped models and their cards from scratch:
#   models/tiny-multimodal.sfm + .md   (multimodal, int8, lookahead 287.5 ms)
#   models/tiny-audio.sfm + .md        (audio only, f32, lookahead 127.5 ms)
#   models/tiny-audio-live.sfm + .md   (audio only, int8, lookahead 57.5 ms)
# All three learn from one synthetic corpus: 12 voices (8 Festival, 4 Flite) reading varied
# sentences, with faces whose lips close in pauses (`corpus synth --text varied --rest closed`).
# The multimodal model: centred windows 28,11,5, 100 epochs (patience 20), int8. The audio
# models: one output frame, 300 epochs each; the centred one f32 with the lip gap weighted in its
# loss (`--gap-weight 4`), the live one (60 ms lookahead) trained with int8-aware noise
# (`--quant-noise 16`) and int8. Then `parity` of each file
# against its float run on the test speaker, and `card`.
#
# Needs Festival (`apt-get install festival festvox-kallpc16k festvox-kdlpc16k
# festvox-us-slt-hts`), Flite (`apt-get install flite`: voices 9 to 12) and the training build
# (burn: about 20 minutes the first time on 2 cores; the dev profile shares the test build's
# artefacts). After that, about 5 minutes for the corpus, 5 for the multimodal model and about 20
# for each audio model (one after the other).
# Work files go to $WORK (default target/models-work).
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${WORK:-target/models-work}
mkdir -p "$WORK"

cargo build -p speechface-host --features train
# A copy, so that rebuilding the workspace meanwhile does not swap the binary under this script.
cp target/debug/speechface "$WORK/speechface"
B="$WORK/speechface"

# The corpus: varied sentences, 8 Festival and 4 Flite voices, faces at rest in pauses.
V="$WORK/varied"
SYNTH=(corpus synth --preset grid --speakers 12 --seed 1 --text varied --rest closed --out "$V/raw")
TRAIN=(--arch speech --preset tiny --epochs 300 --patience 60 --samples-per-epoch 16384 --seed 1)
"$B" "${SYNTH[@]}"
"$B" corpus import "$V/raw" --format grid --out "$V/corpus"
# One shipped model: NAME PREPARED LABEL PREPARE-NOTE CONVERT-ARGS -- TRAIN-ARGS…: train, evaluate on
# the test speaker, convert, check parity, write the card (its command line says how it was made).
ship() {
    local name=$1 prep=$2 label=$3 note=$4 quant=$5
    shift 6
    local run="$V/run-${name#tiny-}"
    "$B" train "$prep" "$@" --out "$run"
    "$B" eval "$prep" --run "$run" --out "$V/$name-eval"
    # shellcheck disable=SC2086 # $quant is empty or one option and its value
    "$B" convert "$run" --pipeline "$prep" --out "models/$name.sfm" $quant \
        --name "$label, varied-text synthetic corpus, 16 kHz" --report "$WORK/$name-convert.json"
    "$B" parity "models/$name.sfm" --reference "$run" --data "$prep" \
        --report "$WORK/$name-parity.json"
    "$B" card "models/$name.sfm" --run "$run" --eval "$V/$name-eval.json" \
        --parity "$WORK/$name-parity.json" --convert "$WORK/$name-convert.json" \
        --command "models/regenerate.sh (speechface ${SYNTH[*]}; corpus import; corpus prepare $note; train $*; then eval, convert${quant:+ $quant}, parity, card)" \
        --out "models/$name.md"
}
"$B" corpus prepare "$V/corpus" --windows 28,11,5 --out "$V/prepared-mm"
"$B" corpus prepare "$V/corpus" --windows 28,11,1 --out "$V/prepared"
"$B" corpus prepare "$V/corpus" --windows 28,11,1 --lookahead-ms 60 --out "$V/prepared-live"
ship tiny-multimodal "$V/prepared-mm" "tiny multimodal" "--windows 28,11,5" "" -- \
    --arch multimodal --preset tiny --epochs 100 --patience 20 --samples-per-epoch 16384 --seed 1
# f32: at int8 this saturated network passes the 0.5 px parity bound on some frames (0.83 px at
# most, 0.04 px on average; docs/training.md). The lip gap's error weighs 4 × in its loss
# (`--gap-weight 4`): more pauses closed on real speech over two seeds, the same bilabials.
ship tiny-audio "$V/prepared" "tiny audio-only" "--windows 28,11,1" "--quant f32" -- "${TRAIN[@]}" \
    --gap-weight 4
# int8-aware noise brings the live one within the bound (0.49 px; 1.00 without).
ship tiny-audio-live "$V/prepared-live" "tiny audio-only live (57.5 ms lookahead)" \
    "--windows 28,11,1 --lookahead-ms 60" "" -- "${TRAIN[@]}" --quant-noise 16
# The firmware example's signed copies (firmware-example/signed/sign.sh does the same).
for name in tiny-multimodal tiny-audio-live; do
    "$B" sign "models/$name.sfm" --key firmware-example/signed/demo.secret \
        --out "firmware-example/signed/$name.sfm"
done
echo "regenerated: models/tiny-multimodal.{sfm,md} models/tiny-audio{,-live}.{sfm,md}, firmware-example/signed/{tiny-multimodal,tiny-audio-live}.sfm"

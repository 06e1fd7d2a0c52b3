#!/usr/bin/env bash
# Regenerates the shipped models and their cards from scratch:
#   models/tiny-multimodal.sfm + .md   (multimodal, int8, lookahead 287.5 ms)
#   models/tiny-audio.sfm + .md        (audio only, f32, lookahead 127.5 ms)
#   models/tiny-audio-live.sfm + .md   (audio only, int8, lookahead 57.5 ms)
# One synthetic corpus: 12 voices (8 Festival, 4 Flite) reading varied sentences, with faces whose
# lips close in pauses (`corpus synth --text varied --rest closed`). The multimodal model learns
# from it as it is. The audio models learn from it with more voices added (`corpus faces`):
# 48 espeak-ng voices reading the corpus's sentences (`host-tools/scripts/more_voices.py
# espeak`, two draws: 16 voices, then 32 more), aligned with pocketsphinx (`align_phones.py`), and
# 600 of the corpus's own utterances 0.9–1.1 × as fast (`more_voices.py speed`). The validation
# (s8) and test (s9) voices stay those of the plain corpus.
# The multimodal model: centred windows 28,11,5, 100 epochs (patience 20), int8. The audio
# models: one output frame, 300 epochs each, the lip gap weighted in the loss (`--gap-weight 4`)
# and its errors towards open 11 × (`--open-penalty 10`); the centred one f32, the live one (60 ms
# lookahead) trained with int8-aware noise (`--quant-noise 16`) and int8. Then `parity` of each
# file against its float run on the test speaker, and `card`.
#
# Needs Festival (`apt-get install festival festvox-kallpc16k festvox-kdlpc16k
# festvox-us-slt-hts`), Flite (`apt-get install flite`: voices 9 to 12), espeak-ng and sox
# (`apt-get install espeak-ng sox`), pocketsphinx for the alignment (`python3 -m pip install
# pocketsphinx==5.1.1`) and the training build (burn: about 20 minutes the first time on 2 cores;
# the dev profile shares the test build's artefacts). After that, about 5 minutes for the corpus,
# 15 for the extra voices (most of it alignment), 5 for the multimodal model and about 20 for each
# audio model (one after the other).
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
# The audio models' corpus: the same with more voices (the voices' folders are remade each time).
rm -rf "$V/espeak" "$V/espeak2" "$V/speed" "$V/raw-voices"
python3 host-tools/scripts/more_voices.py espeak "$V/raw" "$V/espeak" --per-speaker 115 --voices 16 --seed 1
python3 host-tools/scripts/more_voices.py espeak "$V/raw" "$V/espeak2" --per-speaker 200 --voices 32 --seed 5
python3 host-tools/scripts/more_voices.py speed "$V/raw" "$V/speed" --speakers 1,2,3,4,5,6,7,10,11,12 \
    --per-speaker 60 --seed 3
python3 host-tools/scripts/align_phones.py "$V/espeak"
python3 host-tools/scripts/align_phones.py "$V/espeak2"
cp -r "$V/raw" "$V/raw-voices"
"$B" corpus faces --clips "$V/espeak" --clips "$V/espeak2" --clips "$V/speed" --out "$V/raw-voices" \
    --rest closed
"$B" corpus import "$V/raw-voices" --format grid --out "$V/corpus-voices"
# One shipped model: NAME PREPARED LABEL PREPARE-NOTE CONVERT-ARGS CORPUS-NOTE -- TRAIN-ARGS…: train, evaluate on
# the test speaker, convert, check parity, write the card (its command line says how it was made).
ship() {
    local name=$1 prep=$2 label=$3 note=$4 quant=$5 corpus=$6
    shift 7
    local run="$V/run-${name#tiny-}"
    "$B" train "$prep" "$@" --out "$run"
    "$B" eval "$prep" --run "$run" --out "$V/$name-eval"
    # shellcheck disable=SC2086 # $quant is empty or options (and their values)
    "$B" convert "$run" --pipeline "$prep" --out "models/$name.sfm" $quant \
        --name "$label, varied-text synthetic corpus, 16 kHz" --report "$WORK/$name-convert.json"
    "$B" parity "models/$name.sfm" --reference "$run" --data "$prep" \
        --report "$WORK/$name-parity.json"
    "$B" card "models/$name.sfm" --run "$run" --eval "$V/$name-eval.json" \
        --parity "$WORK/$name-parity.json" --convert "$WORK/$name-convert.json" \
        --command "models/regenerate.sh (speechface ${SYNTH[*]}; $corpus; corpus prepare $note; train $*; then eval, convert${quant:+ $quant}, parity, card)" \
        --out "models/$name.md"
}
"$B" corpus prepare "$V/corpus" --windows 28,11,5 --out "$V/prepared-mm"
# The plain corpus's validation and test voices (s8, s9) stay the held-out ones.
HELD=(--val-speakers 1 --test-speakers 1)
"$B" corpus prepare "$V/corpus-voices" --windows 28,11,1 "${HELD[@]}" --out "$V/prepared"
"$B" corpus prepare "$V/corpus-voices" --windows 28,11,1 --lookahead-ms 60 "${HELD[@]}" \
    --out "$V/prepared-live"
VOICED="corpus faces of 48 espeak-ng voices (more_voices.py espeak, align_phones.py) and of 600 utterances at 0.9-1.1 x speed (more_voices.py speed); corpus import"
ship tiny-multimodal "$V/prepared-mm" "tiny multimodal" "--windows 28,11,5" "" "corpus import" -- \
    --arch multimodal --preset tiny --epochs 100 --patience 20 --samples-per-epoch 16384 --seed 1
# The lip gap's error weighs 4 × in the loss (`--gap-weight 4`), and 11 × where the prediction is
# wider than the face (`--open-penalty 10`): with the extra voices, this is what closes real
# bilabials (docs/training.md). f32: at int8 this saturated network passes the 0.5 px parity
# bound on some frames.
# Both audio models carry their training speech's long-term spectrum (`convert --colour`): the
# animator moves a real channel's colour towards it (speechface::colour; docs/training.md).
ship tiny-audio "$V/prepared" "tiny audio-only" "--windows 28,11,1 ${HELD[*]}" "--quant f32 --colour" "$VOICED" \
    -- "${TRAIN[@]}" --gap-weight 4 --open-penalty 10
# int8-aware noise keeps the live one within the bound at int8.
ship tiny-audio-live "$V/prepared-live" "tiny audio-only live (57.5 ms lookahead)" \
    "--windows 28,11,1 --lookahead-ms 60 ${HELD[*]}" "--colour" "$VOICED" -- "${TRAIN[@]}" --gap-weight 4 \
    --open-penalty 10 --quant-noise 16
# The firmware example's signed copies (firmware-example/signed/sign.sh does the same).
for name in tiny-multimodal tiny-audio-live; do
    "$B" sign "models/$name.sfm" --key firmware-example/signed/demo.secret \
        --out "firmware-example/signed/$name.sfm"
done
echo "regenerated: models/tiny-multimodal.{sfm,md} models/tiny-audio{,-live}.{sfm,md}, firmware-example/signed/{tiny-multimodal,tiny-audio-live}.sfm"

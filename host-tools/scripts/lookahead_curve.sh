#!/usr/bin/env bash
# Quality against lookahead (docs/training.md, "Quality against lookahead"): one audio network per
# lookahead on the varied-text corpus, each measured on the bundled real clips and on the
# synthetic test voice, then `speechface lookahead-curve` for the table and the plot.
# Usage: host-tools/scripts/lookahead_curve.sh WORK [SPEECHFACE]   (about 7 minutes per
# lookahead on 2 cores; needs Festival, Flite and the `train` build)
set -euo pipefail
work=${1:?usage: lookahead_curve.sh WORK [SPEECHFACE]}
B=${2:-speechface}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$work"
[ -f "$work/raw/synth.json" ] || "$B" corpus synth --preset grid --speakers 12 --seed 1 \
    --text varied --rest closed --out "$work/raw"
[ -f "$work/corpus/corpus.json" ] || "$B" corpus import "$work/raw" --format grid --out "$work/corpus"
models=(); reports=()
for L in 10 20 40 60 80 120 centred 200; do
    if [ "$L" = centred ]; then args=(); else args=(--lookahead-ms "$L"); fi
    "$B" corpus prepare "$work/corpus" --windows 28,11,1 "${args[@]}" --out "$work/prep-$L"
    "$B" train "$work/prep-$L" --arch speech --preset tiny --epochs 100 --patience 20 \
        --samples-per-epoch 16384 --seed 1 --out "$work/run-$L"
    "$B" convert "$work/run-$L" --pipeline "$work/prep-$L" --out "$work/m-$L.sfm"
    "$B" eval "$work/prep-$L" --run "$work/run-$L" --out "$work/eval-$L"
    models+=("$work/m-$L.sfm"); reports+=(--synthetic "$work/eval-$L.json")
done
"$B" lookahead-curve "${models[@]}" --clips "$root/tests/data/realspeech" --clips "$root/tests/data" \
    "${reports[@]}" --out "$work/curve"

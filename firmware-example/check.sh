#!/usr/bin/env bash
# The firmware example, checked: builds it, runs it in QEMU (mps2-an386), and compares its log,
# line for line, with the log the host runtime computes for the same model and clip (written
# afresh by the tests crate) and with the committed snapshot `expected/qemu.txt`; then checks the
# section sizes, the painted stack's high-water mark and the MFSC and network instruction counts
# against `budgets.txt`.
# Needs qemu-system-arm, defmt-print and GNU size (.ci/check installs them).
# Usage: firmware-example/check.sh [OUT_DIR]   (OUT_DIR keeps the logs; default: a temp folder)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"

echo "host: expected log from the host runtime"
(cd "$root" && cargo run --quiet --locked -p speechface-tests --example firmware_expected -- "$out/host.txt")

echo "firmware: build"
(cd "$here" && cargo build --release --locked --quiet)
target_dir="${CARGO_TARGET_DIR:-$here/target}"
elf="$target_dir/thumbv7em-none-eabihf/release/speechface-firmware"

echo "firmware: run in QEMU"
(cd "$here" && ICOUNT=1 timeout 600 ./qemu-run.sh "$elf") > "$out/qemu-full.txt"
grep -v '^measure: ' "$out/qemu-full.txt" > "$out/qemu.txt" || true

status=0
compare() {
    if diff -u "$2" "$out/qemu.txt" > "$out/diff-$1.txt"; then
        echo "ok   firmware log = $1 ($(wc -l < "$out/qemu.txt") lines)"
    else
        echo "FAIL firmware log differs from $1:"; head -20 "$out/diff-$1.txt"; status=1
    fi
}
compare "host runtime" "$out/host.txt"
compare "committed snapshot" "$here/expected/qemu.txt"

# Section sizes (GNU size, SysV format) and the stack high-water mark the firmware printed.
declare -A got
while read -r name size _; do
    case $name in
        .vector_table) got[vectors]=$size ;;
        .text) got[text]=$size ;;
        .rodata) got[rodata]=$size ;;
        .data) got[data]=$size ;;
        .bss) got[bss]=$size ;;
    esac
done < <(size -A "$elf")
got[stack]=$(sed -n 's/^measure: stack high-water \([0-9]*\) B.*/\1/p' "$out/qemu-full.txt")
if [ -z "${got[stack]}" ]; then echo "FAIL no stack high-water line in the firmware log"; exit 1; fi
# Speed, from the QEMU instruction counts (deterministic with -icount shift=0): instructions per
# audio frame of MFSC, and per video frame of the network in milli-instructions per MAC (the
# integer arithmetic of the shell).
got[mfsc]=$(sed -n 's/^measure: mfsc \([0-9]*\) instructions per audio frame.*/\1/p' "$out/qemu-full.txt")
net=$(sed -n 's/^measure: network \([0-9]*\) instructions per video frame, \([0-9]*\) MACs.*/\1 \2/p' "$out/qemu-full.txt")
if [ -z "${got[mfsc]}" ] || [ -z "$net" ]; then echo "FAIL no MFSC or network count in the firmware log"; exit 1; fi
read -r net_instructions net_macs <<< "$net"
got[net_mpm]=$(( (net_instructions * 1000 + net_macs - 1) / net_macs ))
got[flash]=$((got[vectors] + got[text] + got[rodata] + got[data]))
got[ram]=$((got[data] + got[bss] + got[stack]))
printf '%-8s %8s %8s\n' part value limit
while read -r name limit; do
    case $name in ''|'#'*) continue ;; esac
    v=${got[$name]}
    if [ "$v" -le "$limit" ]; then mark=ok; else mark=FAIL; status=1; fi
    printf '%-8s %8d %8d %s\n' "$name" "$v" "$limit" "$mark"
done < "$here/budgets.txt"
grep '^measure: ' "$out/qemu-full.txt" | sed 's/^/  /'
exit $status

#!/usr/bin/env bash
# The firmware example, checked on four Arm cores and a RISC-V one: builds it for each target,
# runs it in QEMU on the board model for its core (qemu-run.sh), and compares its log, line for line, with the log
# the host runtime computes for the same models and clip (written afresh by the tests crate)
# and with the committed snapshot `expected/qemu.txt`; then checks the section sizes, the painted
# stack's high-water mark and the MFSC and network instruction counts against the budgets:
# `budgets.txt` for the Cortex-M4F (the main target), `budgets-cores.txt` for the others. Ends
# with the real-time table (instructions per second at 25 fps on a named part of each core).
#   thumbv7em-none-eabihf   Cortex-M4F  mps2-an386   DSP kernels
#   thumbv8m.main-none-eabihf  Cortex-M33  mps2-an505   DSP kernels (target-cpu=cortex-m33)
#   thumbv7m-none-eabi      Cortex-M3   mps2-an385   scalar kernels, integer front-end
#   thumbv6m-none-eabi      Cortex-M0+  mps2-an385   scalar kernels, integer front-end (Armv6-M
#                                       code on the M3 model: the same instructions an M0+ runs)
#   riscv32imc-unknown-none-elf  RV32IMC (ESP32-C3's ISA)  virt  scalar kernels, integer front-end
# Needs qemu-system-arm, qemu-system-riscv32 (Debian qemu-system-misc), defmt-print, GNU size and
# the five rustup targets (.ci/check installs them).
# The Armv7E-M ELF also runs on the AN500's Cortex-M7, and a build with `--features paper` runs the
# paper-preset multimodal model there, its 4.7 MB read from the board's external RAM.
# Usage: firmware-example/check.sh [OUT_DIR] [TARGET…]   (OUT_DIR keeps the logs; default: a
# temp folder; TARGETs: default all five)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
out="${1:-$(mktemp -d)}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(thumbv7em-none-eabihf thumbv8m.main-none-eabihf thumbv7m-none-eabi thumbv6m-none-eabi riscv32imc-unknown-none-elf)
mkdir -p "$out"
target_dir="${CARGO_TARGET_DIR:-$here/target}"

echo "host: expected logs from the host runtime (f32 and integer front-ends)"
(cd "$root" && cargo run --quiet --locked -p speechface-tests --example firmware_expected -- "$out/host.txt")
(cd "$root" && cargo run --quiet --locked -p speechface-tests --example firmware_expected -- "$out/host-fixed.txt" --fixed)

status=0
declare -A table
run_target() {
    local target=$1 dir="$out/$1" features=() host="$out/host.txt" snapshot="$here/expected/qemu.txt"
    mkdir -p "$dir"
    # No FPU, no DSP: the portable kernels and the integer front-end.
    case $target in
        thumbv7m-* | thumbv6m-* | riscv32imc-*)
            features=(--no-default-features --features fixed)
            host="$out/host-fixed.txt" snapshot="$here/expected/qemu-fixed.txt" ;;
    esac
    echo
    echo "== $target: build, run in QEMU"
    (cd "$here" && cargo build --release --locked --quiet --target "$target" "${features[@]}")
    local elf="$target_dir/$target/release/speechface-firmware"
    (cd "$here" && ICOUNT=1 timeout 900 ./qemu-run.sh "$elf") > "$dir/qemu-full.txt"
    grep -v '^measure: ' "$dir/qemu-full.txt" > "$dir/qemu.txt" || true
    compare() {
        if diff -u "$2" "$dir/qemu.txt" > "$dir/diff-$1.txt"; then
            echo "ok   firmware log = $1 ($(wc -l < "$dir/qemu.txt") lines)"
        else
            echo "FAIL firmware log differs from $1:"; head -20 "$dir/diff-$1.txt"; status=1
        fi
    }
    compare "host runtime" "$host"
    compare "committed snapshot" "$snapshot"

    # Section sizes (GNU size, SysV format) and the stack high-water mark the firmware printed.
    declare -A got=([vectors]=0 [ehframe]=0)
    while read -r name size _; do
        case $name in
            .vector_table) got[vectors]=$size ;;
            .text) got[text]=$size ;;
            .rodata) got[rodata]=$size ;;
            .data) got[data]=$size ;;
            .eh_frame) got[ehframe]=$size ;;
            .bss) got[bss]=$size ;;
        esac
    done < <(size -A "$elf")
    got[stack]=$(sed -n 's/^measure: stack high-water \([0-9]*\) B.*/\1/p' "$dir/qemu-full.txt")
    if [ -z "${got[stack]}" ]; then echo "FAIL no stack high-water line in the firmware log"; status=1; return; fi
    # Speed, from the QEMU instruction counts (deterministic with -icount shift=0): instructions
    # per audio frame of MFSC, and per video frame of the network in milli-instructions per MAC
    # (the integer arithmetic of the shell).
    got[mfsc]=$(sed -n 's/^measure: mfsc \([0-9]*\) instructions per audio frame.*/\1/p' "$dir/qemu-full.txt")
    got[mfsc_fixed]=$(sed -n 's/^measure: mfsc fixed \([0-9]*\) instructions per audio frame.*/\1/p' "$dir/qemu-full.txt")
    local net net_instructions net_macs
    net=$(sed -n 's/^measure: network \([0-9]*\) instructions per video frame, \([0-9]*\) MACs.*/\1 \2/p' "$dir/qemu-full.txt")
    if [ -z "${got[mfsc]}" ] || [ -z "$net" ]; then echo "FAIL no MFSC or network count in the firmware log"; status=1; return; fi
    read -r net_instructions net_macs <<< "$net"
    got[net_mpm]=$(( (net_instructions * 1000 + net_macs - 1) / net_macs ))
    got[flash]=$((got[vectors] + got[text] + got[rodata] + got[ehframe] + got[data]))
    got[ram]=$((got[data] + got[bss] + got[stack]))
    got[animator]=$(sed -n 's/^measure: animator \([0-9]*\) instructions per video frame.*/\1/p' "$dir/qemu-full.txt")
    got[live]=$(sed -n 's/^measure: live animator \([0-9]*\) instructions per video frame.*/\1/p' "$dir/qemu-full.txt")
    table[$target]="${got[animator]} ${got[live]} ${got[mfsc]} ${got[mfsc_fixed]} ${got[net_mpm]}"
    printf '%-8s %8s %8s\n' part value limit
    local name limit v mark
    while read -r name limit; do
        v=${got[$name]}
        if [ "$v" -le "$limit" ]; then mark=ok; else mark=FAIL; status=1; fi
        printf '%-8s %8d %8d %s\n' "$name" "$v" "$limit" "$mark"
    done < <(if [ "$target" = thumbv7em-none-eabihf ]; then
                 grep -v -e '^#' -e '^$' "$here/budgets.txt"
             else
                 awk -v t="$target" '$1 == t { print $2, $3 }' "$here/budgets-cores.txt"
             fi)
    grep '^measure: ' "$dir/qemu-full.txt" | sed 's/^/  /'
}
for t in "${targets[@]}"; do run_target "$t"; done

# The Armv7E-M build also on the AN500's Cortex-M7 (the same ELF): the same log, and its counts.
if [[ " ${targets[*]} " == *" thumbv7em-none-eabihf "* ]]; then
    echo
    echo "== thumbv7em-none-eabihf on the Cortex-M7 (mps2-an500): the same ELF"
    m7="$out/cortex-m7"
    mkdir -p "$m7"
    (cd "$here" && BOARD=an500 ICOUNT=1 timeout 900 ./qemu-run.sh \
        "$target_dir/thumbv7em-none-eabihf/release/speechface-firmware") > "$m7/qemu-full.txt"
    grep -v '^measure: ' "$m7/qemu-full.txt" > "$m7/qemu.txt" || true
    if diff -u "$out/host.txt" "$m7/qemu.txt" > "$m7/diff.txt"; then
        echo "ok   firmware log on the M7 = host runtime ($(wc -l < "$m7/qemu.txt") lines)"
    else
        echo "FAIL the M7's firmware log differs from the host's:"; head -20 "$m7/diff.txt"; status=1
    fi
    count() { sed -n "s/^measure: $1 \([0-9]*\) instructions per $2.*/\1/p" "$m7/qemu-full.txt"; }
    table[cortex-m7]="$(count animator 'video frame') $(count 'live animator' 'video frame') $(count mfsc 'audio frame') $(count 'mfsc fixed' 'audio frame') ${table[thumbv7em-none-eabihf]##* }"
    targets+=(cortex-m7)
fi

# The paper-preset multimodal model on the M7: its 4.7 MB stand-in (seeded weights, written by the
# tests crate) in the AN500's external RAM by QEMU's loader, read there in place (src/paper.rs):
# the same log as the host's, its count and RAM against budgets-cores.txt's `cortex-m7-paper` lines.
# Built last: it replaces the Armv7E-M ELF.
paper=
if [[ " ${targets[*]} " == *" thumbv7em-none-eabihf "* ]]; then
    echo
    echo "== the paper-preset multimodal model on the Cortex-M7 (mps2-an500), read from external RAM"
    pp="$out/cortex-m7-paper"
    mkdir -p "$pp"
    (cd "$root" && cargo run --quiet --locked -p speechface-tests --example firmware_paper -- "$pp/model.bin" "$pp/host.txt")
    (cd "$here" && cargo build --release --locked --quiet --target thumbv7em-none-eabihf --features paper)
    elf="$target_dir/thumbv7em-none-eabihf/release/speechface-firmware"
    (cd "$here" && BOARD=an500 ICOUNT=1 LOAD="$pp/model.bin@0x60000000" timeout 900 ./qemu-run.sh "$elf") > "$pp/qemu-full.txt"
    grep -v '^measure: ' "$pp/qemu-full.txt" > "$pp/qemu.txt" || true
    for ref in "host runtime:$pp/host.txt" "committed snapshot:$here/expected/qemu-paper.txt"; do
        if diff -u "${ref#*:}" "$pp/qemu.txt" > "$pp/diff.txt"; then
            echo "ok   paper-preset log on the M7 = ${ref%%:*} ($(wc -l < "$pp/qemu.txt") lines)"
        else
            echo "FAIL the paper-preset log differs from the ${ref%%:*}:"; head -20 "$pp/diff.txt"; status=1
        fi
    done
    paper=$(sed -n 's/^measure: paper animator \([0-9]*\) instructions per video frame.*/\1/p' "$pp/qemu-full.txt")
    stack=$(sed -n 's/^measure: stack high-water \([0-9]*\) B.*/\1/p' "$pp/qemu-full.txt")
    if [ -z "$paper" ] || [ -z "$stack" ]; then
        echo "FAIL no paper animator count or stack line in the log"; status=1; paper=
    else
        declare -A pgot=([animator]=$paper)
        while read -r name size _; do
            case $name in .data | .bss) pgot[ram]=$(( ${pgot[ram]:-$stack} + size )) ;; esac
        done < <(size -A "$elf")
        while read -r name limit; do
            v=${pgot[$name]}
            if [ "$v" -le "$limit" ]; then mark=ok; else mark=FAIL; status=1; fi
            printf '%-8s %8d %8d %s\n' "$name" "$v" "$limit" "$mark"
        done < <(awk '$1 == "cortex-m7-paper" { print $2, $3 }' "$here/budgets-cores.txt")
    fi
    grep '^measure: ' "$pp/qemu-full.txt" | sed 's/^/  /'
fi

# Real-time load: 25 video frames (100 MFSC frames) per second of audio; one cycle per
# instruction (a lower bound: loads and multiplies take more on some of these cores).
echo
echo "Real time at 25 fps (instructions per second; load on the part at its clock):"
printf '%-27s %-22s %14s %14s %9s %9s %8s\n' target part multimodal live mfsc-f32 mfsc-int net/MAC
part() {
    case $1 in
        thumbv7em-none-eabihf) echo "STM32F405 168 MHz" ;;
        thumbv8m.main-none-eabihf) echo "RP2350 150 MHz" ;;
        thumbv7m-none-eabi) echo "STM32F103 72 MHz" ;;
        thumbv6m-none-eabi) echo "RP2040 133 MHz" ;;
        riscv32imc-unknown-none-elf) echo "ESP32-C3 160 MHz" ;;
        cortex-m7) echo "STM32H743 480 MHz" ;;
    esac
}
for t in "${targets[@]}"; do
    [ -n "${table[$t]:-}" ] || continue
    read -r mm live mfsc mfsc_fixed mpm <<< "${table[$t]}"
    p=$(part "$t"); mhz=${p% MHz}; mhz=${mhz##* }
    printf '%-27s %-22s %7d.%d M %3d%% %7d.%d M %3d%% %9d %9d %4d.%03d\n' "$t" "$p" \
        $((mm * 25 / 1000000)) $((mm * 25 / 100000 % 10)) $((mm * 25 / (mhz * 10000))) \
        $((live * 25 / 1000000)) $((live * 25 / 100000 % 10)) $((live * 25 / (mhz * 10000))) \
        "$mfsc" "$mfsc_fixed" $((mpm / 1000)) $((mpm % 1000))
done
if [ -n "$paper" ]; then
    printf 'paper preset (multimodal) on the Cortex-M7, STM32H743 480 MHz: %d.%d M per second, %d%%\n' \
        $((paper * 25 / 1000000)) $((paper * 25 / 100000 % 10)) $((paper * 25 / 4800000))
fi
exit $status

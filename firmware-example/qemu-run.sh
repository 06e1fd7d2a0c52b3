#!/usr/bin/env bash
# Cargo's runner for the firmware: boots ELF in QEMU's model of the Arm MPS2+ AN386 board
# (Cortex-M4F) with semihosting on, and decodes the defmt frames it writes to semihosting's
# standard output with `defmt-print` (`cargo install defmt-print`). QEMU's exit status is the
# firmware's (semihosting exit). Set ICOUNT=1 for deterministic instruction counting
# (`-icount shift=0`: one instruction per nanosecond of virtual time).
set -euo pipefail
elf=$1
icount=()
[ "${ICOUNT:-0}" = 1 ] && icount=(-icount shift=0)
qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic \
    -semihosting-config enable=on,target=native "${icount[@]}" \
    -kernel "$elf" | defmt-print -e "$elf" --log-format "{s}"

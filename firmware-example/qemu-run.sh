#!/usr/bin/env bash
# Cargo's runner for the firmware: boots ELF in QEMU on the Arm MPS2 board model for its core —
# `mps2-an386` (Cortex-M4F) for thumbv7em builds, `mps2-an505` (Cortex-M33) for thumbv8m.main,
# `mps2-an385` (Cortex-M3) for thumbv7m and for thumbv6m (Armv6-M code runs unchanged on the
# Armv7-M core; counts are of the same instructions an M0+ runs), and QEMU's RISC-V `virt` board
# (`qemu-system-riscv32`, Debian `qemu-system-misc`) for riscv32imc — with semihosting on, and
# decodes the defmt frames it writes to semihosting's standard output with `defmt-print`
# (`cargo install defmt-print`). The target is read from the ELF's path (cargo's
# `target/TRIPLE/…`). QEMU's exit status is the firmware's (semihosting exit). Set ICOUNT=1 for
# deterministic instruction counting (`-icount shift=0`: one instruction per nanosecond of
# virtual time).
set -euo pipefail
elf=$1
qemu=qemu-system-arm
case $elf in
    *riscv32imc-unknown-none-elf*) qemu=qemu-system-riscv32 board=(-machine virt -bios none) ;;
    *thumbv8m.main-none-eabihf*) board=(-machine mps2-an505 -cpu cortex-m33) ;;
    *thumbv7m-none-eabi* | *thumbv6m-none-eabi*) board=(-machine mps2-an385 -cpu cortex-m3) ;;
    *) board=(-machine mps2-an386 -cpu cortex-m4) ;;
esac
# BOARD=an500: the Armv7E-M build on the AN500's Cortex-M7 instead (the same ELF runs there).
[ "${BOARD:-}" = an500 ] && board=(-machine mps2-an500 -cpu cortex-m7)
# LOAD=FILE@ADDR: QEMU's loader puts FILE's bytes at ADDR before the firmware starts (the `paper`
# build reads its model from the AN500's external RAM at 0x60000000).
loader=()
[ -n "${LOAD:-}" ] && loader=(-device "loader,file=${LOAD%@*},addr=${LOAD##*@}")
icount=()
[ "${ICOUNT:-0}" = 1 ] && icount=(-icount shift=0)
"$qemu" "${board[@]}" -nographic \
    -semihosting-config enable=on,target=native "${icount[@]}" "${loader[@]}" \
    -kernel "$elf" | defmt-print -e "$elf" --log-format "{s}"

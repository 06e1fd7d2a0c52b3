#!/usr/bin/env bash
# The C API from C, checked: builds libspeechface_ffi.a for the host and for the Cortex-M4F, then
#  - compiles the host example (c/animate_wav.c, gcc, C99, warnings as errors), animates the
#    bundled clip with the two audio models and compares every frame's landmarks with
#    `speechface animate`'s, bit for bit (test/compare_csv.py), and checks that a bad file is
#    refused with a message that names it;
#  - compiles the C firmware (c/firmware/, arm-none-eabi-gcc, no C library), runs it in QEMU
#    (mps2-an386) and compares its log, line for line, with the Rust firmware's lines the host
#    runtime computes (the kernel and MFSC self-checks are the Rust firmware's own), then checks
#    its stack against its budget. The link itself fails past 512 KiB of flash (c/firmware/link.ld).
# The header's freshness is a cargo test (tests/header.rs).
# Needs gcc, arm-none-eabi-gcc (Debian gcc-arm-none-eabi), qemu-system-arm, python3 and the
# thumbv7em-none-eabihf target (.ci/check installs them).
# Usage: ffi/check.sh [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
cd "$root"
target_dir="${CARGO_TARGET_DIR:-$root/target}"
status=0

echo "host: libspeechface_ffi.a and the C example"
cargo rustc --quiet --locked -p speechface-ffi --release --crate-type staticlib
gcc -std=c99 -Wall -Wextra -Werror -pedantic -O2 -Iffi/include ffi/c/animate_wav.c \
    "$target_dir/release/libspeechface_ffi.a" -lm -lpthread -ldl -o "$out/animate_wav"
clip=host-tools/assets/arctic_a0009.wav
for model in tiny-audio tiny-audio-live; do
    for front in f32 fixed; do
        cargo run --quiet --locked -p speechface-host --bin speechface -- animate "models/$model.sfm" \
            "$clip" --no-video --front-end "$front" --out "$out/$model-$front" > /dev/null
        flag=(); [ "$front" = fixed ] && flag=(--fixed)
        "$out/animate_wav" "${flag[@]}" "models/$model.sfm" "$clip" "$out/$model-$front.csv" 2> "$out/$model.err"
        python3 ffi/test/compare_csv.py "$out/$model-$front.csv" "$out/$model-$front/landmarks.json" || status=1
    done
done
# Refusals: a WAV where the model should be, a model that reads phones.
if "$out/animate_wav" "$clip" "$clip" "$out/bad.csv" 2> "$out/bad.err"; then
    echo "FAIL animate_wav accepted a WAV file as a model"; status=1
elif grep -q "^$clip: not a speechface model" "$out/bad.err"; then
    echo "ok   a WAV given as the model is refused: $(cat "$out/bad.err")"
else
    echo "FAIL unexpected message: $(cat "$out/bad.err")"; status=1
fi
if "$out/animate_wav" models/tiny-multimodal.sfm "$clip" "$out/bad.csv" 2> "$out/bad.err"; then
    echo "FAIL animate_wav ran a multimodal model without phones"; status=1
else
    echo "ok   a multimodal model is refused: $(cut -c1-100 "$out/bad.err")…"
fi

echo "firmware: libspeechface_ffi.a for thumbv7em-none-eabihf and the C firmware"
cargo rustc --quiet --locked -p speechface-ffi --release --target thumbv7em-none-eabihf \
    --no-default-features --features fft-512,f32-front-end,dsp,signatures --crate-type staticlib
elf="$out/speechface-c-firmware.elf"
arm-none-eabi-gcc -std=c99 -Wall -Wextra -Werror -O2 -mcpu=cortex-m4 -mthumb -mfloat-abi=hard \
    -mfpu=fpv4-sp-d16 -ffunction-sections -fdata-sections -ffreestanding -nostdlib \
    -Iffi/include -Wa,-I,. -Wa,--noexecstack -T ffi/c/firmware/link.ld -Wl,--gc-sections \
    ffi/c/firmware/startup.c ffi/c/firmware/main.c \
    "$target_dir/thumbv7em-none-eabihf/release/libspeechface_ffi.a" -lgcc -o "$elf"
cargo run --quiet --locked -p speechface-tests --example firmware_expected -- "$out/host.txt"
timeout 600 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic \
    -semihosting-config enable=on,target=native -kernel "$elf" > "$out/c-firmware-full.txt" \
    || { echo "FAIL the C firmware exited with status $?"; tail -3 "$out/c-firmware-full.txt"; exit 1; }
grep -v '^measure: ' "$out/c-firmware-full.txt" > "$out/c-firmware.txt" || true
grep -v -e '^kernels: ' -e '^mfsc grid ' -e '^mfsc fixed grid ' "$out/host.txt" > "$out/host-animator.txt"
if diff -u "$out/host-animator.txt" "$out/c-firmware.txt" > "$out/diff-c-firmware.txt"; then
    echo "ok   C firmware log = the host runtime's ($(wc -l < "$out/c-firmware.txt") lines)"
else
    echo "FAIL the C firmware's log differs from the host's:"; head -20 "$out/diff-c-firmware.txt"; status=1
fi
# Budget: the stack (the animator itself lives in a static array, sized by its requirements).
stack=$(sed -n 's/^measure: stack high-water \([0-9]*\) B.*/\1/p' "$out/c-firmware-full.txt")
stack_limit=8192
if [ -n "$stack" ] && [ "$stack" -le "$stack_limit" ]; then
    echo "ok   C firmware stack high-water $stack B (budget $stack_limit B)"
else
    echo "FAIL C firmware stack high-water '${stack}' B (budget $stack_limit B)"; status=1
fi
size -A "$elf" | awk '$1 ~ /^\.(vectors|text|rodata|data|bss)$/ { printf "  %-9s %7d B\n", $1, $2 }'

# The library for the other cores: Cortex-M0+ (RP2040), M3 (STM32F1), M33 (RP2350, nRF54; its
# DSP instructions with target-cpu=cortex-m33), RISC-V RV32IMC (ESP32-C3).
for t in thumbv6m-none-eabi thumbv7m-none-eabi thumbv8m.main-none-eabihf riscv32imc-unknown-none-elf; do
    features=fft-512,fixed-front-end,signatures
    rustflags=""
    if [ "$t" = thumbv8m.main-none-eabihf ]; then
        features=fft-512,f32-front-end,dsp,signatures; rustflags="-C target-cpu=cortex-m33"
    fi
    RUSTFLAGS="$rustflags" cargo rustc --quiet --locked -p speechface-ffi --release --target "$t" \
        --no-default-features --features "$features" --crate-type staticlib
    echo "ok   libspeechface_ffi.a builds for $t ($features)"
done
exit $status

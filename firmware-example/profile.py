#!/usr/bin/env python3
"""Where a function's instructions go on the Cortex-M4F, by source line.

Runs the Armv7E-M firmware in QEMU (mps2-an386, -icount shift=0) with QEMU's execution trace
limited to one function's addresses (`-d exec,nochain -dfilter`), counts how often each
translation block ran, charges every instruction of the block to the source line
`arm-none-eabi-objdump -l` gives it (inlined code counts where it was written), and prints the
instructions per call of the function, the busiest lines first. Needs qemu-system-arm and
binutils-arm-none-eabi (`arm-none-eabi-nm`, `arm-none-eabi-objdump`); the ELF is the release
build (`debug = 2` keeps the line tables).

  firmware-example/profile.py ELF FUNCTION [LINES]

FUNCTION: a substring of the demangled name (e.g. `MfscFixed<_>::compute`); the first symbol that
matches (the shortest name) is profiled. A call is counted as an execution of the function's first block.
"""
import collections
import os
import re
import subprocess
import sys
import tempfile

BRANCHES = {"b", "bl", "blx", "bx", "cbz", "cbnz", "tbb", "tbh"}
CONDITIONS = "eq ne cs cc hs lo mi pl vs vc hi ls ge lt gt le".split()


def ends_block(op, args):
    o = op.split(".")[0]
    if o in BRANCHES or any(o == "b" + c for c in CONDITIONS):
        return True
    if o in ("pop", "ldm", "ldmia") and "pc" in args:
        return True
    return o in ("mov", "ldr", "add") and args.split(",")[0].strip() == "pc"


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    elf, name = sys.argv[1], sys.argv[2]
    top = int(sys.argv[3]) if len(sys.argv) > 3 else 25
    symbols = subprocess.run(["arm-none-eabi-nm", "-S", "-C", elf], capture_output=True,
                             text=True, check=True).stdout.splitlines()
    match = [s.split(None, 3) for s in symbols if name in s and len(s.split(None, 3)) == 4]
    match = sorted((m for m in match if m[2] in "tT"), key=lambda m: len(m[3]))
    if not match:
        sys.exit(f"{elf}: no function whose name contains {name!r}")
    start, size = int(match[0][0], 16), int(match[0][1], 16)
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", "-l", "--no-show-raw-insn", "-C",
                          f"--start-address={start}", f"--stop-address={start + size}", elf],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    code, line_of, where = [], {}, None
    for text in dis:
        m = re.match(r"^(/\S+):(\d+)", text)
        if m:
            where = f"{os.path.basename(m.group(1))}:{m.group(2)}"
            continue
        m = re.match(r"\s+([0-9a-f]+):\s+(\S+)\s*(.*)", text)
        if m:
            address = int(m.group(1), 16)
            code.append((address, m.group(2), m.group(3)))
            line_of[address] = where
    index = {a: i for i, (a, _, _) in enumerate(code)}
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "trace.log")
        subprocess.run(["qemu-system-arm", "-machine", "mps2-an386", "-cpu", "cortex-m4",
                        "-nographic", "-semihosting-config", "enable=on,target=native",
                        "-icount", "shift=0", "-kernel", elf, "-d", "exec,nochain",
                        "-dfilter", f"{start:#x}..{start + size:#x}", "-D", log],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600)
        blocks = collections.Counter()
        with open(log) as f:
            for text in f:
                m = re.search(r"\[[0-9a-f]+/([0-9a-f]+)/", text)
                if m:
                    blocks[int(m.group(1), 16)] += 1
    lines = collections.Counter()
    for pc, runs in blocks.items():
        i = index.get(pc)
        while i is not None and i < len(code):
            lines[line_of.get(code[i][0])] += runs
            if ends_block(code[i][1], code[i][2]):
                break
            i += 1
    calls = max(blocks.get(start, 0), 1)
    print(f"{match[0][3]}: {calls} calls, {sum(lines.values()) / calls:.0f} instructions per call")
    for where, n in lines.most_common(top):
        print(f"  {n / calls:9.0f}  {where}")


if __name__ == "__main__":
    main()

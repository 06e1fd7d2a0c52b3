#!/usr/bin/env python3
"""The C program's CSV against `speechface animate`'s landmarks.json, bit for bit.

    compare_csv.py C.csv landmarks.json

Every row's frame index and 72 landmark coordinates must be the same `f32`s as the host's frames
(the C program prints 9 significant digits, which name every `f32` exactly). Exit 0 when they
are; 1 with the first difference otherwise. Standard library only."""
import json
import struct
import sys


def f32(x):
    return struct.unpack("<f", struct.pack("<f", float(x)))[0]


def main():
    csv_path, json_path = sys.argv[1:3]
    with open(csv_path) as f:
        rows = [line.rstrip("\n").split(",") for line in f][1:]
    with open(json_path) as f:
        host = json.load(f)["frames"]
    if len(rows) != len(host):
        sys.exit(f"FAIL {csv_path}: {len(rows)} frames, the host made {len(host)}")
    for row, want in zip(rows, host):
        if int(row[0]) != int(want["frame"]):
            sys.exit(f"FAIL {csv_path}: frame {row[0]} where the host has {want['frame']}")
        got = [f32(v) for v in row[2:]]
        lm = [v for p in want["landmarks"] for v in p]
        if len(got) != len(lm) or any(a != f32(b) for a, b in zip(got, lm)):
            sys.exit(f"FAIL {csv_path}: frame {row[0]}'s landmarks differ from the host's")
    print(f"ok   C program = speechface animate: {len(rows)} frames, landmarks bit for bit ({csv_path})")


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# A real-speech development set, apart from the bundled evaluation clips: Allison Smith's
# Asterisk prompts (Debian `asterisk-core-sounds-en-wav`, CC-BY-SA-3.0; transcripts from
# `asterisk-core-sounds-en`'s core-sounds-en.txt), 8 kHz telephone speech resampled to 16 kHz,
# aligned with pocketsphinx. Prompts of five words or more that hold a p, b or m, without digits
# or bracketed tones; the five prompts in tests/data/realspeech are left out. 144 are drawn
# (seed 1); pocketsphinx aligns 131 of them (365 p/b/m, 167 pauses).
#
#     host-tools/scripts/allison_dev_set.sh OUT
#     speechface eval-speech MODEL.sfm --clips OUT --out REPORT
#
# One speaker on a telephone line: it tells recipes apart on real speech without choosing them
# on the evaluation clips, not how a model does on other voices. Needs apt-get (download only,
# no root), sox and pocketsphinx (`python3 -m pip install pocketsphinx==5.1.1`).
set -euo pipefail
out=${1:?usage: allison_dev_set.sh OUT}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && apt-get download asterisk-core-sounds-en-wav asterisk-core-sounds-en >/dev/null)
for deb in "$tmp"/*.deb; do dpkg-deb -x "$deb" "$tmp/root"; done
mkdir -p "$out"
python3 - "$tmp/root" "$out" <<'EOF'
import gzip, os, random, re, subprocess, sys
root, out = sys.argv[1:3]
text = gzip.open(os.path.join(root, "usr/share/doc/asterisk-core-sounds-en/core-sounds-en.txt.gz"),
                 "rt").read().splitlines()
sounds = os.path.join(root, "usr/share/asterisk/sounds/en_US_f_Allison")
evaluation = {"confbridge-pin-bad", "followme/status", "tt-allbusy", "vm-newuser", "vm-nobox"}
chosen = []
for line in text:
    m = re.match(r"^([\w/-]+):\s*(.*)$", line)
    if not m:
        continue
    name, said = m.groups()
    if "[" in said or re.search(r"\d", said) or name in evaluation:
        continue
    if len(re.sub(r"[^a-zA-Z' ]", " ", said).split()) < 5 or not re.search(r"[pbm]", said.lower()):
        continue
    if os.path.exists(os.path.join(sounds, name + ".wav")):
        chosen.append((name, said))
random.Random(1).shuffle(chosen)
for name, said in chosen[:144]:
    n = "allison_" + name.replace("/", "_")
    subprocess.run(["sox", "-R", os.path.join(sounds, name + ".wav"), "-r", "16000", "-c", "1",
                    "-b", "16", os.path.join(out, n + ".wav")], check=True)
    with open(os.path.join(out, n + ".txt"), "w") as f:
        f.write(said + "\n")
EOF
python3 "$here/align_phones.py" "$out"

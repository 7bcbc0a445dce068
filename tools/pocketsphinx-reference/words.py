"""pocketsphinx 5's own word recognition of recordings, and its word error rate.

Decodes each file with pocketsphinx's defaults (en-us acoustic model, en-us.lm.bin,
cmudict-en-us.dict; the whole file as one utterance) and prints one JSON line per file:
the decoding time alone (`seconds`, decoder start-up and audio loading excluded), the audio
duration and the words heard. With --first-pass only the tree search runs (fwdflat and
bestpath off), the pass oris's word search copies. With --wer, the word error rate of each
file against its reference words (FILE.TextGrid's `words` tier beside it, else FILE.txt),
markup such as <vocnoise> left out, then pooled, as docs/alignment.md reports it.

    /work/venv-ps/bin/python tools/pocketsphinx-reference/words.py --wer \
        tests/data/alignment/*.wav data/speech/librivox-08*.wav
"""
import argparse
import json
import os
import re
import subprocess
import time

from pocketsphinx import Decoder

MODEL = "/usr/share/pocketsphinx/model/en-us"


def textgrid_words(path):
    out, in_words = [], False
    for line in open(path):
        l = line.strip()
        if l.startswith("name = "):
            in_words = l[7:].strip('"') == "words"
        elif l.startswith("text = ") and in_words:
            out += normalise(l[7:].strip('"'))
    return out


def normalise(text):
    return [w.lower() for w in text.split()
            if w and not w.startswith("<") and not w.startswith("[") and w.lower() != "sp"]


def edits(ref, hyp):
    row = list(range(len(hyp) + 1))
    for i, a in enumerate(ref):
        nxt = [i + 1] * (len(hyp) + 1)
        for j, b in enumerate(hyp):
            nxt[j + 1] = min(row[j] + (a != b), row[j + 1] + 1, nxt[j] + 1)
        row = nxt
    return row[-1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("audio", nargs="+")
    ap.add_argument("--first-pass", action="store_true")
    ap.add_argument("--wer", action="store_true")
    ap.add_argument("--model", default=MODEL)
    a = ap.parse_args()
    extra = {"fwdflat": False, "bestpath": False} if a.first_pass else {}
    dec = Decoder(hmm=a.model + "/en-us", lm=a.model + "/en-us.lm.bin",
                  dict=a.model + "/cmudict-en-us.dict", loglevel="FATAL", **extra)
    errors = words = 0
    for path in a.audio:
        raw = subprocess.run(["ffmpeg", "-v", "quiet", "-i", path, "-ac", "1", "-ar", "16000",
                              "-f", "s16le", "-"], capture_output=True, check=True).stdout
        t = time.time()
        dec.start_utt()
        dec.process_raw(raw, full_utt=True)
        dec.end_utt()
        seconds = time.time() - t
        hyp = dec.hyp().hypstr if dec.hyp() else ""
        line = {"file": path, "seconds": seconds, "duration": len(raw) / 32000, "hyp": hyp}
        if a.wer:
            stem = os.path.splitext(path)[0]
            ref = (textgrid_words(stem + ".TextGrid") if os.path.exists(stem + ".TextGrid")
                   else normalise(open(stem + ".txt").read()))
            e = edits(ref, [re.sub(r"\(\d+\)$", "", w) for w in hyp.split()])
            line.update(errors=e, words=len(ref))
            errors, words = errors + e, words + len(ref)
        print(json.dumps(line), flush=True)
    if a.wer and words:
        print(json.dumps({"pooled_wer": errors / words, "errors": errors, "words": words}))


if __name__ == "__main__":
    main()

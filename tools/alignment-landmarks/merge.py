#!/usr/bin/python3
"""Closures into stops, the prototype of oris_align::closure: a silence of at most L seconds
between a speech phone and P or B (or the comma-separated phones given) is given to the stop.

    merge.py HYPDIR OUTDIR L [P,B]
"""
import sys, os; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); from lm import *
from refine_io import write_tg
hypdir, outdir, L = sys.argv[1], sys.argv[2], float(sys.argv[3]); os.makedirs(outdir, exist_ok=True)
kinds = sys.argv[4].split(',') if len(sys.argv) > 4 else ['P','B']
for n in NAMES:
    x, sr = read_wav(f'{D}/{n}.wav'); dur = len(x)/sr
    h = [list(p) for p in phones(f'{hypdir}/{n}.TextGrid')]
    out = []
    i = 0
    while i < len(h):
        if i+1 < len(h) and i > 0 and base(h[i][2]) is None and base(h[i+1][2]) in kinds and base(h[i-1][2]) is not None and h[i][1]-h[i][0] <= L + 1e-9:
            print(n, 'merge', h[i], h[i+1][2], file=sys.stderr)
            h[i+1][0] = h[i][0]; i += 1; continue
        out.append(h[i]); i += 1
    write_tg(f'{outdir}/{n}.TextGrid', out, dur)

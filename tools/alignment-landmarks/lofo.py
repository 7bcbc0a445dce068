#!/usr/bin/python3
"""Leave-one-file-out choice of the longest closure: merge.py's rule at several lengths on
BASEDIR's TextGrids (an oris without the rule), each file measured by `oris agreement`,
then for each file the length the other seven choose (by p/b/m onsets within 40 ms, ties to
the shorter) and what the held-out file gets with it.

    lofo.py BASEDIR WORKDIR [ORIS]
"""
import os, re, subprocess, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lm import NAMES, D
base, work = sys.argv[1], sys.argv[2]
oris = sys.argv[3] if len(sys.argv) > 3 else 'oris'
here = os.path.dirname(os.path.abspath(__file__))
Ls = ['0', '0.05', '0.1', '0.15', '0.2', '0.3']
res = {}
for L in Ls:
    out = os.path.join(work, 'm_' + L)
    subprocess.run([sys.executable, os.path.join(here, 'merge.py'), base, out, L], check=True, capture_output=True)
    for n in NAMES:
        o = subprocess.run([oris, 'agreement', f'{D}/{n}.TextGrid', f'{out}/{n}.TextGrid'], capture_output=True, text=True).stdout
        w = float(re.search(r'within 20 ms ([\d.]+)%', o).group(1))
        b = re.search(r'onsets (\d+) within 40 ms ([\d.]+)%', o)
        res[L, n] = (round(float(b.group(2)) * int(b.group(1)) / 100), int(b.group(1)), w)
for L in Ls:
    print(f'{L:>5} s:', ' '.join(f'{res[L, n][0]}/{res[L, n][1]}' for n in NAMES), 'total', sum(res[L, n][0] for n in NAMES))
for h in NAMES:
    best = max(Ls, key=lambda L: (sum(res[L, n][0] for n in NAMES if n != h), -float(L)))
    print(f'held out {h}: chosen {best} s; p/b/m {res[best, h][0]}/{res[best, h][1]} (without the rule {res["0", h][0]}), within 20 ms {res[best, h][2]}% ({res["0", h][2]}%)')

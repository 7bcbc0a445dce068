#!/usr/bin/python3
"""Landmark refinement, the prototype: moves boundaries of HYPDIR's TextGrids to the strongest
abrupt rise or fall of band energy near them and writes OUTDIR (phones tier only).

    refine.py HYPDIR OUTDIR [W=0.04] [thr=9] [win=0.01] [d=2] [band=3] [kinds=bil|stops|sil|rel] [pick=strong|near] [grid=0|1]

band energy in dB every hop (2.5 ms) over a Hann window of win seconds; bands 0: 0-400 Hz,
1: 1-3 kHz, 2: 3-6.8 kHz, 3: 1-6.8 kHz; rate of rise E(t + d hops) - E(t - d hops); a
landmark is a local extremum of it beyond thr dB of the boundary's polarity, within W of the
boundary and mind of its neighbours. Measured: no better than the Viterbi boundaries
(docs/alignment.md).
"""
import sys, os; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); from lm import *
from tgtools import read_textgrid
from refine_io import write_tg
P = dict(W=0.040, thr=9.0, d=2, band=3, win=0.010, hop=0.0025, mind=0.020, pick='strong', kinds='bil', grid=0)
for kv in sys.argv[3:]:
    k, v = kv.split('='); P[k] = type(P[k])(v) if not isinstance(P[k], str) else v
hypdir, outdir = sys.argv[1], sys.argv[2]; os.makedirs(outdir, exist_ok=True)
STOPS = set('P B T D K G'.split()); FRIC = set('F V TH DH S Z SH ZH HH CH JH'.split())
moved = 0
for n in NAMES:
    x, sr = read_wav(f'{D}/{n}.wav'); dur = len(x)/sr
    E = bands(x, sr, hop=P['hop'], win=P['win'])[P['band']]
    d = P['d']; ror = np.full(len(E), 0.0); ror[d:-d] = E[2*d:] - E[:-2*d]
    h = [list(p) for p in phones(f'{hypdir}/{n}.TextGrid')]
    for i in range(1, len(h)):
        b = base(h[i][2])
        if b is None and P['kinds'] != 'sil': continue
        pb = base(h[i-1][2])
        sign = -1
        if P['kinds'] == 'bil' and b not in ('P','B','M'): continue
        if P['kinds'] == 'stops' and b not in ('P','B','M') and b not in STOPS: continue
        if P['kinds'] == 'sil':
            if pb is None and b is not None: sign = 1
            elif b is None and pb is not None: sign = -1
            else: continue
        if P['kinds'] == 'rel':
            if pb in STOPS and b is not None and b not in STOPS: sign = 1
            else: continue
        t = h[i][0]
        lo = max(t - P['W'], h[i-1][0] + P['mind']); hi = min(t + P['W'], h[i][1] - P['mind'])
        k0, k1 = int(np.ceil(lo / P['hop'])), int(np.floor(hi / P['hop']))
        cands = [k for k in range(max(k0,1), min(k1+1, len(E)-1)) if sign*ror[k] >= P['thr'] and sign*ror[k] >= sign*ror[k-1] and sign*ror[k] >= sign*ror[k+1]]
        if not cands: continue
        if P['pick'] == 'strong': k = max(cands, key=lambda k: sign*ror[k])
        else: k = min(cands, key=lambda k: abs(k*P['hop'] - t))
        nt = k * P['hop']
        if P['grid']: nt = round(nt / 0.01) * 0.01
        if abs(nt - t) > 1e-9: moved += 1
        h[i][0] = nt; h[i-1][1] = nt
    write_tg(f'{outdir}/{n}.TextGrid', h, dur)
print('moved', moved, file=sys.stderr)

#!/usr/bin/python3
"""Every boundary more than 30 ms off in the pooled reference set, each with its cause group
(docs/alignment.md, "Error analysis, 2026-12-16").

    errors.py HYPDIR [list|table|pooled]

HYPDIR holds oris's TextGrids of the eight reference recordings, named as
tests/data/alignment's. `list` prints every boundary more than 30 ms off with its group,
`table` the grouped counts, `pooled` the four pooled numbers (as `oris agreement`).
Needs numpy (Debian python3-numpy).
"""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'alignment-landmarks'))
from lm import D, NAMES, phones, base as sampa_base, read_textgrid, tier, MAP, match
import numpy as np

# lm.py's label map reads SAMPA (promo-mary1's "D" is DH); for the ARPAbet references "D" is D
def base_of(name):
    if name == 'promo-mary1':
        return sampa_base
    arpabet = {k: v for k, v in MAP.items() if k != 'D'}
    def base(l):
        l = l.strip()
        l = arpabet.get(l, l)
        b = ''.join(c for c in l if c.isascii() and c.isalpha()).upper()
        return None if b in ('', 'SIL', 'SP', 'PAU', 'SPN', 'NSN') else b
    return base

FILLERS = {'uh', 'um', 'er', 'hmm', 'erm', 'mm', 'ah'}
NOISE = {'<vocnoise>', '<noise>', '[noise]', '<cough>', 'spn', '<unk>'}
STOPS = set('P B T D K G'.split()); NASALS = set('M N NG'.split())
FRIC = set('F V TH DH S Z SH ZH HH CH JH'.split()); APPROX = set('L R W Y'.split())
def cls(p):
    return ('stop' if p in STOPS else 'nasal' if p in NASALS else 'fricative' if p in FRIC
            else 'approximant' if p in APPROX else 'vowel')

def words(path):
    try:
        return [(a, b, l.strip().lower()) for a, b, l in tier(read_textgrid(path), prefer=('words', 'word'))]
    except Exception:
        return []

def word_at(ws, t):
    for a, b, l in ws:
        if a - 1e-6 <= t < b - 1e-6: return l
    return ''

def boundaries(hyp):
    """(name, ref phone, side, ref time, error s, neighbour in the reference, word, near filler, near noise)"""
    out = []
    for n in NAMES:
        ref = phones(f'{D}/{n}.TextGrid'); ws = words(f'{D}/{n}.TextGrid')
        base = base_of(n)
        pairs = match(ref, phones(f'{hyp}/{n}.TextGrid'), base)
        idx = {id(x): i for i, x in enumerate(ref)}
        for (ri, rb), (hi, hb) in pairs:
            i = idx[id(ri)]
            for side, rt, ht in (('start', ri[0], hi[0]), ('end', ri[1], hi[1])):
                j = i - 1 if side == 'start' else i + 1
                nb = base(ref[j][2]) if 0 <= j < len(ref) else None
                w = word_at(ws, (ri[0] + ri[1]) / 2)
                # fillers or noise within 0.3 s of the boundary
                near = [l for a, b, l in ws if b > rt - 0.3 and a < rt + 0.3]
                out.append((n, rb, side, rt, ht - rt, nb, w, any(l in FILLERS for l in near),
                            any(l in NOISE for l in near)))
    return out

def stretches(bs):
    """The boundaries (by file and reference time) in a run of at least STRETCH distinct
    reference times in a row, each more than 30 ms off the same way: a word or more
    displaced, not one boundary."""
    out = set()
    for n in NAMES:
        times = sorted({(b[3], b[4] > 0, abs(b[4]) > 0.030 + 1e-9) for b in bs if b[0] == n})
        run = []
        for t in times + [(None, None, False)]:
            if t[2] and (not run or run[-1][1] == t[1]):
                run.append(t)
                continue
            if len(run) >= STRETCH: out.update((n, r[0]) for r in run)
            run = [t] if t[2] else []
    return out
STRETCH = 4
APPROX_VOWEL = {('approximant', 'vowel'), ('vowel', 'approximant'), ('approximant', 'approximant')}

def group(b, stretch):
    n, p, side, rt, e, nb, w, fill, noise = b
    if n in ('praatio-bobby', 'promo-mary1') and p == 'B' and side == 'start' and rt < 0.8:
        return 'reference convention (B starts at its release)'
    if w in FILLERS: return 'inside a filled pause (uh, um)'
    if fill: return 'within 0.3 s of a filled pause'
    if noise: return 'within 0.3 s of a cough or noise'
    if (n, rt) in stretch: return 'a stretch of 4 or more boundaries displaced together'
    if nb is None: return 'next to silence'
    if (cls(p), cls(nb)) in APPROX_VOWEL: return 'vowel and approximant (R, L, W, Y)'
    return 'other, inside speech'

if __name__ == '__main__':
    hyp = sys.argv[1]; cmd = sys.argv[2] if len(sys.argv) > 2 else 'table'
    bs = boundaries(hyp)
    if cmd == 'pooled':
        e = np.sort(np.abs([b[4] for b in bs]))
        q = lambda x: e[int(round((len(e) - 1) * x))] * 1000
        bil = [abs(b[4]) for b in bs if b[2] == 'start' and b[1] in ('P', 'B', 'M')]
        print(f'{len(e)} boundaries: median {q(.5):.1f} p90 {q(.9):.1f} within 20 {np.mean(e <= .020 + 1e-9)*100:.1f}% '
              f'>30 ms {int(np.sum(e > .030 + 1e-9))} p/b/m {sum(x <= .040 + 1e-9 for x in bil)}/{len(bil)}')
        sys.exit()
    bad = [b for b in bs if abs(b[4]) > 0.030 + 1e-9]
    st = stretches(bs)
    if cmd == 'list':
        for b in bad:
            n, p, side, rt, e, nb, w, fill, noise = b
            print(f'{n:20s} {rt:7.3f} {p:3s} {side:5s} {e*1000:+6.0f} ms  word {w:12s} next {nb or "_":3s} | {group(b, st)}')
    else:
        from collections import defaultdict
        g = defaultdict(list)
        for b in bad: g[group(b, st)].append(b)
        tot = len(bs)
        print(f'{len(bad)} of {tot} boundaries more than 30 ms off')
        for k, v in sorted(g.items(), key=lambda kv: -len(kv[1])):
            files = defaultdict(int)
            for b in v: files[b[0].replace('mfa-', '')] += 1
            med = sorted(abs(b[4]) for b in v)[len(v) // 2] * 1000
            early = sum(b[4] < 0 for b in v)
            print(f'| {k} | {len(v)} | {med:.0f} ms | {early} early / {len(v)-early} late | ' +
                  ', '.join(f'{f} {c}' for f, c in sorted(files.items(), key=lambda x: -x[1])) + ' |')

#!/usr/bin/python3
"""Every boundary that differs between two hypothesis folders, with its error against the
reference in each, and how many got better or worse.

    diff.py HYPDIR_A HYPDIR_B [bil]   # bil: p/b/m onsets only
"""
import sys, os; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); from lm import *
a, b = sys.argv[1], sys.argv[2]; only_bil = len(sys.argv) > 3
tot = [0,0,0]
for n in NAMES:
    r = phones(f'{D}/{n}.TextGrid')
    pa = {id(0):0}
    ma = match(r, phones(f'{a}/{n}.TextGrid')); mb = match(r, phones(f'{b}/{n}.TextGrid'))
    A = {(ri[0],ri[1]): hi for (ri,_),(hi,_) in ma}; B = {(ri[0],ri[1]): hi for (ri,_),(hi,_) in mb}
    for (ri, rb), _ in ma:
        key = (ri[0], ri[1])
        if key not in B: continue
        ha, hb = A[key], B[key]
        for w, rt, ta, tb in (('start', ri[0], ha[0], hb[0]), ('end', ri[1], ha[1], hb[1])):
            if abs(ta - tb) > 1e-6:
                bil = w == 'start' and rb in ('P','B','M')
                if only_bil and not bil: continue
                ea, eb = abs(ta-rt)*1000, abs(tb-rt)*1000
                tot[0] += 1; tot[1] += eb < ea - 0.5; tot[2] += eb > ea + 0.5
                print(f'{n:20s} {rb:3s} {w:5s} ref {rt:.3f} {ta:.4f}->{tb:.4f} err {ea:5.1f} -> {eb:5.1f} {"BIL" if bil else ""}')
print('changed', tot[0], 'better', tot[1], 'worse', tot[2])

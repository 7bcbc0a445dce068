#!/usr/bin/python3
"""A stretch of one recording: the reference's and the hypothesis's phones and four band
energies (dB, every 5 ms).

    ctx.py NAME T0 T1 HYPDIR
"""
import sys, os; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); from lm import *
n, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
for lab, p in (('ref', f'{D}/{n}.TextGrid'), ('hyp', f'{sys.argv[4]}/{n}.TextGrid')):
    print(lab, ' '.join(f'{l or "_"}[{a:.3f}-{b:.3f}]' for a,b,l in phones(p) if b > t0 and a < t1))
x, sr = read_wav(f'{D}/{n}.wav'); E = bands(x, sr)
k0, k1 = int(t0/0.0025), int(t1/0.0025)
for i, nm in enumerate(['lo','mid','hi','1k+']):
    print(f'{nm:4s}', ' '.join('%3d'%v for v in E[i][k0:k1:2]))
print('t   ', ' '.join('%3d'%(round(k*2.5)%1000//10) for k in range(k0,k1,2)))

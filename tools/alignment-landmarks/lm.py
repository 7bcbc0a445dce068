#!/usr/bin/python3
"""Shared helpers of the landmark study (docs/alignment.md, "Landmarks and closures").

    lm.py misses HYPDIR   # every p/b/m onset > 40 ms off and boundary > 30 ms off, with the
                          # 1 kHz+ and below-400 Hz band energies (dB, every 5 ms, +-60 ms)

HYPDIR holds oris's TextGrids of the eight reference recordings, named as
tests/data/alignment's. Needs numpy (Debian python3-numpy).
"""
import sys, wave, numpy as np, re
import os
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', 'pocketsphinx-reference'))
from tgtools import read_textgrid, tier
D = os.path.join(HERE, '..', '..', 'tests', 'data', 'alignment')
NAMES = "mfa-acoustic_corpus mfa-cold_corpus mfa-cold_corpus3 mfa-michael praatio-bobby praatio-mary promo-mary1 phonlab-im_twelve".split()
MAP = {'ɑ':'AA','tʲ':'T','ɹ':'R','i':'IY','ɒ':'AA','ɫ':'L','ə':'AH','aj':'AY','ɚ':'ER','r':'R','o':'OW','θ':'TH','œ':'ER',
       'E':'EH','i:':'IY','@U':'OW','D':'DH','@':'AH','{':'AE','en':'N'}
SIL = {'', 'SIL','SP','PAU','SPN','NSN'}
def base(l):
    l = l.strip()
    if l in MAP: l = MAP[l]
    b = ''.join(c for c in l if c.isascii() and c.isalpha()).upper()
    return None if b in SIL else b

def phones(path):
    return [(a,b,l) for a,b,l in tier(read_textgrid(path), prefer=("phones","phone"))]

def match(r, h, label=None):
    """Reference and hypothesis phones paired by edit distance on their base labels
    (`label`, by default `base`)."""
    label = label or base
    r = [(x, label(x[2])) for x in r]; r = [x for x in r if x[1]]
    h = [(x, label(x[2])) for x in h]; h = [x for x in h if x[1]]
    n, m = len(r), len(h)
    d = np.zeros((n+1, m+1), int); d[:,0] = range(n+1); d[0,:] = range(m+1)
    for i in range(1,n+1):
        for j in range(1,m+1):
            d[i,j] = min(d[i-1,j-1] + (0 if r[i-1][1]==h[j-1][1] else 2), d[i-1,j]+1, d[i,j-1]+1)
    pairs=[]; i,j=n,m
    while i>0 and j>0:
        if r[i-1][1]==h[j-1][1] and d[i,j]==d[i-1,j-1]: pairs.append((r[i-1],h[j-1])); i-=1; j-=1
        elif d[i,j]==d[i-1,j]+1: i-=1
        elif d[i,j]==d[i,j-1]+1: j-=1
        else: i-=1; j-=1
    return pairs[::-1]

def read_wav(path):
    w = wave.open(path)
    x = np.frombuffer(w.readframes(w.getnframes()), np.int16).astype(float) / 32768
    if w.getnchannels() > 1: x = x.reshape(-1, w.getnchannels()).mean(1)
    return x, w.getframerate()

def bands(x, sr, hop=0.0025, win=0.010, edges=((0,400),(1000,3000),(3000,6800),(1000,6800))):
    """dB energy per band, frame k centred at k*hop"""
    n = int(round(win*sr)); h = hop*sr
    nfft = 1 << (n-1).bit_length()
    w = np.hanning(n)
    K = int(len(x)/h)
    xp = np.concatenate([np.zeros(n//2), x, np.zeros(n)])
    frames = np.stack([xp[int(round(k*h)):int(round(k*h))+n]*w for k in range(K)])
    S = np.abs(np.fft.rfft(frames, nfft))**2
    f = np.fft.rfftfreq(nfft, 1/sr)
    out = []
    for lo, hi in edges:
        sel = (f>=lo)&(f<hi)
        out.append(10*np.log10(S[:,sel].sum(1)+1e-10))
    return np.array(out)

def show(E, t, hop=0.0025, span=0.06):
    k0 = int((t-span)/hop); k1 = int((t+span)/hop)
    return ' '.join('%d'%E[k] for k in range(max(k0,0), min(k1, len(E)), 2))

if __name__ == '__main__':
    cmd, hyp = sys.argv[1], sys.argv[2]
    if cmd == 'misses':
        for n in NAMES:
            x, sr = read_wav(f'{D}/{n}.wav'); E = bands(x, sr)
            pairs = match(phones(f'{D}/{n}.TextGrid'), phones(f'{hyp}/{n}.TextGrid'))
            for (ri,rb),(hi,hb) in pairs:
                for which, rt, ht in (('start', ri[0], hi[0]), ('end', ri[1], hi[1])):
                    e = ht - rt
                    bil = which=='start' and rb in ('P','B','M')
                    if abs(e) > (0.040 if bil else 0.030) + 1e-9 or (bil and abs(e) > 0.0201):
                        print(f'{n} {rb:3s} {which:5s} ref {rt:7.3f} hyp {ht:7.3f} err {e*1000:+5.0f} {"BIL" if bil else ""}')
                        if bil: print('   hi:', show(E[3], rt), '\n   lo:', show(E[0], rt))

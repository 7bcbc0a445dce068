"""Writes a one-tier (phones) TextGrid."""
def write_tg(path, items, dur):
    with open(path,'w') as f:
        f.write('File type = "ooTextFile"\nObject class = "TextGrid"\n\nxmin = 0\nxmax = %r\ntiers? <exists>\nsize = 1\nitem []:\n' % dur)
        f.write('    item [1]:\n        class = "IntervalTier"\n        name = "phones"\n        xmin = 0\n        xmax = %r\n        intervals: size = %d\n' % (dur, len(items)))
        for i,(a,b,l) in enumerate(items):
            f.write('        intervals [%d]:\n            xmin = %r\n            xmax = %r\n            text = "%s"\n' % (i+1, a, b, l))

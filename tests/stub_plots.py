# A plotting script for the report tests that writes an empty file for every figure and format
# asked for (for checks of the result files and the page, not of the figures).
import os
import sys

a = sys.argv[1:]
out = a[a.index('--out') + 1]
os.makedirs(out, exist_ok=True)
for f in a[a.index('--figures') + 1].split(','):
    for x in a[a.index('--formats') + 1].split(','):
        open(os.path.join(out, f + '.' + x), 'w').close()

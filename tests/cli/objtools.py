"""OBJ vertices and faces as Python values, for the CLI tests (PYTHONPATH=tests/cli).

Doubles are exact for the round-trip decimals rgnf writes."""
import math


def verts(p):
    return [tuple(float(x) for x in l.split()[1:4]) for l in open(p) if l.startswith('v ')]


def faces(p):
    return [[int(x.split('/')[0]) for x in l.split()[1:4]] for l in open(p) if l.startswith('f ')]


def diag(v):
    lo = [min(p[j] for p in v) for j in range(3)]; hi = [max(p[j] for p in v) for j in range(3)]
    return math.dist(lo, hi)


def maxdev(a, b):
    assert len(a) == len(b), f"vertex count {len(a)} vs {len(b)}"
    return max(abs(p[j] - q[j]) for p, q in zip(a, b) for j in range(3))

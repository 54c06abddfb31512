#!/usr/bin/env python3
"""The 5-point Dirichlet Laplacian of an M x M grid as a Matrix Market file (symmetric, lower
triangle): `python3 docs/perf/grid_mtx.py 316 > grid316.mtx` is the 99 856-DOF grid of
docs/performance.md."""
import sys

m = int(sys.argv[1]) if len(sys.argv) > 1 else 316
n = m * m
rows = []
for i in range(m):
    for j in range(m):
        p = i * m + j
        rows.append((p, p, 4.0))
        if j > 0:
            rows.append((p, p - 1, -1.0))
        if i > 0:
            rows.append((p, p - m, -1.0))
rows.sort(key=lambda r: (r[1], r[0]))
out = sys.stdout
out.write("%%MatrixMarket matrix coordinate real symmetric\n")
out.write(f"{n} {n} {len(rows)}\n")
for r, c, v in rows:
    out.write(f"{r + 1} {c + 1} {v:g}\n")

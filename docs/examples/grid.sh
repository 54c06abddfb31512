#!/usr/bin/env bash
# Write an N x N grid (a membrane) as a Matrix Market file on standard output:
# unit masses, springs of stiffness K (default 1e4) to their four neighbours, edges pinned
# (a mass on the border has a spring to the fixed frame), so the stiffness matrix is
# K tridiag(-1, 2, -1) (x) I + I (x) K tridiag(-1, 2, -1), symmetric, lower triangle stored.
#   bash docs/examples/grid.sh 316 > grid316.mtx        # 99 856 degrees of freedom
#   bash docs/examples/grid.sh 20 2.5 > grid20.mtx      # 400, springs of 2.5
# Its modes are known in closed form: phi_pq(i, j) = sin(p i pi/(N+1)) sin(q j pi/(N+1)),
# omega_pq^2 = K (4 - 2 cos(p pi/(N+1)) - 2 cos(q pi/(N+1))), p, q = 1..N.
set -euo pipefail
n=${1:?usage: grid.sh N [K]   (N masses a side, K the spring stiffness)}
k=${2:-10000}
if ! [[ "$n" =~ ^[1-9][0-9]*$ ]] || ((n > 3000)); then
  echo "grid.sh: N = '$n': a whole number of masses a side, 1 to 3000" >&2
  exit 2
fi
awk -v n="$n" -v k="$k" 'BEGIN {
  if (!(k + 0 > 0)) { print "grid.sh: K = \"" k "\": a stiffness > 0" > "/dev/stderr"; exit 2 }
  entries = n * n + 2 * n * (n - 1)
  print "%%MatrixMarket matrix coordinate real symmetric"
  printf "%% a %d x %d grid: unit masses joined by springs of stiffness %s to their 4 neighbours, edges pinned\n", n, n, k
  printf "%d %d %d\n", n * n, n * n, entries
  # Row-major numbering (i, j) -> i n + j + 1; each column lists its diagonal, then the
  # neighbours below it (right, then down).
  for (i = 0; i < n; i++) for (j = 0; j < n; j++) {
    c = i * n + j + 1
    printf "%d %d %.17g\n", c, c, 4 * k
    if (j + 1 < n) printf "%d %d %.17g\n", c + 1, c, -k
    if (i + 1 < n) printf "%d %d %.17g\n", c + n, c, -k
  }
}'

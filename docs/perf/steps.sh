#!/usr/bin/env bash
# The step loops of docs/performance.md side by side with hand-written C loops doing the same
# arithmetic, alternating run by run, medians of REPEATS. Usage:
#   docs/perf/steps.sh TEQ [REPEATS]
# RK4 on the spring: 5e7 steps of `teq sweep` (whole process) against docs/perf/rk4.c (whole
# process). Symplectic Euler on the 99 856-DOF grid: `teq work`'s median wall time of a run
# of 200 steps against docs/perf/se_csr.c's loop (per step).
set -euo pipefail
teq=$(realpath "$1") reps=${2:-5}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cc="gcc -O3 -march=native -ffp-contract=off"
$cc "$here/rk4.c" -o "$tmp/rk4"
$cc "$here/se_csr.c" -o "$tmp/se_csr" -lm
python3 "$here/grid_mtx.py" 316 >"$tmp/grid.mtx"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
wall() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }

steps=50000000 dt=1e-6
for _ in $(seq "$reps"); do
    echo "c $(wall "$tmp/rk4" $steps $dt)"
    echo "teq $(wall "$teq" sweep -m rk4 -e spring --dt $dt --t-end 50 --no-timings)"
done >"$tmp/rk4.txt"
c=$(awk '$1=="c"{print $2}' "$tmp/rk4.txt" | median)
t=$(awk '$1=="teq"{print $2}' "$tmp/rk4.txt" | median)
printf 'RK4, spring, 5e7 steps: C %s s, teq %s s, ratio %.2f\n' "$c" "$t" "$(echo "$t / $c" | bc -l)"

gsteps=200 gdt=0.01
for _ in $(seq "$reps"); do
    echo "c $("$tmp/se_csr" 316 $gsteps $gdt 0 0.001 | awk '/us_per_step/{print $4}')"
    s=$("$teq" work -m symplectic-euler -e system --stiffness "$tmp/grid.mtx" --rayleigh 0,0.001 \
        --dt $gdt --t-end 2 -f csv | python3 -c 'import csv,sys; r=next(csv.DictReader(sys.stdin)); print(float(r["wall_s"])/int(r["steps"])*1e6)')
    echo "teq $s"
done >"$tmp/se.txt"
c=$(awk '$1=="c"{print $2}' "$tmp/se.txt" | median)
t=$(awk '$1=="teq"{print $2}' "$tmp/se.txt" | median)
printf 'Symplectic Euler, 316 x 316 grid: C %.0f us/step, teq %.0f us/step, ratio %.2f\n' "$c" "$t" "$(echo "$t / $c" | bc -l)"

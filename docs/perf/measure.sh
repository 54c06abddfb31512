#!/usr/bin/env bash
# Side-by-side timings for docs/performance.md: OLD and NEW teq binaries, each command run
# REPEATS times alternately, median wall time reported. Usage:
#   docs/perf/measure.sh OLD_TEQ NEW_TEQ [REPEATS]
set -euo pipefail
old=$1 new=$2 reps=${3:-5}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
wall() { /usr/bin/time -f %e "$@" >/dev/null 2>/tmp/teq-measure.err || true; tail -1 /tmp/teq-measure.err; }
row() {
    local label=$1; shift
    local o n
    o=$(for _ in $(seq "$reps"); do wall "$old" "$@"; done | median)
    n=$(for _ in $(seq "$reps"); do wall "$new" "$@"; done | median)
    printf '| %s | `teq %s` | %s | %s | %.1fx |\n' "$label" "$*" "$o" "$n" "$(echo "$o / $n" | bc -l)"
}
echo "| what | command | before (s) | after (s) | ratio |"
echo "|---|---|---|---|---|"
row table table
for e in scalar constant spring damping oscillator drag; do
    row "limits $e" limits -m all -e "$e"
done

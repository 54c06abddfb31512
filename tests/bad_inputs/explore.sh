#!/usr/bin/env bash
# Exploration of teq with bad and extreme inputs: every command, every file parser.
#
#   bash tests/bad_inputs/explore.sh [TEQ_BINARY] [OUT.tsv]
#
# Each input runs under `timeout 60`; one TSV row per input: id, exit code, wall seconds,
# "PANIC" when stderr mentions a panic, the command, the first line of stderr. Exit code 124
# is a timeout. Fixtures are written to a fresh temporary directory ($F in the commands).
set -u
TEQ=${1:-${CARGO_TARGET_DIR:-target}/release/teq}
OUT=${2:-/tmp/teq-explore.tsv}
TEQ=$(readlink -f "$TEQ")
F=$(mktemp -d /tmp/teq-explore.XXXXXX)
export TEQ F
cd "$F" || exit 1

# ------------------------------------------------------------------ fixtures ---
mkdir -p emptydir notomldir && touch notomldir/readme.txt
printf '' > empty.toml
printf '' > empty.csv
printf '' > empty.mtx
printf '\xff\xfe\x00garbage\n' > binary.toml
cp binary.toml binary.csv
cp binary.toml binary.mtx

# Tableaux.
tab() { printf '%s\n' "$2" > "$1"; }
tab t_ok.toml 'a = [[0,0],[1,0]]
b = [0.5,0.5]
c = [0,1]'
tab t_nonsquare.toml 'a = [[0,0],[1]]
b = [0.5,0.5]
c = [0,1]'
tab t_rows.toml 'a = [[0,0]]
b = [0.5,0.5]
c = [0,1]'
tab t_blen.toml 'a = [[0,0],[1,0]]
b = [1]
c = [0,1]'
tab t_clen.toml 'a = [[0,0],[1,0]]
b = [0.5,0.5]
c = [0]'
tab t_string.toml 'a = [[0,"x"],[1,0]]
b = [0.5,0.5]
c = [0,1]'
tab t_nan.toml 'a = [[0,0],[nan,0]]
b = [0.5,0.5]
c = [0,1]'
tab t_inf.toml 'a = [[0,0],[1,0]]
b = [inf,0.5]
c = [0,1]'
tab t_cinf.toml 'a = [[0,0],[1,0]]
b = [0.5,0.5]
c = [0,-inf]'
tab t_zero.toml 'a = []
b = []
c = []'
tab t_noa.toml 'b = [1]
c = [0]'
tab t_nob.toml 'a = [[0]]
c = [0]'
tab t_unknown.toml 'a = [[0]]
b = [1]
c = [0]
d = [1]'
tab t_order_neg.toml 'order = -1
a = [[0]]
b = [1]
c = [0]'
tab t_order_str.toml 'order = "two"
a = [[0]]
b = [1]
c = [0]'
tab t_name_int.toml 'name = 5
a = [[0]]
b = [1]
c = [0]'
tab t_syntax.toml 'a = [[0,0],[1,0]
b = [0.5,0.5]'
tab t_rowsum.toml 'a = [[0,0],[1,0]]
b = [0.5,0.5]
c = [0,0.7]'
tab t_bsum.toml 'a = [[0,0],[1,0]]
b = [0.5,0.6]
c = [0,1]'
tab t_huge_entry.toml 'a = [[0,0],[1e308,0]]
b = [0.5,0.5]
c = [0,1]'
tab t_flat.toml 'a = [0,1]
b = [0.5,0.5]
c = [0,1]'
tab t_scalar_b.toml 'a = [[1]]
b = 1
c = [1]'
printf '{"a": [[0,0],[1,0]], "b": [0.5,0.5], "c": [0,1]}\n' > t_ok.json
printf '{"a": [[0,0],[1,0]], "b": [0.5,0.5], "c": [0,1]\n' > t_syntax.json
printf '{"a": [[0,0],[1,0]], "b": [0.5,0.5], "c": [0,"1"]}\n' > t_str.json
printf '{"a": [[0,0],[1,0]], "b": [0.5,0.5], "c": [0,1e999]}\n' > t_big.json
printf '[1,2,3]\n' > t_array.json
cp t_ok.toml t_ok.txt
cp t_ok.json t_json_as.toml
mkdir -p t_dir.toml
# 1000-stage implicit (full lower triangle with diagonal) and 1000-stage explicit tableaux,
# and 100000 stages of one-stage rows (a declared huge stage count).
big_tableau() { # n diag
  awk -v n="$1" -v diag="$2" 'BEGIN {
    printf "a = [\n";
    for (i = 0; i < n; i++) { printf "["; for (j = 0; j < n; j++) { v = (j < i || (diag && j == i)) ? 1.0/n : 0; printf "%s%g", (j ? "," : ""), v } printf "],\n" }
    printf "]\nb = ["; for (i = 0; i < n; i++) printf "%s%g", (i ? "," : ""), 1.0/n;
    printf "]\nc = ["; for (i = 0; i < n; i++) printf "%s%g", (i ? "," : ""), (diag ? (i+1) : i)/n; printf "]\n" }'
}
big_tableau 1000 1 > t_implicit1000.toml
big_tableau 1000 0 > t_explicit1000.toml
big_tableau 200 1 > t_implicit200.toml
awk 'BEGIN { n = 100000; printf "a = [[0]]\nb = ["; for (i = 0; i < n; i++) printf "%s0", (i ? "," : ""); printf "]\nc = [0]\n" }' > t_longb.toml
awk 'BEGIN { printf "a = "; for (i = 0; i < 5000; i++) printf "["; for (i = 0; i < 5000; i++) printf "]"; printf "\nb = [1]\nc = [0]\n" }' > t_deep.toml

# Matrices.
printf '2,-1\n-1,2\n' > k_ok.csv
printf '2,-1\n-1\n' > k_ragged.csv
printf '2,x\n-1,2\n' > k_word.csv
printf '2,nan\n-1,2\n' > k_nan.csv
printf '2,inf\n-1,2\n' > k_inf.csv
printf '2;-1\n-1;2\n' > k_semicolon.csv
printf 'a,b\n2,-1\n-1,2\n' > k_header.csv
printf '2,-1,\n-1,2,\n' > k_trailing.csv
printf '2,-1,0\n-1,2,-1\n' > k_nonsquare.csv
printf '# only a comment\n\n' > k_comments.csv
printf '2,1\n-1,2\n' > k_nonsym.csv
printf -- '-1,0\n0,-1\n' > k_negdef.csv
printf '1e400,0\n0,1\n' > k_overflow.csv
printf '2,-1\n-1,2\n' > k_ok.CSV
printf '2,-1\n-1,2\n' > k_ok.txt
printf '1\n2\n' > x_ok.csv
printf '1\n2\n3\n' > x_three.csv
printf '1,2\n3,4\n' > x_matrix.csv
mm() { printf '%s\n' "$2" > "$1"; }
mm m_ok.mtx '%%MatrixMarket matrix coordinate real symmetric
2 2 3
1 1 2
2 1 -1
2 2 2'
mm m_banner.mtx '%%MatrixMarket matrix foo real general
2 2 1
1 1 1'
mm m_nobanner.mtx '2 2 1
1 1 1'
mm m_vector.mtx '%%MatrixMarket vector coordinate real general
2 2 1
1 1 1'
mm m_complex.mtx '%%MatrixMarket matrix coordinate complex general
2 2 1
1 1 1 0'
mm m_pattern.mtx '%%MatrixMarket matrix coordinate pattern general
2 2 1
1 1'
mm m_hermitian.mtx '%%MatrixMarket matrix coordinate real hermitian
2 2 1
1 1 1'
mm m_nosize.mtx '%%MatrixMarket matrix coordinate real general
% nothing else'
mm m_badsize.mtx '%%MatrixMarket matrix coordinate real general
two 2 1
1 1 1'
mm m_zerosize.mtx '%%MatrixMarket matrix coordinate real general
0 0 0'
mm m_range.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
3 3 1'
mm m_index0.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
0 1 1'
mm m_negidx.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
-1 1 1'
mm m_few.mtx '%%MatrixMarket matrix coordinate real general
2 2 3
1 1 1'
mm m_many.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
1 1 1
2 2 1'
mm m_word.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
1 1 x'
mm m_nan.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
1 1 nan'
mm m_huge.mtx '%%MatrixMarket matrix coordinate real general
1000000000 1000000000 1
1 1 1'
mm m_hugenz.mtx '%%MatrixMarket matrix coordinate real general
3 3 99999999999
1 1 1'
mm m_hugearray.mtx '%%MatrixMarket matrix array real general
100000 100000
1'
mm m_symrect.mtx '%%MatrixMarket matrix coordinate real symmetric
2 3 1
1 1 1'
mm m_skewdiag.mtx '%%MatrixMarket matrix coordinate real skew-symmetric
2 2 1
1 1 1'
mm m_upper.mtx '%%MatrixMarket matrix coordinate real symmetric
2 2 1
1 2 1'
mm m_array_few.mtx '%%MatrixMarket matrix array real general
2 2
1
2
3'
mm m_int_float.mtx '%%MatrixMarket matrix coordinate integer general
1 1 1
1 1 1.5'
mm m_overflow.mtx '%%MatrixMarket matrix coordinate real general
1 1 1
1 1 1e400'
mm m_nonsym.mtx '%%MatrixMarket matrix coordinate real general
2 2 3
1 1 2
1 2 1
2 2 2'
mm m_indef.mtx '%%MatrixMarket matrix array real symmetric
2 2
1
2
1'
mm m_extra.mtx '%%MatrixMarket matrix coordinate real general
1 1 1
1 1 1 7'
mm m_sizeextra.mtx '%%MatrixMarket matrix coordinate real general
1 1 1 9
1 1 1'
mm m_frac_index.mtx '%%MatrixMarket matrix coordinate real general
2 2 1
1.5 1 1'
mm m_big_sparse.mtx '%%MatrixMarket matrix coordinate real general
40000 40000 1
1 1 1'
cp m_ok.mtx m_ok.MTX
# A dense 2500-dof stiffness (sweep refuses above 2000; limits runs a dense eigensolver).
awk 'BEGIN { n = 2500; print "%%MatrixMarket matrix coordinate real symmetric"; print n, n, 2*n-1;
  for (i = 1; i <= n; i++) { print i, i, 2; if (i > 1) print i, i-1, -1 } }' > m_chain2500.mtx
awk 'BEGIN { n = 3000; print "%%MatrixMarket matrix array real general"; print n, 1; for (i = 0; i < n; i++) print 0.5 }' > x_3000.mtx

# Case files.
cs() { printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\n%s\n' "$2" > "$1"; }
cs c_ok.toml 'expect = 2.0'
cs c_miss.toml 'expect = 3.0'
cs c_tolneg.toml 'expect = 2.0
tol = -1'
cs c_tolnan.toml 'expect = 2.0
tol = nan'
cs c_tolinf.toml 'expect = 2.0
tol = inf'
cs c_tolstr.toml 'expect = 2.0
tol = "big"'
cs c_expnan.toml 'expect = nan'
cs c_expneginf.toml 'expect = -inf'
cs c_expinf.toml 'expect = inf'
cs c_sometimes.toml 'expect = "sometimes"'
cs c_expbool.toml 'expect = true'
cs c_expnone.toml ''
cs c_unknown.toml 'expect = 2.0
colour = "red"'
cs c_k_unused.toml 'expect = 2.0
k = 4'
cs c_d_nan.toml 'expect = 2.0
d = nan'
cs c_d_str.toml 'expect = 2.0
d = "one"'
cs c_d_inf.toml 'expect = 2.0
d = inf'
cs c_beta.toml 'expect = 2.0
beta = 0.3'
cs c_x0nan.toml 'expect = 2.0
x0 = nan'
cs c_x0arr.toml 'expect = 2.0
x0 = [1, "a"]'
cs c_tend_on_stability.toml 'expect = 2.0
t_end = 5'
cs c_dup.toml 'expect = 2.0
expect = 3.0'
cs c_fps_unused.toml 'expect = 2.0
fps = 60'
cs c_noovershoot_str.toml 'expect = 2.0
no_overshoot = "yes"'
cs c_rayleigh_one.toml 'expect = 2.0
rayleigh = [1]'
cs c_jac_unused.toml 'expect = 2.0
jacobian = "[[1]]"'
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = 4\nt_end = -1\n' > c_tendneg.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = 4\nt_end = nan\n' > c_tendnan.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = 4\nt_end = 0\n' > c_tendzero.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = 4\nt_end = "long"\n' > c_tendstr.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = 4\nt_end = 1e300\n' > c_tendhuge.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = inf\n' > c_order_inf.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "order-x"\nexpect = "unconditional"\n' > c_order_word.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "stability"\nexpect = "exact"\n' > c_stab_exact.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\ncheck = "stability"\nexpect = 2\n' > c_noeq.toml
printf '[[case]]\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_noname.toml
printf '[[case]]\nname = "x"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_nomethod.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\nexpect = 2\n' > c_nocheck.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stabilty"\nexpect = 2\n' > c_badcheck.toml
printf '[[case]]\nname = 1\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_nameint.toml
printf '[[case]]\nname = "x"\nmethod = "xnotesx"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_badmethod.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "dampnig"\ncheck = "stability"\nexpect = 2\n' > c_badeq.toml
printf '[[case]]\nname = "x"\nmethod = "tableau:missing.toml"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_tabmissing.toml
printf '[[case]]\nname = "x"\nmethod = "tableau:t_nan.toml"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_tabnan.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "scalar"\nlambda = "abc"\ncheck = "stability"\nexpect = 2\n' > c_lambdastr.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "scalar"\nlambda = [1]\ncheck = "stability"\nexpect = 2\n' > c_lambdaarr.toml
printf '[[case]]\nname = "x"\nmethod = "symplectic-euler"\nequation = "system"\nstiffness = "missing.mtx"\ncheck = "stability-dt"\nexpect = 2\n' > c_kmissing.toml
printf '[[case]]\nname = "x"\nmethod = "symplectic-euler"\nequation = "system"\nstiffness = "[[1,2]]"\ncheck = "stability-dt"\nexpect = 2\n' > c_knonsquare.toml
printf '[[case]]\nname = "x"\nmethod = "symplectic-euler"\nequation = "system"\nstiffness = "m_range.mtx"\ncheck = "stability-dt"\nexpect = 2\n' > c_krange.toml
printf '[[case]]\nname = "x"\nmethod = "symplectic-euler"\nequation = "system"\nstiffness = 5\ncheck = "stability-dt"\nexpect = 2\n' > c_kint.toml
printf '[[case]]\nname = "x"\nmethod = "newmark"\nequation = "spring"\nbeta = nan\ncheck = "stability"\nexpect = 2\n' > c_betanan.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "substeps-per-frame"\nexpect = 1\nfps = nan\n' > c_fpsnan.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "substeps-per-frame"\nexpect = 1\nfps = -60\n' > c_fpsneg.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "substeps-per-frame"\nexpect = 1\namplitude_loss_per_second = -1\n' > c_amplneg.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\nequation = "spring"\ncheck = "substeps-per-frame"\nexpect = 1.5\n' > c_substep_frac.toml
printf '[[case]]\nname = "x"\nmethod = "rk4"\ncheck = "ssp"\nexpect = -1\n' > c_ssp_neg.toml
printf 'title = "cases"\n[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_toplevel.toml
printf '[case]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n' > c_single_table.toml
printf 'case = 1\n' > c_case_int.toml
printf '# nothing\n' > c_comment_only.toml
printf '[[case]]\nname = "x\n' > c_syntax.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n[[case]]\nname = "y"\nmethod = "rk4"\nequation = "damping"\ncheck = "stability"\nexpect = "sometimes"\n' > c_second_bad.toml
printf '[[case]]\nname = "x"\nmethod = "forward-euler"\nequation = "damping"\ncheck = "stability"\nexpect = 2\n[case.sub]\nx = 1\n' > c_subtable.toml
mkdir -p casedir && cp c_ok.toml casedir/a.toml && cp c_tolneg.toml casedir/b.toml
# Baselines.
"$TEQ" limits -m fe -e damping -f json > bl_ok.json 2>/dev/null
printf 'not json\n' > bl_notjson.json
printf '{"teq": "0.1.0"}\n' > bl_nocommand.json
printf '{"command": ["limits", "--bogus"]}\n' > bl_badcmd.json
printf '{"command": ["sweep"]}\n' > bl_sweep.json
printf '{"command": ["limits", "-m", "xnotesx"]}\n' > bl_badmethod.json
printf '{"command": "limits"}\n' > bl_cmdstr.json
printf '{"command": [1, 2]}\n' > bl_cmdnum.json
printf '{"command": ["check", "bl_ok.json"]}\n' > bl_check.json
printf '{"command": ["limits", "-m", "fe", "-e", "damping", "-o", "/nonexistent/x.json"]}\n' > bl_output.json

# Scenes.
sc() { printf '%s\n' "$2" > "$1"; }
sc s_ok.toml 'fps = 60
stiffest_k = 1e4
largest_d = 1
visible_k = 1
[tolerances]
amplitude_loss_per_second = 0.05'
sc s_syntax.toml 'fps = '
sc s_unknown.toml 'fps = 60
stiffest_k = 1e4
colour = "red"'
sc s_fps_str.toml 'fps = "sixty"
stiffest_k = 1e4'
sc s_fps_neg.toml 'fps = -60
stiffest_k = 1e4'
sc s_fps_nan.toml 'fps = nan
stiffest_k = 1e4'
sc s_fps_zero.toml 'fps = 0
stiffest_k = 1e4'
sc s_fps_huge.toml 'fps = 1e300
stiffest_k = 1e4'
sc s_noeq.toml 'fps = 60'
sc s_k_neg.toml 'stiffest_k = -1'
sc s_k_nan.toml 'stiffest_k = nan'
sc s_k_inf.toml 'stiffest_k = inf'
sc s_k_huge.toml 'stiffest_k = 1e300'
sc s_d_neg.toml 'stiffest_k = 1
largest_d = -1'
sc s_vk_zero.toml 'stiffest_k = 1
visible_k = 0'
sc s_methods_bad.toml 'stiffest_k = 1
methods = "xnotesx"'
sc s_tol_unknown.toml 'stiffest_k = 1
[tolerances]
loss = 0.1'
sc s_tol_neg.toml 'stiffest_k = 1
[tolerances]
amplitude_loss_per_second = -0.1'
sc s_tol_bool.toml 'stiffest_k = 1
[tolerances]
no_overshoot = "yes"'
sc s_eq_name.toml '[equation]
name = "sprnig"'
sc s_eq_noname.toml '[equation]
k = 1'
sc s_eq_missing_file.toml '[equation]
name = "system"
stiffness = "missing.mtx"'
sc s_eq_bad_mtx.toml '[equation]
name = "system"
stiffness = "m_range.mtx"'
sc s_eq_rayleigh3.toml '[equation]
name = "system"
stiffness = "[[1]]"
rayleigh = [1, 2, 3]'
sc s_eq_unknown.toml '[equation]
name = "spring"
lambda = 1'
sc s_eq_k_on_system.toml '[equation]
name = "system"
stiffness = "[[1]]"
k = 4'
sc s_eq_and_k.toml 'stiffest_k = 1
[equation]
name = "spring"'
sc s_gravity_nan.toml 'stiffest_k = 1
gravity = nan'
sc s_gravity_huge.toml 'stiffest_k = 1
gravity = 1e300'
sc s_k_tiny.toml 'stiffest_k = 1e-300'
sc s_eq_int_name.toml '[equation]
name = 3'
cp s_ok.toml s_ok_copy.toml
mkdir -p s_dir.toml

# ------------------------------------------------------------------- runner ---
: > "$OUT"
N=0
run() { # a shell command line using $TEQ and $F
  N=$((N + 1))
  local t0 t1 rc err
  t0=$(date +%s.%N)
  timeout 60 bash -c "ulimit -v 8000000; $1" > "$F/.out" 2> "$F/.err" < /dev/null
  rc=$?
  t1=$(date +%s.%N)
  err=$(grep -v '^warning' "$F/.err" | head -1 | cut -c1-300)
  [ -z "$err" ] && err=$(head -1 "$F/.err" | cut -c1-300)
  local panic=""
  grep -q 'panicked' "$F/.err" && panic=PANIC
  printf '%s\t%s\t%.3f\t%s\t%s\t%s\n' "$N" "$rc" "$(awk -v a="$t0" -v b="$t1" "BEGIN{print b-a}")" "$panic" "$1" "$err" >> "$OUT"
}
t() { run "\"\$TEQ\" $1"; } # teq with arguments (shell-quoted in $1)

# --- clap and global ---
t ''
t 'bogus'
t 'sweep --bogus'
t 'sweep extra'
t 'methods extra'
t 'methods -f xml'
t 'equations -f xml'
t 'methods -m rk4'
t 'equations -e spring'
t 'sweep -f xml'
t 'sweep --spacing cubic'
t 'sweep --points abc'
t 'sweep --points -1'
t 'sweep --points 0'
t 'sweep --points 1e9'
t 'sweep --points 18446744073709551615'
t 'sweep --points 18446744073709551616'
t 'sweep --points 1000000000'
t 'sweep -m'
t 'sweep --k'
# --- methods (-m) ---
t 'sweep -m xnotesx'
t "sweep -m ''"
t "sweep -m 'fe,,rk4'"
t "sweep -m 'fe,'"
t "sweep -m ','"
t "sweep -m ' '"
t 'sweep -m rk5'
t 'sweep -m tableau:'
t 'sweep -m tableau:/nonexistent.toml'
t 'sweep -m tableau:$F/t_dir.toml'
t 'sweep -m "tableau:$F/t_ok.toml,xnotesx"'
t 'sweep -m all,all'
t 'sweep -m newmark --beta nan'
t 'sweep --beta nan'
t 'sweep --gamma 0.5'
t 'sweep -m rk4 --beta 0.25'
t 'sweep -m newmark --beta -1'
t 'sweep -m newmark --beta 1e308'
t 'sweep -m newmark --gamma 1e308'
t 'sweep -m newmark --gamma -0.5'
t 'sweep -m newmark --beta abc'
t 'sweep -m newmark --beta inf'
t 'sweep -m newmark --beta 0 --gamma 0'
t 'limits -m newmark --beta 1e308'
# --- equation (-e) and its parameters ---
t 'sweep -e nope'
t "sweep -e ''"
t 'sweep -e Spring'
t 'sweep -e sprnig'
t 'sweep --lambda -1'
t 'sweep -e scalar --lambda abc'
t "sweep -e scalar --lambda ''"
t 'sweep -e scalar --lambda nan'
t 'sweep -e scalar --lambda inf'
t 'sweep -e scalar --lambda 1+i+i'
t 'sweep -e scalar --lambda nani'
t 'sweep -e scalar --lambda -1e-320'
t 'sweep -e scalar --lambda 0'
t 'sweep -e scalar --lambda 1e308'
t 'sweep -e scalar --lambda -1e308'
t 'sweep -e scalar --lambda 1e308i'
t 'sweep -e scalar --lambda 10'
t 'sweep -e scalar --lambda -1 --k 1'
t 'sweep -e scalar --k 1'
t 'sweep -e scalar --v0 1'
t 'sweep -e spring --lambda -1'
t 'sweep -e spring --d 1'
t 'sweep -e spring --g 1'
t 'sweep -e spring --c 1'
t 'sweep -e spring --jacobian "[[1]]"'
t 'sweep -e spring --stiffness "[[1]]"'
t 'sweep -e spring --mass "[[1]]"'
t 'sweep -e spring --rayleigh 1,1'
t 'sweep -e damping --k 1'
t 'sweep -e constant --k 1'
t 'sweep -e drag --d 1'
t 'sweep -e spring --k 0'
t 'sweep -e spring --k -1'
t 'sweep -e spring --k nan'
t 'sweep -e spring --k inf'
t 'sweep -e spring --k abc'
t "sweep -e spring --k ''"
t 'sweep -e spring --k 1e-300'
t 'sweep -e spring --k 1e300'
t 'limits -e spring --k 1e-300'
t 'limits -e spring --k 1e300'
t 'order -e spring --k 1e300'
t 'sweep -e damping --d 1e300'
t 'limits -e damping --d 1e300'
t 'sweep -e damping --d -1'
t 'sweep -e damping --d nan'
t 'sweep -e damping --d 0'
t 'sweep -e oscillator --k 1e300 --d 1e-300'
t 'sweep -e oscillator --d -1'
t 'sweep -e drag --c 0'
t 'sweep -e drag --c -1'
t 'sweep -e drag --c 1e300'
t 'sweep -e drag --v0 0'
t 'sweep -e constant --g 1e300'
t 'sweep -e constant --g nan'
t 'sweep -e constant --g -inf'
t 'sweep -e spring --x0 1e151'
t 'sweep -e spring --v0 1e200'
t 'sweep -e spring --x0 1e308'
t 'sweep -e spring --x0 nan'
t 'sweep -e spring --x0 inf'
t 'sweep -e spring --x0 abc'
t "sweep -e spring --x0 ''"
t 'sweep -e spring --x0 "[1,2]"'
t 'sweep -e spring --x0 "[1]"'
t 'sweep -e spring --v0 nan'
t 'sweep -e damping --x0 1e151 --v0 1e200'
# --- grid and time ---
t "sweep --dt ''"
t 'sweep --dt abc'
t 'sweep --dt 1:'
t 'sweep --dt :1'
t 'sweep --dt 0:1'
t 'sweep --dt -1:1'
t 'sweep --dt 2:1'
t 'sweep --dt nan:1'
t 'sweep --dt 1:inf'
t 'sweep --dt 1:2:3'
t 'sweep --dt -0.1'
t 'sweep --dt 1e-300:1e-299'
t 'sweep --dt 1e-300'
t 'sweep --dt 1e-9'
t 'sweep --dt 1e300'
t 'sweep --t-end -1'
t 'sweep --t-end 0'
t 'sweep --t-end nan'
t 'sweep --t-end inf'
t 'sweep --t-end abc'
t 'sweep --t-end 1e300'
t 'sweep --t-end 1e12'
t 'sweep --periods -1'
t 'sweep --periods 0'
t 'sweep --periods nan'
t 'sweep --periods 1e300'
t 'sweep --periods 1e9'
t 'sweep -e damping --periods 5'
t 'sweep --t-end 5 --periods 5'
t 'sweep --spacing lin --dt 1e-300:1'
t 'sweep --points 1000000 --dt 0.1:1 -m fe'
# --- output ---
t 'sweep -o /nonexistent/dir/x.csv'
t 'sweep -o /tmp'
t 'sweep -o $F/emptydir'
t "sweep -o ''"
t 'sweep -o $F/x.xyz'
t 'sweep -f json -o /proc/version'
run '"$TEQ" sweep >&-'
run '"$TEQ" sweep > /dev/full'
run '"$TEQ" methods > /dev/full'
run '"$TEQ" equations >&-'
run 'set -o pipefail; "$TEQ" sweep -m all --points 40 | head -1'
run 'set -o pipefail; "$TEQ" methods | head -1'
run '"$TEQ" limits -e damping -m fe > /dev/full'
run '"$TEQ" check $F/c_ok.toml > /dev/full'
# --- limits ---
t 'limits --dt 0'
t 'limits --dt -1'
t 'limits --dt nan'
t 'limits --dt inf'
t 'limits --dt abc'
t 'limits --dt 1e-300'
t 'limits --dt 1e300'
t 'limits --damping-tol 0'
t 'limits --damping-tol 1'
t 'limits --damping-tol -1'
t 'limits --damping-tol nan'
t 'limits --damping-tol 2'
t 'limits --damping-tol 1e-300'
t 'limits -e damping --dt 0.5'
t 'limits -e damping --damping-tol 0.1'
t 'limits -e scalar --lambda 0'
t 'limits -e scalar --lambda 1e308'
t 'limits -e scalar --lambda -1e-320'
t 'limits -e drag --c 1e300'
t 'limits -e constant'
t 'limits -e oscillator --k 1e300 --d 1e300'
t 'limits -m tableau:$F/t_implicit1000.toml -e damping'
t 'limits -m tableau:$F/t_explicit1000.toml -e damping'
t 'limits -m tableau:$F/t_implicit200.toml -e damping'
t 'sweep -m tableau:$F/t_implicit1000.toml -e damping --points 1 --dt 0.1'
t 'limits -m tableau:$F/t_longb.toml -e damping'
t 'limits -m tableau:$F/t_deep.toml -e damping'
t 'limits -o /nonexistent/x.json'
# --- tableau files ---
for f in t_nonsquare t_rows t_blen t_clen t_string t_nan t_inf t_cinf t_zero t_noa t_nob t_unknown \
  t_order_neg t_order_str t_name_int t_syntax t_huge_entry t_flat t_scalar_b binary empty; do
  t "limits -m tableau:\$F/$f.toml -e damping"
done
t 'limits -m tableau:$F/t_rowsum.toml -e damping'
t 'limits -m tableau:$F/t_bsum.toml -e damping'
t 'sweep -m tableau:$F/t_huge_entry.toml -e damping'
t 'limits -m tableau:$F/t_ok.json -e damping'
t 'limits -m tableau:$F/t_syntax.json -e damping'
t 'limits -m tableau:$F/t_str.json -e damping'
t 'limits -m tableau:$F/t_big.json -e damping'
t 'limits -m tableau:$F/t_array.json -e damping'
t 'limits -m tableau:$F/t_ok.txt -e damping'
t 'limits -m tableau:$F/t_json_as.toml -e damping'
t 'table -m tableau:$F/t_nan.toml'
t 'order -m tableau:$F/t_blen.toml'
t 'plot region -m tableau:$F/t_nonsquare.toml -o $F/r.png'
# --- matrices: -e linear / -e system ---
t 'limits -e linear'
t 'limits -e system'
t 'limits -e linear --jacobian "[[1,2],[3]]"'
t 'limits -e linear --jacobian "[[1,a]]"'
t 'limits -e linear --jacobian "[[nan]]"'
t 'limits -e linear --jacobian "[[inf]]"'
t 'limits -e linear --jacobian "[[1e400]]"'
t 'limits -e linear --jacobian "[[1,2]]"'
t 'limits -e linear --jacobian "[]"'
t 'limits -e linear --jacobian "[[]]"'
t 'limits -e linear --jacobian "[[1]"'
t 'limits -e linear --jacobian "[[1]]]"'
t 'limits -e linear --jacobian 2'
t 'limits -e linear --jacobian "[[[1]]]"'
t 'limits -e linear --jacobian "[1,2]"'
t "limits -e linear --jacobian ''"
t 'limits -e linear --jacobian "[[1e308,1e308],[1e308,1e308]]"'
t 'limits -e linear --jacobian "[[0,1],[-1,0]]" --x0 "[1,2,3]"'
t 'limits -e linear --jacobian "[[0,1],[-1,0]]" --k 1'
t 'limits -e linear --jacobian $F/k_ragged.csv'
t 'limits -e linear --jacobian $F/m_few.mtx'
t 'limits -e system --stiffness "[[2,1],[-1,2]]"'
t 'limits -e system --stiffness "[[-1]]"'
t 'limits -e system --stiffness "[[1,2]]"'
t 'limits -e system --stiffness "[[1]]" --mass "[[0]]"'
t 'limits -e system --stiffness "[[1]]" --mass "[[-1]]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --mass "[[1,2],[2,1]]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --mass "[[1,0,0],[0,1,0],[0,0,1]]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --damping "[[1]]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --x0 "[1,2,3]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --x0 "[[1,2],[3,4]]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --v0 "[nan,1]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --rayleigh 1'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --rayleigh 1,2,3'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --rayleigh a,b'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --rayleigh nan,1'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --rayleigh -1,0'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --rayleigh 1,1 --damping "[[1,0],[0,1]]"'
t 'limits -e system --stiffness "[[2,-1],[-1,2]]" --k 1'
t 'limits -e system --stiffness "[[1e300,0],[0,1e-300]]"'
t 'limits -e system --stiffness "[[0,0],[0,0]]"'
t 'limits -e system --stiffness $F/k_ok.csv --damping "[[1,2],[3,4]]"'
for f in empty k_ragged k_word k_nan k_inf k_semicolon k_header k_trailing k_nonsquare k_comments \
  k_nonsym k_negdef k_overflow binary; do
  t "limits -e system --stiffness \$F/$f.csv"
done
t 'limits -e system --stiffness $F/k_ok.CSV'
t 'limits -e system --stiffness $F/k_ok.txt'
t 'limits -e system --stiffness $F/missing.csv'
t 'limits -e system --stiffness $F/emptydir'
t 'limits -e system --stiffness $F/k_ok.csv --x0 $F/x_three.csv'
t 'limits -e system --stiffness $F/k_ok.csv --x0 $F/x_matrix.csv'
t 'limits -e system --stiffness $F/k_ok.csv --x0 $F/missing.csv'
t 'limits -e system --stiffness $F/k_ok.csv --x0 $F/x_ok.csv'
for f in empty m_banner m_nobanner m_vector m_complex m_pattern m_hermitian m_nosize m_badsize \
  m_zerosize m_range m_index0 m_negidx m_few m_many m_word m_nan m_huge m_hugenz m_hugearray \
  m_symrect m_skewdiag m_upper m_array_few m_int_float m_overflow m_nonsym m_indef m_extra \
  m_sizeextra m_frac_index binary; do
  t "limits -e system --stiffness \$F/$f.mtx"
done
t 'limits -e system --stiffness $F/m_ok.MTX'
t 'limits -e system --stiffness $F/missing.mtx'
t 'limits -e system --stiffness $F/m_ok.mtx --mass $F/m_indef.mtx'
t 'limits -e system --stiffness $F/m_big_sparse.mtx'
t 'sweep -e system --stiffness $F/m_chain2500.mtx'
t 'limits -e system --stiffness $F/m_chain2500.mtx -m se'
t 'limits -e system --stiffness $F/m_ok.mtx --x0 $F/x_3000.mtx'
t 'sweep -e system --stiffness "[[2,-1],[-1,2]]" --dt 1e-300:1e-299'
t 'sweep -e linear --jacobian "[[0,1],[-1,0]]" --t-end 1e300'
t 'sweep -e linear --jacobian "[[-1,100],[0,-1]]" -m symplectic-euler'
# --- order ---
t 'order --points 0'
t 'order --points 1'
t 'order --points 1e9'
t 'order --points 18446744073709551615'
t 'order --points 100000'
t 'order --t-end -1'
t 'order --t-end 0'
t 'order --t-end nan'
t 'order --t-end 1e300'
t 'order --dt 1e-300:1e-299'
t 'order --dt abc'
t 'order --dt 0:1'
t 'order --dt 2:1'
t 'order --dt 1e-9:1e-8'
t 'order --periods 5'
t 'order -e scalar --lambda 0'
t 'order -e constant --g 1e300'
t 'order -e spring --x0 1e151'
t 'order -m newmark --beta nan'
t 'order --beta 0.3'
t 'order -o /nonexistent/x'
# --- table ---
t 'table -m xnotesx'
t 'table --beta nan'
t 'table -m newmark --beta 1e308'
t 'table -f xml'
t 'table -o /nonexistent/x.md'
t 'table -e spring'
t 'table --k 1'
t 'table --dt 0.1'
t 'table -m tableau:$F/t_implicit200.toml'
# --- plot ---
t 'plot'
t 'plot foo -o $F/x.png'
t 'plot trajectory'
t 'plot trajectory -o $F/x.txt'
t 'plot trajectory -o $F/x'
t 'plot trajectory -o /nonexistent/x.png'
t 'plot trajectory -o $F/emptydir'
t 'plot trajectory -o $F/x.png --width 0'
t 'plot trajectory -o $F/x.png --height 0'
t 'plot trajectory -o $F/x.png --width -1'
t 'plot trajectory -o $F/x.png --width 100000 --height 100000'
t 'plot trajectory -o $F/x.svg --width 4294967295 --height 4294967295'
t 'plot trajectory -o $F/x.png --width 1 --height 1'
t 'plot trajectory -o $F/x.png --dt 1:2'
t 'plot trajectory -o $F/x.png --dt 0'
t 'plot trajectory -o $F/x.png --dt -1'
t 'plot trajectory -o $F/x.png --dt abc'
t 'plot trajectory -o $F/x.png --dt 1e-300'
t 'plot trajectory -o $F/x.png --t-end 1e300'
t 'plot trajectory -o $F/x.png --t-end -1'
t 'plot trajectory -o $F/x.png --periods 1e300'
t 'plot trajectory -o $F/x.png --points 5'
t 'plot convergence -o $F/x.png --velocity'
t 'plot region -o $F/x.png --dt 0.1'
t 'plot region -o $F/x.png --t-end 5'
t 'plot amplification -o $F/x.png --t-end 5'
t 'plot convergence -o $F/x.png --dt 1e-300:1e-299'
t 'plot convergence -o $F/x.png --points 1'
t 'plot convergence -o $F/x.png --points 18446744073709551615'
t 'plot amplification -o $F/x.png -e damping'
t 'plot amplification -o $F/x.png --dt 0:1'
t 'plot amplification -o $F/x.png --points 18446744073709551615'
t 'plot amplification -o $F/x.png --points 100000000'
t 'plot region -o $F/x.png --points 18446744073709551615'
t 'plot region -o $F/x.png --points 100000'
t 'plot region -o $F/x.png -e scalar -m symplectic-euler'
t 'plot region -o $F/x.png -e system --stiffness "[[1]]"'
t 'plot trajectory -o $F/x.png -e system --stiffness $F/m_chain2500.mtx'
t "plot trajectory -o \$F/x.png --title ''"
t 'plot trajectory -o $F/x.png -m xnotesx'
t 'plot trajectory -o /dev/full'
# --- advise ---
t 'advise --scene $F/missing.toml'
t 'advise --scene $F/s_dir.toml'
t 'advise --scene $F/empty.toml'
t 'advise --scene $F/binary.toml'
for f in s_syntax s_unknown s_fps_str s_fps_neg s_fps_nan s_fps_zero s_fps_huge s_noeq s_k_neg \
  s_k_nan s_k_inf s_k_huge s_d_neg s_vk_zero s_methods_bad s_tol_unknown s_tol_neg s_tol_bool \
  s_eq_name s_eq_noname s_eq_missing_file s_eq_bad_mtx s_eq_rayleigh3 s_eq_unknown \
  s_eq_k_on_system s_eq_and_k s_gravity_nan s_gravity_huge s_k_tiny s_eq_int_name; do
  t "advise --scene \$F/$f.toml"
done
t 'advise --scene $F/s_ok.toml --fps 0'
t 'advise --scene $F/s_ok.toml --fps -1'
t 'advise --scene $F/s_ok.toml --fps nan'
t 'advise --scene $F/s_ok.toml --fps 1e300'
t 'advise --scene $F/s_ok.toml --fps 1e-300'
t 'advise --scene $F/s_ok.toml --amplitude-loss -1'
t 'advise --scene $F/s_ok.toml --amplitude-loss 0'
t 'advise --scene $F/s_ok.toml --amplitude-loss nan'
t 'advise --scene $F/s_ok.toml --period-error -0.1'
t 'advise --scene $F/s_ok.toml --gravity nan'
t 'advise --scene $F/s_ok.toml --gravity 1e300'
t 'advise --scene $F/s_ok.toml --dt 0'
t 'advise --scene $F/s_ok.toml --dt -1'
t 'advise --scene $F/s_ok.toml --dt 1e-300'
t 'advise --scene $F/s_ok.toml --k 5'
t 'advise --scene $F/s_ok.toml -e spring'
t 'advise -e spring --k 1e300'
t 'advise -e spring --k 1e-300'
t 'advise -e scalar'
t 'advise -e spring --fps 1e-300'
t 'advise -e system --stiffness "[[-1]]"'
t 'advise -e system --stiffness $F/m_range.mtx'
t 'advise -e spring -m xnotesx'
t 'advise -e spring --beta 0.3'
t 'advise -e spring -o /nonexistent/x'
# --- check ---
t 'check'
t 'check $F/missing.toml'
t 'check $F/emptydir'
t 'check $F/notomldir'
t 'check $F/empty.toml'
t 'check $F/binary.toml'
for f in c_miss c_tolneg c_tolnan c_tolinf c_tolstr c_expnan c_expneginf c_expinf c_sometimes \
  c_expbool c_expnone c_unknown c_k_unused c_d_nan c_d_str c_d_inf c_beta c_x0nan c_x0arr \
  c_tend_on_stability c_dup c_fps_unused c_noovershoot_str c_rayleigh_one c_jac_unused c_tendneg \
  c_tendnan c_tendzero c_tendstr c_tendhuge c_order_inf c_order_word c_stab_exact c_noeq c_noname \
  c_nomethod c_nocheck c_badcheck c_nameint c_badmethod c_badeq c_tabmissing c_tabnan c_lambdastr \
  c_lambdaarr c_kmissing c_knonsquare c_krange c_kint c_betanan c_fpsnan c_fpsneg c_amplneg \
  c_substep_frac c_ssp_neg c_toplevel c_single_table c_case_int c_comment_only c_syntax \
  c_second_bad c_subtable; do
  t "check \$F/$f.toml"
done
t 'check $F/casedir'
t 'check $F/c_ok.toml $F/missing.toml'
t 'check $F/c_ok.toml --tol scaled=1e-6'
t 'check --baseline $F/missing.json'
t 'check --baseline $F/bl_notjson.json'
t 'check --baseline $F/bl_nocommand.json'
t 'check --baseline $F/bl_badcmd.json'
t 'check --baseline $F/bl_sweep.json'
t 'check --baseline $F/bl_badmethod.json'
t 'check --baseline $F/bl_cmdstr.json'
t 'check --baseline $F/bl_cmdnum.json'
t 'check --baseline $F/bl_check.json'
t 'check --baseline $F/bl_output.json'
t 'check --baseline $F/bl_ok.json $F/c_ok.toml'
t 'check --baseline $F/bl_ok.json --tol x'
t 'check --baseline $F/bl_ok.json --tol a=b'
t 'check --baseline $F/bl_ok.json --tol a=-1'
t 'check --baseline $F/bl_ok.json --tol a=nan'
t 'check --baseline $F/bl_ok.json --tol nosuchfield=1'
t 'check --baseline $F/emptydir'
t 'check -f xml $F/c_ok.toml'
t 'check -o /nonexistent/x $F/c_ok.toml'
run '"$TEQ" check - < $F/c_tolneg.toml'
run '"$TEQ" check - < /dev/null'
run '"$TEQ" check --update - < $F/c_ok.toml'
run 'printf "\xff\xfe" | "$TEQ" check -'
run 'cp $F/c_ok.toml $F/upd.toml && chmod 444 $F/upd.toml && "$TEQ" check --update $F/upd.toml'

echo "inputs tried: $N; results in $OUT; fixtures in $F" >&2
sort -t$'\t' -k3,3 -g -r "$OUT" | head -10 | cut -f1-5 >&2

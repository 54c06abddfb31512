#!/usr/bin/env bash
# Rebuild every figure in docs/figures/ from scratch: bash docs/make-figures.sh
# Each figure shows claims of the cs533d notes, measured by teq (see docs/figures.md).
#
# Safe to interrupt or to fail: teq is built first (into CARGO_TARGET_DIR when it is set), the
# figures are drawn into a temporary folder beside docs/figures, and that folder replaces
# docs/figures only once every figure was drawn. Until then docs/figures is untouched; on any
# failure the temporary folder is removed and the committed figures stay.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --release --quiet
# The binary cargo just built, wherever its target folder is (CARGO_TARGET_DIR, a config file).
target_dir=$(cargo metadata --format-version 1 --no-deps |
  sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
teq="${target_dir:-target}/release/teq"
if [[ ! -x "$teq" ]]; then
  echo "make-figures.sh: no teq binary at $teq after building" >&2
  exit 1
fi

final=docs/figures
out=$(mktemp -d docs/.figures-new.XXXXXX)
scratch=$(mktemp -d)
old=""
cleanup() {
  rm -rf "$out" "$scratch"
  # Interrupted between the two renames of the swap: put the old figures back.
  if [[ -n "$old" && -d "$old" ]]; then
    if [[ ! -e "$final" ]]; then mv "$old" "$final"; else rm -rf "$old"; fi
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Slide 2: Forward Euler at its stability limit flips x0, -x0, ...; RK3 (and TVD-RK3, the
# same polynomial on linear problems) oscillate too; RK4 (even order) decays smoothly.
"$teq" plot trajectory -m forward-euler,rk3,tvd-rk3,rk4 -e scalar --lambda -1 --dt 2 --t-end 12 \
  --title "slide 2: x' = -x at dt = 2 (Forward Euler at its stability limit)" -o "$out/monotonicity-explicit.png"
# Slide 3: Backward Euler monotone at any step; the trapezoidal rule oscillates past dt |lambda| = 2.
"$teq" plot trajectory -m backward-euler,trapezoidal -e scalar --lambda -1 --dt 3 --t-end 15 \
  --title "slide 3: x' = -x at dt = 3 (implicit methods)" -o "$out/monotonicity-implicit.png"
# Slides 16, 17, 22: the spring. Forward Euler grows, RK4 and Backward Euler damp,
# symplectic Euler and the trapezoidal rule keep the amplitude.
"$teq" plot trajectory -m forward-euler,rk4,backward-euler,trapezoidal,symplectic-euler -e spring --dt 0.4 --periods 3 --velocity \
  --title "slides 16, 17, 22: a = -x at dt sqrt(K) = 0.4, three periods" -o "$out/spring.png"
# Slides 10, 22, 24, 25, 27: constant acceleration. Symplectic Euler's position is off by O(dt);
# staggering, the common explicit method and the implicit compromise are exact.
"$teq" plot trajectory -m forward-euler,symplectic-euler,staggered-euler,common-explicit,implicit-compromise -e constant --v0 10 --dt 0.5 --t-end 2.5 \
  --title "slides 10, 22, 24, 25: a = g at dt = 0.5" -o "$out/constant.png"
# Orders: the error falls as dt^p.
"$teq" plot convergence -m forward-euler,midpoint,rk3,rk4,symplectic-euler,staggered-euler,trapezoidal -e spring \
  --title "convergence on the spring a = -x, T = 10" -o "$out/convergence-spring.png"
# Order reduction (docs/order.md): under stiffness a stiffly accurate method falls from its
# classical order to its stage order on Prothero-Robinson.
"$teq" plot order-reduction -m "backward-euler,implicit-midpoint,trapezoidal,tableau:docs/examples/sdirk2.toml,tableau:docs/examples/radau-iia3.toml,rk4" \
  -e prothero-robinson --vary lambda=-1:-1e8 -o "$out/order-reduction.png"
# The standard picture of structural dynamics.
"$teq" plot amplification -m rk3,rk4,backward-euler,trapezoidal,symplectic-euler,newmark,implicit-compromise -e spring \
  --title "amplification on the spring: spectral radius, damping ratio, period error" -o "$out/amplification-spring.png"
# Slides 22, 25, 27: the (dt sqrt(K), dt D) plane of the partitioned and implicit schemes.
"$teq" plot region -m symplectic-euler,staggered-euler,common-explicit,backward-euler,trapezoidal,implicit-compromise \
  -o "$out/region-second-order.png"
# Stability regions of the Runge-Kutta methods in the complex plane, and of a user's tableau
# (SSPRK(5,4), whose real interval reaches -5.33): the window fits every region.
"$teq" plot region -m forward-euler,midpoint,rk3,rk4,trapezoidal,tableau:cases/tableaux/ssprk54.toml -e scalar \
  -o "$out/region-complex.png"
# Slide 2, nonlinear: on drag a = -c v|v| at dt c v0 = 1.5, Forward Euler and Kutta's RK3
# change sign; TVD-RK3 (SSP coefficient 1) does not.
"$teq" plot trajectory -m forward-euler,rk3,tvd-rk3 -e drag --dt 1.5 --t-end 15 --velocity \
  --title "slide 2, nonlinear: drag a = -v|v| at dt c v0 = 1.5" -o "$out/drag-ssp.png"
# Work-precision (docs/work.md): error against wall time and against force evaluations.
"$teq" plot work -e spring \
  --title "work-precision on the spring a = -x, T = 10 (the notes' methods)" -o "$out/work-spring.png"
"$teq" plot work -e damping \
  --title "work-precision on damping a = -x - v, T = 10 (the notes' methods)" -o "$out/work-damping.png"
# docs/systems.md: the cloth of docs/examples (900 degrees of freedom, Rayleigh damping),
# amplification of its slowest mode against the scaled step.
"$teq" plot amplification -m rk4,backward-euler,trapezoidal,symplectic-euler,implicit-compromise \
  -e system --stiffness docs/examples/cloth.mtx --rayleigh 0.2,0.001 \
  --title "the cloth of docs/examples: amplification of its slowest mode" -o "$out/cloth-amplification.png"
# docs/methods.md: the structural-dynamics integrators side by side (Chung & Hulbert's figures
# 1-3), out to the steps where each levels off at its rho_inf.
"$teq" plot amplification -m "newmark,generalized-alpha(rho_inf=0.5),generalized-alpha(rho_inf=0.9),hht-alpha,wbz-alpha,bathe,bdf2" \
  -e spring --dt 1e-2:1e4 \
  --title "the integrators of structural dynamics on the spring: spectral radius, damping ratio, period error" \
  -o "$out/amplification-structural.svg"
# SVG versions of two figures, for papers.
"$teq" plot amplification -m rk4,backward-euler,trapezoidal,symplectic-euler -e spring -o "$out/amplification-spring.svg"
"$teq" plot region -m symplectic-euler,trapezoidal -o "$out/region-second-order.svg"
# A scene's modes in each method's region at the frame step (docs/systems.md).
"$teq" plot region -m symplectic-euler,rk4,backward-euler,implicit-compromise -e system \
  --stiffness docs/examples/cloth.mtx --rayleigh 0.2,0.001 -o "$out/cloth-region.png"
# docs/systems.md, work against precision at scale: a 316 x 316 grid (99 856 degrees of
# freedom, written by docs/examples/grid.sh, not kept in git), five methods from symplectic
# Euler to generalized-alpha over T = 0.1 s (4.5 periods of the stiffest mode). About 3.5
# minutes on the 2-core machine; over the default budget, so --max-steps says how much.
bash docs/examples/grid.sh 316 > "$scratch/grid316.mtx"
"$teq" plot work -m symplectic-euler,rk4,trapezoidal,backward-euler,generalized-alpha -e system \
  --stiffness "$scratch/grid316.mtx" --t-end 0.1 --dt 5e-4:5e-3 --points 5 --max-steps 1e11 \
  --title "work-precision on a 316 x 316 grid (99 856 DOF), T = 0.1 s" -o "$out/work-grid.png"

# Swap the new figures in: two renames, with the old ones put back if the second fails.
chmod 755 "$out"
if [[ -e "$final" ]]; then
  old=$(mktemp -u docs/.figures-old.XXXXXX)
  mv "$final" "$old"
fi
mv "$out" "$final"
if [[ -n "$old" ]]; then rm -rf "$old"; fi
old=""
echo "figures written to $final/"

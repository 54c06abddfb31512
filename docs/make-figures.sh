#!/usr/bin/env bash
# Rebuild every figure in docs/figures/ from scratch: bash docs/make-figures.sh
# Each figure shows claims of the cs533d notes, measured by teq (see docs/figures.md).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
teq=target/release/teq
out=docs/figures
rm -rf "$out"
mkdir -p "$out"

# Slide 2: Forward Euler at its stability limit flips x0, -x0, ...; RK3 (and TVD-RK3, the
# same polynomial on linear problems) oscillate too; RK4 (even order) decays smoothly.
$teq plot trajectory -m forward-euler,rk3,tvd-rk3,rk4 -e scalar --lambda -1 --dt 2 --t-end 12 \
  --title "slide 2: x' = -x at dt = 2 (Forward Euler at its stability limit)" -o $out/monotonicity-explicit.png
# Slide 3: Backward Euler monotone at any step; the trapezoidal rule oscillates past dt |lambda| = 2.
$teq plot trajectory -m backward-euler,trapezoidal -e scalar --lambda -1 --dt 3 --t-end 15 \
  --title "slide 3: x' = -x at dt = 3 (implicit methods)" -o $out/monotonicity-implicit.png
# Slides 16, 17, 22: the spring. Forward Euler grows, RK4 and Backward Euler damp,
# symplectic Euler and the trapezoidal rule keep the amplitude.
$teq plot trajectory -m forward-euler,rk4,backward-euler,trapezoidal,symplectic-euler -e spring --dt 0.4 --periods 3 --velocity \
  --title "slides 16, 17, 22: a = -x at dt sqrt(K) = 0.4, three periods" -o $out/spring.png
# Slides 10, 22, 24, 25, 27: constant acceleration. Symplectic Euler's position is off by O(dt);
# staggering, the common explicit method and the implicit compromise are exact.
$teq plot trajectory -m forward-euler,symplectic-euler,staggered-euler,common-explicit,implicit-compromise -e constant --v0 10 --dt 0.5 --t-end 2.5 \
  --title "slides 10, 22, 24, 25: a = g at dt = 0.5" -o $out/constant.png
# Orders: the error falls as dt^p.
$teq plot convergence -m forward-euler,midpoint,rk3,rk4,symplectic-euler,staggered-euler,trapezoidal -e spring \
  --title "convergence on the spring a = -x, T = 10" -o $out/convergence-spring.png
# The standard picture of structural dynamics.
$teq plot amplification -m rk3,rk4,backward-euler,trapezoidal,symplectic-euler,newmark,implicit-compromise -e spring \
  --title "amplification on the spring: spectral radius, damping ratio, period error" -o $out/amplification-spring.png
# Slides 22, 25, 27: the (dt sqrt(K), dt D) plane of the partitioned and implicit schemes.
$teq plot region -m symplectic-euler,staggered-euler,common-explicit,backward-euler,trapezoidal,implicit-compromise \
  -o $out/region-second-order.png
# Stability regions of the Runge-Kutta methods in the complex plane.
$teq plot region -m forward-euler,midpoint,rk3,rk4,backward-euler,trapezoidal -e scalar -o $out/region-complex.png
# Slide 2, nonlinear: on drag a = -c v|v| at dt c v0 = 1.5, Forward Euler and Kutta's RK3
# change sign; TVD-RK3 (SSP coefficient 1) does not.
$teq plot trajectory -m forward-euler,rk3,tvd-rk3 -e drag --dt 1.5 --t-end 15 --velocity \
  --title "slide 2, nonlinear: drag a = -v|v| at dt c v0 = 1.5" -o $out/drag-ssp.png
# SVG versions of two figures, for papers.
$teq plot amplification -m rk4,backward-euler,trapezoidal,symplectic-euler -e spring -o $out/amplification-spring.svg
$teq plot region -m symplectic-euler,trapezoidal -o $out/region-second-order.svg
echo "figures written to $out/"

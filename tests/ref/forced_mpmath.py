# Independent 60-digit values of the forced oscillator x'' + D x' + K x = F cos(w t).
from mpmath import mp, mpf, mpc, sqrt, exp, cos, sin, re, odefun
mp.dps = 60
def exact(K, D, F, w, x0, v0, t):
    K, D, F, w, x0, v0, t = map(mpf, (K, D, F, w, x0, v0, t))
    if D == 0 and w*w == K:
        W = sqrt(K)
        x = x0*cos(W*t) + v0/W*sin(W*t) + F*t*sin(W*t)/(2*W)
        v = -x0*W*sin(W*t) + v0*cos(W*t) + F*(sin(W*t) + W*t*cos(W*t))/(2*W)
        return x, v
    den = mpc(K - w*w, D*w)
    A = F/den  # x_ss = Re(A e^{iwt})
    xs = lambda tt: re(A*exp(mpc(0, w)*tt))
    vs = lambda tt: re(A*mpc(0, w)*exp(mpc(0, w)*tt))
    disc = D*D - 4*K
    if disc == 0:
        r = -D/2
        c1 = x0 - xs(0); c2 = (v0 - vs(0)) - r*c1
        x = xs(t) + (c1 + c2*t)*exp(r*t)
        v = vs(t) + (r*(c1 + c2*t) + c2)*exp(r*t)
        return x, v
    sq = sqrt(mpc(disc))
    r1, r2 = (-D + sq)/2, (-D - sq)/2
    a, b = x0 - xs(0), v0 - vs(0)
    c2 = (b - r1*a)/(r2 - r1); c1 = a - c2
    x = xs(t) + re(c1*exp(r1*t) + c2*exp(r2*t))
    v = vs(t) + re(c1*r1*exp(r1*t) + c2*r2*exp(r2*t))
    return x, v
cases = [
  (1, 0, 1, 1.0, 1, 0), (1, 0, 1, 1 + 1e-8, 1, 0), (1, 0, 1, 1 - 1e-8, 1, 0),
  (4, 0, 0.5, 2*(1 + 1e-8), 0.2, -1), (4, 0, 0.5, 2*(1 - 1e-8), 0.2, -1), (4, 0, 0.5, 2.0, 0.2, -1),
  (1, 1e-9, 1, 1.0, 1, 0), (2, 0.3, 1, 0.5, 1, 0), (1, 3, 1, 0.7, 1, 0.5), (1, 2, 1, 1.3, -1, 2),
  (1, 0, 1, 0.5, 1, 0),
]
times = [0.3, 2.5, 10.1, 57.1]
print("// (k, d, f, omega, x0, v0, t, x, v), 60-digit mpmath (tests/ref: see the test's doc).")
for (K, D, F, w, x0, v0) in cases:
    for t in times:
        x, v = exact(K, D, F, w, x0, v0, t)
        print(f"    ({float(K)!r}, {float(D)!r}, {float(F)!r}, {float(w)!r}, {float(x0)!r}, {float(v0)!r}, {t!r}, {mp.nstr(x, 20)}, {mp.nstr(v, 20)}),")
# Cross-check the closed form against mpmath's Taylor ODE solver on three cases.
mp.dps = 30
for (K, D, F, w, x0, v0) in [cases[0], cases[1], cases[9]]:
    f = odefun(lambda t, y: [y[1], -K*y[0] - D*y[1] + F*cos(mpf(w)*t)], 0, [mpf(x0), mpf(v0)])
    y = f(mpf(2.5)); x, v = exact(K, D, F, w, x0, v0, 2.5)
    import sys; print("// odefun check", K, D, w, mp.nstr(y[0]-x, 5), mp.nstr(y[1]-v, 5), file=sys.stderr)

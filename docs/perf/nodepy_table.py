"""The nodepy computation issue 9 compares `teq table` with: real and imaginary stability
intervals and SSP coefficients of six Runge-Kutta methods (run with `python3 nodepy_table.py`)."""
import nodepy.runge_kutta_method as rk

methods = [rk.loadRKM(n) for n in ("FE", "Mid22", "Heun22", "Heun33", "SSP33", "RK44")]
for m in methods:
    real = m.real_stability_interval()
    imag = m.imaginary_stability_interval()
    ssp = m.absolute_monotonicity_radius()
    print(f"{m.name:10s} real {float(real):.4f} imag {float(imag):.4f} ssp {float(ssp):.4f}")

"""The mass effect: mass-specific work against muscle size with dist/mtu.fmu.

The fast fibre bundle (preset fibre_bundle_fast, damping d = 0.08) runs the Chapter 6
sinusoidal cycle (1 Hz, +-10 % of L0, excitation on for 46 % of the cycle from 2.6 % before
shortening) at geometric scales s = 1 ... 300 (L0 = 0.02 s m, muscle mass ~ s^3), with
`n_masses` = 0 (the massless Hill model), 1, 4 and 16 point masses. The work per unit muscle
mass W* = W / m_m of the second cycle is plotted relative to the massless model at the same
scale: the massless model is geometrically similar at every scale, so its W* does not depend
on s; with distributed mass the muscle must accelerate its own tissue, and W* falls as s
grows. One point mass sits at the prescribed end and changes nothing.

    python mass_sweep.py [OUT_DIR]     # writes OUT_DIR/mass_sweep.png (default: .)

Needs: fmpy, numpy, matplotlib, and dist/mtu.fmu (`cargo xtask dist`).
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

FMU = Path(__file__).resolve().parents[2] / "dist" / "mtu.fmu"

SCALES = [1.0, 10.0, 30.0, 60.0, 100.0, 150.0, 200.0, 300.0]
N_MASSES = [0, 1, 4, 16]
L0_ROOT = 0.02  # root optimal length of fibre_bundle_fast (m)
STRAIN, FREQUENCY, DUTY, PHASE = 0.10, 1.0, 0.46, -0.026
CYCLES = 2
H = 1e-3


def input_table(l0, stop, h=H):
    """time, excitation (square wave, two rows at each switch), mtu_length (sinusoid)."""
    t = np.arange(round(stop / h) + 1) * h
    length = l0 * (1.0 + STRAIN * np.cos(2 * math.pi * FREQUENCY * t))
    u = (np.mod(FREQUENCY * (t + 0.5 * h) - PHASE, 1.0) < DUTY).astype(float)
    rows = []
    for k in range(len(t)):
        if k > 0 and u[k] != u[k - 1]:
            rows.append((t[k], u[k - 1], length[k]))
        rows.append((t[k], u[k], length[k]))
    return np.array(rows, dtype=[("time", float), ("excitation", float), ("mtu_length", float)])


def w_star(n_masses, scale):
    """W* (J/kg) of the last cycle, and the muscle mass (kg)."""
    stop = CYCLES / FREQUENCY
    r = simulate_fmu(
        str(FMU), stop_time=stop, output_interval=H,
        start_values={"preset": "fibre_bundle_fast", "n_masses": n_masses, "scale": scale,
                      "damping": 0.08, "metabolics": False},  # metabolics off: faster
        input=input_table(L0_ROOT * scale, stop), output=["work", "muscle_mass"])
    i0 = int(np.argmin(np.abs(r["time"] - (stop - 1.0 / FREQUENCY))))
    mass = float(r["muscle_mass"][0])
    return float(r["work"][-1] - r["work"][i0]) / mass, mass


def run(out_dir="."):
    table = {n: [w_star(n, s) for s in SCALES] for n in N_MASSES}
    w = {n: np.array([x[0] for x in table[n]]) for n in N_MASSES}
    mass = np.array([x[1] for x in table[0]])
    ratio = {n: w[n] / w[0] for n in N_MASSES}

    fig, (ax, ax_w) = plt.subplots(1, 2, figsize=(11, 4.2))
    for j, n in enumerate(N_MASSES):
        style = "--" if n <= 1 else "-o"
        label = "N = 0 (massless)" if n == 0 else f"N = {n}"
        ax.plot(SCALES, ratio[n], style, color=f"C{j}", label=label)
        ax_w.plot(mass * 1e3, w[n], style, color=f"C{j}", label=label)
    ax.set_xscale("log")
    ax.set_xlabel("geometric scale s (L0 = 0.02 s m)")
    ax.set_ylabel("W* / W* of the massless model")
    ax.set_title("mass-specific work falls with size")
    ax.legend()
    ax_w.set_xscale("log")
    ax_w.set_xlabel("muscle mass (g)")
    ax_w.set_ylabel("W* (J/kg)")
    ax_w.set_title("fast fibre bundle, d = 0.08, 1 Hz, +-10 % L0")
    fig.tight_layout()
    png = Path(out_dir) / "mass_sweep.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "scales": SCALES, "muscle_mass": mass, "w_star": w, "ratio": ratio}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    print("s      m_m (kg)    " + "  ".join(f"N={n:<3d} W*/W*0" for n in N_MASSES))
    for k, s in enumerate(r["scales"]):
        print(f"{s:5.0f}  {r['muscle_mass'][k]:.3e}  "
              + "  ".join(f"{r['ratio'][n][k]:12.4f}" for n in N_MASSES))
    print(f"wrote {r['png']}")

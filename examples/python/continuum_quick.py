"""The 3D continuum muscle (dist/continuum.fmu) on its quick mesh: Chapter 5 work loops.

The moving face follows l(t) = L (1 + 0.05 sin 4 pi t) (2 Hz; L = 0.27 s m is the rest length
of scale s), with excitation 1 for 30 % of the cycle from 5 % of the cycle before shortening
(t = 0.1 ... 0.25 s in each 0.5 s cycle), backward Euler at the 0.01 s communication step
(`internal_step` 0.01 s), two cycles, the second analysed. The quick mesh is Q1-P0 elements
(`element_order` = 1) at `refinement` = 1 (150 displacement unknowns): about a tenth of a
second per cycle; the default mesh (`refinement` = 0, Q2-P1, 9009 unknowns) takes 30-40 s
per cycle. The script runs s = 1, 2.5 and 3.5 and plots the normalised work loops and W*
(trapezoidal cycle work per unit mass, as scenarios/ch5.rhai computes it).

    python continuum_quick.py [OUT_DIR]     # writes OUT_DIR/continuum_quick.png

Needs: fmpy, numpy, matplotlib, and dist/continuum.fmu (`cargo xtask dist`).
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

FMU = Path(__file__).resolve().parents[2] / "dist" / "continuum.fmu"

SCALES = [1.0, 2.5, 3.5]
PERIOD = 0.5  # s (2 Hz)
STRAIN = 0.05
ON, OFF = 0.1, 0.25  # excitation window within each cycle (s)
H = 0.01  # communication step = internal step (s)
QUICK_MESH = {"element_order": 1, "refinement": 1}


def input_table(rest_length, stop, h=H):
    t = np.arange(round(stop / h) + 1) * h
    length = rest_length * (1.0 + STRAIN * np.sin(2 * math.pi * t / PERIOD))
    phase = np.mod(t + 0.5 * h, PERIOD)  # the value held over [t, t + h)
    u = ((phase >= ON) & (phase < OFF)).astype(float)
    rows = []
    for k in range(len(t)):
        if k > 0 and u[k] != u[k - 1]:
            rows.append((t[k], u[k - 1], length[k]))
        rows.append((t[k], u[k], length[k]))
    return np.array(rows, dtype=[("time", float), ("excitation", float), ("mtu_length", float)])


def cycle(scale):
    stop = 2 * PERIOD
    rest_length = 0.27 * scale  # the calculated parameter rest_length: 0.27 s m
    r = simulate_fmu(str(FMU), stop_time=stop, output_interval=H,
                     start_values=dict(QUICK_MESH, scale=scale),
                     input=input_table(rest_length, stop),
                     output=["force", "muscle_length", "work", "mass", "rest_length",
                             "kinetic_energy", "newton_iterations"])
    assert abs(r["rest_length"][0] - rest_length) < 1e-12 * rest_length
    i0 = int(np.argmin(np.abs(r["time"] - PERIOD)))
    length, force = r["muscle_length"][i0:], r["force"][i0:]
    mass = float(r["mass"][0])
    return {
        "mass": mass,
        "rest_length": rest_length,
        "length": length,
        "force": force,
        # the cycle work by the trapezoidal rule, -closed integral of F dl (J)
        "work_trapezoid": float(-np.trapezoid(force, length)),
        # the FMU's own quadrature (backward Euler: right-endpoint rule, closes the energy account)
        "work_output": float(r["work"][-1] - r["work"][i0]),
        "peak_kinetic_energy": float(np.max(r["kinetic_energy"][i0:])),
        "newton_iterations": int(r["newton_iterations"][-1]),
    }


def run(out_dir="."):
    runs = {s: cycle(s) for s in SCALES}
    w_star = np.array([runs[s]["work_trapezoid"] / runs[s]["mass"] for s in SCALES])

    fig, (ax, ax_w) = plt.subplots(1, 2, figsize=(11, 4.2))
    for j, s in enumerate(SCALES):
        c = runs[s]
        f_max = np.max(runs[s]["force"])
        ax.plot(c["length"] / c["rest_length"], c["force"] / f_max, color=f"C{j}",
                label=f"s = {s:g} (m = {c['mass']:.3g} kg)")
    ll, ff = runs[1.0]["length"] / runs[1.0]["rest_length"], runs[1.0]["force"] / np.max(
        runs[1.0]["force"])
    for k in range(3, len(ll) - 1, 8):
        ax.annotate("", xy=(ll[k + 1], ff[k + 1]), xytext=(ll[k], ff[k]),
                    arrowprops=dict(arrowstyle="-|>", color="C0", lw=1.2))
    ax.set_xlabel("muscle length / rest length")
    ax.set_ylabel("force / peak force of the cycle")
    ax.set_title("continuum.fmu, quick mesh: second cycle (counter-clockwise)")
    ax.legend(fontsize=8)
    ax_w.plot(SCALES, w_star / w_star[0], "o-")
    ax_w.set_xlabel("geometric scale s")
    ax_w.set_ylabel("W* / W* at s = 1")
    ax_w.set_title(f"W* at s = 1: {w_star[0]:.3f} J/kg")
    fig.tight_layout()
    png = Path(out_dir) / "continuum_quick.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "scales": SCALES, "w_star": w_star, "runs": runs}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    for s, ws in zip(r["scales"], r["w_star"]):
        c = r["runs"][s]
        print(f"s = {s:g}: mass {c['mass']:.4g} kg, W* = {ws:.4f} J/kg "
              f"(FMU work output: {c['work_output'] / c['mass']:.4f} J/kg), "
              f"{c['newton_iterations']} Newton iterations")
    print(f"wrote {r['png']}")

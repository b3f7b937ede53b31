"""Metabolic cost and efficiency of a work loop under the six cost models of dist/mtu.fmu.

A fast and a slow fibre bundle (presets fibre_bundle_fast and fibre_bundle_slow, 16 point
masses, s = 1) run the Chapter 6 sinusoidal cycle: L(t) = L0 (1 + 0.1 cos 2 pi t), excitation
on for 46 % of the 1 Hz cycle from 2.6 % of the cycle before shortening. For the last of three
cycles the script takes the net work W (output `work`) and, for each cost model m, the
metabolic energy E_m (output `metabolic_energy_<m>`, the integral of E = H + Wdot) and E_abs
(`metabolic_energy_abs_<m>`, the integral of H + |Wdot|), and plots the efficiencies W / E.

    python efficiency.py [OUT_DIR]     # writes OUT_DIR/efficiency.png (default: .)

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

COST_MODELS = ["b04", "h06", "lw05", "ma97", "u03", "u10"]
LABELS = {"b04": "B04 Bhargava", "h06": "H06 Houdijk", "lw05": "LW05 Lichtwark",
          "ma97": "MA97 Minetti", "u03": "U03 Umberger", "u10": "U10 Umberger"}
PRESETS = ["fibre_bundle_fast", "fibre_bundle_slow"]
L0 = 0.02  # root optimal length of both fibre-bundle presets (m)
STRAIN, FREQUENCY, DUTY, PHASE = 0.10, 1.0, 0.46, -0.026
CYCLES = 3
H = 1e-3


def input_table(stop, h=H):
    """time, excitation (square wave, two rows at each switch), mtu_length (sinusoid)."""
    t = np.arange(round(stop / h) + 1) * h
    length = L0 * (1.0 + STRAIN * np.cos(2 * math.pi * FREQUENCY * t))
    u = (np.mod(FREQUENCY * (t + 0.5 * h) - PHASE, 1.0) < DUTY).astype(float)
    rows = []
    for k in range(len(t)):
        if k > 0 and u[k] != u[k - 1]:
            rows.append((t[k], u[k - 1], length[k]))
        rows.append((t[k], u[k], length[k]))
    return np.array(rows, dtype=[("time", float), ("excitation", float), ("mtu_length", float)])


def one_cycle(preset):
    """Net work, metabolic energies and heat of the last cycle for one preset."""
    stop = CYCLES / FREQUENCY
    outputs = ["work", "muscle_mass"]
    for m in COST_MODELS:
        outputs += [f"metabolic_energy_{m}", f"metabolic_energy_abs_{m}", f"heat_rate_{m}"]
    r = simulate_fmu(str(FMU), stop_time=stop, output_interval=H,
                     start_values={"preset": preset, "n_masses": 16, "metabolics": True},
                     input=input_table(stop), output=outputs)
    i0 = int(np.argmin(np.abs(r["time"] - (stop - 1.0 / FREQUENCY))))

    def delta(name):
        return float(r[name][-1] - r[name][i0])

    out = {"work": delta("work"), "muscle_mass": float(r["muscle_mass"][0]), "models": {}}
    for m in COST_MODELS:
        e, e_abs = delta(f"metabolic_energy_{m}"), delta(f"metabolic_energy_abs_{m}")
        heat = float(np.trapezoid(r[f"heat_rate_{m}"][i0:], r["time"][i0:]))  # J
        out["models"][m] = {"E": e, "E_abs": e_abs, "heat": heat,
                            "efficiency": out["work"] / e, "efficiency_abs": out["work"] / e_abs}
    return out


def run(out_dir="."):
    results = {p: one_cycle(p) for p in PRESETS}

    fig, ax = plt.subplots(figsize=(9, 4.2))
    x = np.arange(len(COST_MODELS))
    width = 0.2
    for j, p in enumerate(PRESETS):
        res = results[p]["models"]
        eff = [res[m]["efficiency"] for m in COST_MODELS]
        eff_abs = [res[m]["efficiency_abs"] for m in COST_MODELS]
        ax.bar(x + (2 * j - 1.5) * width, eff, width, color=f"C{j}",
               label=f"{p}: W / E")
        ax.bar(x + (2 * j - 0.5) * width, eff_abs, width, color=f"C{j}", alpha=0.45,
               label=f"{p}: W / E_abs")
    ax.set_xticks(x, [LABELS[m] for m in COST_MODELS], rotation=15)
    ax.set_ylabel("efficiency over the last cycle")
    ax.set_ylim(0, 1)
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set_title("Chapter 6 cycle (1 Hz, +-10 % L0, duty 0.46), N = 16, s = 1")
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    png = Path(out_dir) / "efficiency.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "results": results}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    for p, res in r["results"].items():
        print(f"{p}: W = {res['work']:.4g} J, W* = {res['work'] / res['muscle_mass']:.2f} J/kg")
        for m, d in res["models"].items():
            print(f"  {m:5s} E = {d['E']:.4g} J  E_abs = {d['E_abs']:.4g} J  "
                  f"W/E = {d['efficiency']:.3f}  W/E_abs = {d['efficiency_abs']:.3f}")
    print(f"wrote {r['png']}")

"""A Chapter 4 style work loop of the rat plantaris with dist/mtu.fmu in fmpy.

The muscle-tendon unit's length is prescribed, L(t) = L0 (1 + A cos 2 pi f t) (so shortening
starts at t = 0), and it is stimulated with a square wave of duty D that switches on 25 ms
(5 % of the cycle) before shortening starts: the in situ protocol of thesis Chapter 4
(rat plantaris, 16 point masses, 2 Hz, A = 5 %, D = 0.4). The script runs three cycles, reads
force, work and the metabolic outputs, and plots the work loops (force against length) and
the time traces.

    python work_loop.py [OUT_DIR]      # writes OUT_DIR/work_loop.png (default: .)

Needs: fmpy, numpy, matplotlib, and dist/mtu.fmu (`cargo xtask dist`).
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

# Where `cargo xtask dist` puts the FMU; change this when you copy the script.
FMU = Path(__file__).resolve().parents[2] / "dist" / "mtu.fmu"

L0 = 0.0403  # optimal length of the rat plantaris preset (m): the loop is centred on it
STRAIN = 0.05  # length amplitude A, fraction of L0
FREQUENCY = 2.0  # cycle frequency f (Hz)
DUTY = 0.4  # fraction of the cycle with excitation on
PHASE = -0.05  # onset, as a fraction of the cycle, relative to the start of shortening
CYCLES = 3
H = 1e-3  # communication step (s)
COST_MODELS = ["b04", "h06", "lw05", "ma97", "u03", "u10"]


def input_table(stop, h=H):
    """The inputs as a structured array with a 'time' column and one column per input.

    fmpy interpolates the table linearly between rows and applies the value *after* an event
    at a repeated time, so every excitation switch gets two rows at the same time (old value,
    new value): the square wave switches exactly on the communication grid."""
    t = np.arange(round(stop / h) + 1) * h
    length = L0 * (1.0 + STRAIN * np.cos(2 * math.pi * FREQUENCY * t))
    # value held over [t_k, t_k + h): the square wave at the middle of the step
    u = (np.mod(FREQUENCY * (t + 0.5 * h) - PHASE, 1.0) < DUTY).astype(float)
    rows = []
    for k in range(len(t)):
        if k > 0 and u[k] != u[k - 1]:
            rows.append((t[k], u[k - 1], length[k]))
        rows.append((t[k], u[k], length[k]))
    return np.array(rows, dtype=[("time", float), ("excitation", float), ("mtu_length", float)])


def run(out_dir="."):
    stop = CYCLES / FREQUENCY
    outputs = ["force", "work", "muscle_length", "activation", "excitation", "muscle_mass"]
    outputs += [f"metabolic_energy_{m}" for m in COST_MODELS]
    result = simulate_fmu(
        str(FMU),
        start_time=0.0,
        stop_time=stop,
        output_interval=H,
        start_values={"preset": "rat_plantaris", "n_masses": 16},
        input=input_table(stop),
        output=outputs,
    )
    t = result["time"]
    mass = result["muscle_mass"][0]  # a calculated parameter: constant

    # the last cycle, [stop - T, stop]
    i0 = int(np.argmin(np.abs(t - (stop - 1.0 / FREQUENCY))))
    last = slice(i0, None)
    work = result["work"][-1] - result["work"][i0]  # net work on the load over the cycle (J)
    metabolic = {m: result[f"metabolic_energy_{m}"][-1] - result[f"metabolic_energy_{m}"][i0]
                 for m in COST_MODELS}

    fig, (ax_loop, ax_t) = plt.subplots(1, 2, figsize=(11, 4.4))
    for c in range(CYCLES):
        k0 = int(round(c / FREQUENCY / H))
        sl = slice(k0, k0 + int(round(1 / FREQUENCY / H)) + 1)
        style = dict(color="C0", lw=2.0) if c == CYCLES - 1 else dict(color="0.7", lw=1.0)
        ax_loop.plot(1e3 * result["muscle_length"][sl], result["force"][sl],
                     label=f"cycle {c + 1}", **style)
    # direction arrows along the last loop
    ll, ff = 1e3 * result["muscle_length"][last], result["force"][last]
    for k in range(40, len(ll) - 1, 100):
        ax_loop.annotate("", xy=(ll[k + 1], ff[k + 1]), xytext=(ll[k], ff[k]),
                         arrowprops=dict(arrowstyle="-|>", color="C0", lw=1.5))
    ax_loop.set_xlabel("muscle length (mm)")
    ax_loop.set_ylabel("force (N)")
    ax_loop.set_title(f"work loop: W = {1e3 * work:.2f} mJ per cycle, "
                      f"W* = {work / mass:.1f} J/kg\n(counter-clockwise = net positive work)")
    ax_loop.legend(loc="upper left")

    ax_t.plot(t, result["force"], label="force (N)")
    ax_t.plot(t, result["activation"] * max(result["force"]), label="activation (scaled)")
    ax_t.plot(t, result["excitation"] * max(result["force"]), ":", label="excitation (scaled)")
    ax_r = ax_t.twinx()
    ax_r.plot(t, 1e3 * result["muscle_length"], color="C3", label="muscle length (mm)")
    ax_r.set_ylabel("muscle length (mm)", color="C3")
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("force (N)")
    ax_t.set_title("rat plantaris, N = 16, 2 Hz, +-5 % L0, duty 0.4")
    handles = ax_t.get_legend_handles_labels()[0] + ax_r.get_legend_handles_labels()[0]
    ax_t.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4,
                fontsize=8, frameon=False)
    fig.tight_layout()
    png = Path(out_dir) / "work_loop.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)

    return {
        "png": png,
        "muscle_mass": mass,
        "work_per_cycle": work,
        "w_star": work / mass,  # J/kg
        "p_star": work * FREQUENCY / mass,  # W/kg
        "peak_force": float(np.max(result["force"])),
        "metabolic_energy_per_cycle": metabolic,
        "loop_length": result["muscle_length"][last],
        "loop_force": result["force"][last],
    }


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(f"muscle mass {r['muscle_mass']:.4g} kg, peak force {r['peak_force']:.3f} N")
    print(f"last cycle: W = {r['work_per_cycle']:.5g} J, W* = {r['w_star']:.2f} J/kg, "
          f"P* = {r['p_star']:.2f} W/kg")
    for m, e in r["metabolic_energy_per_cycle"].items():
        print(f"  metabolic energy {m}: {e:.4g} J (efficiency {r['work_per_cycle'] / e:.3f})")
    print(f"wrote {r['png']}")

"""Coupling dist/mtu.fmu with dist/oscillator.fmu in fmpy: the Chapter 3 control condition.

The root fast fibre bundle (massless model, `n_masses` = 0) pulls on the Table 2.3 damped
oscillator (`use_scaling` with c1, c2, c3, f_d): mtu.force -> osc.force and
osc.position -> mtu.mtu_length, Jacobi coupling with a fixed 1 ms communication step (both
FMUs step from t with the other's outputs at t). The excitation is a 1 Hz square wave with the
Table 2.3 duty cycle (0.528821), switched on the 1 ms grid. The script drives the two FMUs
with fmpy's low-level `FMU2Slave` (simulate_fmu runs one FMU only), prints the
mass-specific power P* = W f / m_m of every cycle and plots the last cycle's work loop.

    python coupled_oscillator.py [OUT_DIR]   # writes OUT_DIR/coupled_oscillator.png

Needs: fmpy, numpy, matplotlib, and dist/mtu.fmu, dist/oscillator.fmu (`cargo xtask dist`).
"""

import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

DIST = Path(__file__).resolve().parents[2] / "dist"

H = 1e-3  # communication (macro) step (s)
STOP = 5.0  # five 1 s cycles
FREQUENCY = 1.0
DUTY = 0.528821  # Table 2.3

MTU_START = {"preset": "fibre_bundle_fast", "n_masses": 0}
OSC_START = {  # Table 2.3 oscillator for the root fast fibre bundle
    "use_scaling": True, "scale": 1.0, "c1": 1.0941, "c2": 0.789365, "c3": 1.30615,
    "f_d": 0.859938, "optimal_length": 0.02, "max_isometric_force": 0.007068583470577035,
    "initial_position": 0.02,
}


class Component:
    """One FMU instance: unpacked, instantiated, value references by name."""

    def __init__(self, path, name):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)

    def set(self, name, value):
        v = self.vars[name]  # a KeyError here means the FMU has no such variable
        setter = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
                  "Boolean": self.fmu.setBoolean, "String": self.fmu.setString}[v.type]
        setter([v.valueReference], [value])

    def get(self, name):
        return self.fmu.getReal([self.vars[name].valueReference])[0]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def excitation(t):
    """The square wave held over [t, t + H): its value at the middle of the step."""
    return 1.0 if (FREQUENCY * (t + 0.5 * H)) % 1.0 < DUTY else 0.0


def run(out_dir="."):
    mtu = Component(DIST / "mtu.fmu", "mtu")
    osc = Component(DIST / "oscillator.fmu", "osc")
    for name, value in MTU_START.items():
        mtu.set(name, value)
    for name, value in OSC_START.items():
        osc.set(name, value)

    # Initialization: the oscillator's initial position is the muscle's initial length.
    osc.fmu.enterInitializationMode()
    osc.fmu.exitInitializationMode()
    mtu.fmu.enterInitializationMode()
    mtu.set("mtu_length", osc.get("position"))
    mtu.set("excitation", excitation(0.0))
    mtu.fmu.exitInitializationMode()
    muscle_mass = mtu.get("muscle_mass")

    n = round(STOP / H)
    rows = []
    for k in range(n + 1):
        t = k * H  # not t += H: no drift of the communication times
        force, position = mtu.get("force"), osc.get("position")
        rows.append((t, force, position, osc.get("velocity"), mtu.get("work"),
                     mtu.get("activation")))
        if k == n:
            break
        # Jacobi: both FMUs see the other's outputs at t
        osc.set("force", force)
        mtu.set("mtu_length", position)
        mtu.set("excitation", excitation(t))
        mtu.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        osc.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
    mtu.close()
    osc.close()
    t, force, position, velocity, work, activation = np.array(rows).T

    per_cycle = round(1.0 / FREQUENCY / H)
    p_star = np.array([(work[(c + 1) * per_cycle] - work[c * per_cycle]) * FREQUENCY / muscle_mass
                       for c in range(round(STOP * FREQUENCY))])

    last = slice(n - per_cycle, n + 1)
    fig, (ax_loop, ax_t) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax_loop.plot(1e3 * position[last], 1e3 * force[last], color="C0", lw=2)
    ll, ff = 1e3 * position[last], 1e3 * force[last]
    for k in range(50, len(ll) - 1, 150):
        ax_loop.annotate("", xy=(ll[k + 1], ff[k + 1]), xytext=(ll[k], ff[k]),
                         arrowprops=dict(arrowstyle="-|>", color="C0", lw=1.5))
    ax_loop.set_xlabel("muscle length = oscillator position (mm)")
    ax_loop.set_ylabel("force (mN)")
    ax_loop.set_title(f"last cycle: P* = {p_star[-1]:.2f} W/kg (counter-clockwise)")
    ax_t.plot(t, 1e3 * position, label="position (mm)")
    ax_t.plot(t, 1e3 * force, label="force (mN)")
    ax_t.plot(t, 10 * activation, label="activation x 10")
    ax_t.set_xlabel("time (s)")
    ax_t.set_title("mtu.fmu + oscillator.fmu, Jacobi, 1 ms (Chapter 3 control)")
    ax_t.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=8,
                frameon=False)
    fig.tight_layout()
    png = Path(out_dir) / "coupled_oscillator.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "p_star": p_star, "muscle_mass": muscle_mass, "time": t,
            "force": force, "position": position, "velocity": velocity, "work": work,
            "loop_length": position[last], "loop_force": force[last]}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(f"muscle mass {r['muscle_mass']:.4g} kg")
    print("P* per cycle (W/kg): " + ", ".join(f"{p:.4f}" for p in r["p_star"]))
    print(f"wrote {r['png']}")

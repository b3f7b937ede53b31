"""The same Chapter 3 coupling through the SSP file dist/chapter3_control.ssp in libcosim.

`cargo xtask dist` packs ssp/chapter3_control/ (SystemStructure.ssd: the two components with
their parameter sets, the connections mtu.force -> osc.force and osc.position ->
mtu.mtu_length, a 1 ms fixed step in the OSP annotation) and the two FMUs into
dist/chapter3_control.ssp. libcosim (the `libcosimpy` package) loads it, and the excitation,
the system's one free input, comes from the libcosim scenario shipped inside the SSP
(resources/excitation_scenario.json: override events on mtu.excitation). The script steps the
system for five cycles, samples mtu.work every step and prints P* per cycle; the result
equals coupled_oscillator.py (fmpy, Jacobi) to about 1e-10.

    python coupled_ssp_libcosim.py [OUT_DIR]  # writes OUT_DIR/coupled_ssp_libcosim.png

Needs: libcosimpy, numpy, matplotlib, and dist/chapter3_control.ssp (`cargo xtask dist`).
"""

import sys
import tempfile
import zipfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

SSP = Path(__file__).resolve().parents[2] / "dist" / "chapter3_control.ssp"
STOP = 5.0  # s
H = 1e-3  # the SSD's fixed step (osp:FixedStepAlgorithm baseStepSize)


def run(out_dir="."):
    # The FMUs log every call at debug level; libcosim would print them all.
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(str(SSP))
    idx = {n: ex.slave_index_from_instance_name(n) for n in ("mtu", "osc")}
    vr = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
          for n, i in idx.items()}

    # the excitation scenario shipped in the SSP
    with tempfile.TemporaryDirectory() as tmp:
        scenario = Path(tmp) / "excitation_scenario.json"
        with zipfile.ZipFile(SSP) as z:
            scenario.write_bytes(z.read("resources/excitation_scenario.json"))
        manipulator = CosimManipulator.create_scenario_manager()
        ex.add_manipulator(manipulator)
        ex.load_scenario(manipulator, str(scenario))
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)

    def real(comp, name):
        return observer.last_real_values(idx[comp], [vr[comp][name]])[0]

    rows = [(0.0, 0.0, 0.0, 0.02)]  # t = 0: no work yet; the oscillator starts at 0.02 m
    for _ in range(round(STOP / H)):
        if not ex.step(1):
            raise RuntimeError(f"libcosim step failed after t = {rows[-1][0]} s")
        rows.append((ex.status().current_time * 1e-9, real("mtu", "work"),
                     real("mtu", "force"), real("osc", "position")))
    t, work, force, position = np.array(rows).T
    muscle_mass = real("mtu", "muscle_mass")  # a calculated parameter of mtu.fmu (kg)
    per_cycle = round(1.0 / H)
    p_star = np.array([(work[(c + 1) * per_cycle] - work[c * per_cycle]) / muscle_mass
                       for c in range(round(STOP))])

    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    last = slice(len(t) - per_cycle - 1, None)
    ax.plot(1e3 * position[last], 1e3 * force[last], lw=2)
    ax.set_xlabel("osc.position (mm)")
    ax.set_ylabel("mtu.force (mN)")
    ax.set_title(f"libcosim, SSP: last cycle P* = {p_star[-1]:.2f} W/kg")
    fig.tight_layout()
    png = Path(out_dir) / "coupled_ssp_libcosim.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "p_star": p_star, "muscle_mass": muscle_mass, "time": t, "work": work,
            "loop_length": position[last], "loop_force": force[last]}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    print("P* per cycle (W/kg): " + ", ".join(f"{p:.4f}" for p in r["p_star"]))
    print(f"wrote {r['png']}")

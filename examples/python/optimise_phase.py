"""FMU state save/restore in an optimisation loop: the stimulation phase that maximises work.

The rat plantaris work loop of work_loop.py (2 Hz, +-5 % L0, duty 0.4) with the onset of
stimulation as the free variable. Every candidate shares the same start: one passive cycle
(excitation 0) from t = 0. That prefix is simulated once; `fmi2GetFMUstate` saves the state at
its end, and each candidate restores it (`fmi2SetFMUstate`) and runs two stimulated cycles,
scoring the net work of the last one. The state is also serialized to bytes
(`fmi2SerializeFMUstate`), as an optimiser that runs candidates in other processes would
send it, and a second instance restored from those bytes gives the same work bit for bit.

    python optimise_phase.py [OUT_DIR]     # writes OUT_DIR/optimise_phase.png

Needs: fmpy, numpy, matplotlib, and dist/mtu.fmu (`cargo xtask dist`).
"""

import math
import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

FMU = Path(__file__).resolve().parents[2] / "dist" / "mtu.fmu"

L0, STRAIN, FREQUENCY, DUTY = 0.0403, 0.05, 2.0, 0.4
T = 1.0 / FREQUENCY
H = 1e-3
PHASES = np.linspace(-0.30, 0.10, 17)  # onset relative to the start of shortening (cycles)


def length(t):
    return L0 * (1.0 + STRAIN * math.cos(2 * math.pi * FREQUENCY * t))


def new_instance(md, unzipdir, name):
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    fmu.setString([vr["preset"]], ["rat_plantaris"])
    fmu.setBoolean([vr["metabolics"]], [False])  # not needed here: a third faster
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["mtu_length"]], [length(0.0)])
    fmu.exitInitializationMode()
    return fmu, vr


def advance(fmu, vr, t0, t1, phase):
    """Steps from t0 to t1 with the square wave of `phase` (None: excitation off)."""
    for k in range(round(t0 / H), round(t1 / H)):
        t = k * H
        on = phase is not None and (FREQUENCY * (t + 0.5 * H) - phase) % 1.0 < DUTY
        fmu.setReal([vr["excitation"], vr["mtu_length"]], [1.0 if on else 0.0, length(t)])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)


def score(fmu, vr, phase):
    """Net work (J) of the second stimulated cycle, from the state at t = T."""
    advance(fmu, vr, T, 2 * T, phase)
    w0 = fmu.getReal([vr["work"]])[0]
    advance(fmu, vr, 2 * T, 3 * T, phase)
    return fmu.getReal([vr["work"]])[0] - w0


def run(out_dir="."):
    md = read_model_description(str(FMU))
    unzipdir = extract(str(FMU))
    try:
        fmu, vr = new_instance(md, unzipdir, "optimiser")
        advance(fmu, vr, 0.0, T, None)  # the shared passive prefix, once
        prefix = fmu.getFMUstate()
        work = []
        for phase in PHASES:
            fmu.setFMUstate(prefix)  # back to t = T: time, state and inputs
            work.append(score(fmu, vr, phase))
        work = np.array(work)
        best = int(np.argmax(work))
        mass = fmu.getReal([vr["muscle_mass"]])[0]

        # The same best candidate in a second instance, from the serialized bytes only
        blob = fmu.serializeFMUstate(prefix)
        other, vr2 = new_instance(md, unzipdir, "worker")
        other.setFMUstate(other.deSerializeFMUstate(blob))
        work_from_bytes = score(other, vr2, PHASES[best])
        # and from scratch (prefix simulated again)
        fresh, vr3 = new_instance(md, unzipdir, "fresh")
        advance(fresh, vr3, 0.0, T, None)
        work_fresh = score(fresh, vr3, PHASES[best])
        fmu.freeFMUstate(prefix)
        for f in (fmu, other, fresh):
            f.terminate()
            f.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.plot(100 * PHASES, work / mass, "o-")
    ax.plot(100 * PHASES[best], work[best] / mass, "r*", ms=14,
            label=f"best: onset {100 * PHASES[best]:+.1f} % of the cycle")
    ax.axvline(-5.0, color="0.6", ls=":", label="Chapter 4 protocol (-5 %)")
    ax.set_xlabel("stimulation onset relative to the start of shortening (% of cycle)")
    ax.set_ylabel("W* of the second stimulated cycle (J/kg)")
    ax.set_title("rat plantaris, 2 Hz, duty 0.4: candidates from one saved state")
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = Path(out_dir) / "optimise_phase.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "phases": PHASES, "work": work, "best_phase": float(PHASES[best]),
            "best_work": float(work[best]), "work_from_bytes": work_from_bytes,
            "work_fresh": work_fresh, "muscle_mass": mass}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    for p, w in zip(r["phases"], r["work"]):
        print(f"onset {100 * p:+6.1f} %: W* = {w / r['muscle_mass']:.3f} J/kg")
    print(f"best onset {100 * r['best_phase']:+.1f} %: W = {r['best_work']:.6g} J; "
          f"from the serialized state {r['work_from_bytes']:.6g} J, "
          f"from scratch {r['work_fresh']:.6g} J")
    print(f"wrote {r['png']}")

#!/usr/bin/env python3
"""Side-by-side benchmark of one work-loop task (issue 7), run on demand, not in CI.

    .venv/bin/python benches/side_by_side.py [--reps N] [--strain S] [--json OUT]

(`.venv` is the one `bash tests/run_all.sh` creates from tests/python/requirements.txt,
which pins opensim==4.6 and fmpy.)

The task: a rigid-tendon Hill muscle with the rat plantaris parameters of Chapter 4
(l0 = 0.0403 m, F0 = 4.89 N, v0 = 5 l0/s, tau_act = 0.033 s, beta = 0.6), length prescribed
as l(t) = l0 (1 + S cos(2 pi 2 t)) (S = 0.1), square-wave excitation 0/1 at 2 Hz with duty
0.4 starting 25 ms before shortening, a(0) = 0, 10 cycles (5 s), integration error
tolerance 1e-6, the net work of each cycle computed along the way. Timed, best of N:

(a) our library: `crates/muscle/examples/workloop_bench.rs` (massless root model, Radau IIA,
    stops at every excitation switch; it reports its own wall time, model set-up excluded);
(b) our FMU through the Rust master `musclesim` (a scenario script, 5 ms macro steps,
    input derivatives of order 2; see `run_fmu_rust_master`), when `dist/mtu.fmu` exists;
(c) our FMU through fmpy (`FMU2Slave`, a Python master loop at a 5 ms communication step,
    exact input derivatives; see `run_fmu_fmpy`), when `dist/mtu.fmu` exists;
(d) OpenSim 4.6 `RigidTendonMuscle` and `Millard2012EquilibriumMuscle` (rigid tendon),
    on a slider coordinate with a prescribed `Sine` function, the excitation from a
    `PrescribedController` with a `PiecewiseConstantFunction`, the work from an integrating
    `ActuatorPowerProbe`, `Manager.integrate` to each cycle end (set-up and
    `Manager.initialize` excluded from the time; state storage, trajectory recording and
    analyses off), with each of OpenSim's error-controlled integrators at accuracy 1e-6;
    the fastest is reported. Step counts come from one extra run with storage on.

The muscles are not the same model (OpenSim's curves and activation dynamics differ from
ours; `RigidTendonMuscle` has no activation dynamics at all), so the work per cycle is
printed only as a sanity check of the task, not as a validation.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

L0 = 0.0403  # m
F0 = 4.89  # N
VMAX = 5.0  # l0/s
TAU_ACT = 0.033  # s
BETA = 0.6
FREQ = 2.0  # Hz
DUTY = 0.4
ONSET = -0.05  # fraction of the cycle
CYCLES = 10
ACCURACY = 1e-6
TENDON_SLACK = 1e-3  # m, rigid tendon (only shifts the path length)


def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os

    return f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}, {platform.system()} {platform.release()}"


def switch_times(t_end: float) -> list[tuple[float, float]]:
    """(time, value) points of the square wave on [0, t_end], right-continuous."""
    period = 1.0 / FREQ
    pts = []
    k = 0
    while True:
        on = (k + ONSET) * period
        off = on + DUTY * period
        if on > t_end:
            break
        pts.append((max(on, 0.0), 1.0))
        if off <= t_end:
            pts.append((off, 0.0))
        k += 1
    return pts


# ------------------------------------------------------------------------------------
# (a) our library
# ------------------------------------------------------------------------------------


def run_ours(strain: float, reps: int) -> dict:
    cargo = shutil.which("cargo")
    if cargo is None:
        return {"skipped": "cargo not found"}
    subprocess.run(
        [cargo, "build", "--release", "-q", "-p", "muscle", "--example", "workloop_bench"],
        cwd=ROOT, check=True,
    )
    out = subprocess.run(
        [cargo, "run", "--release", "-q", "-p", "muscle", "--example", "workloop_bench", "--",
         repr(strain), str(reps)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    kv = dict(item.split("=", 1) for item in out.split())
    return {
        "wall_s": float(kv["wall_s"]),
        "steps": int(kv["steps"]),
        "work_first_J": float(kv["work_first_J"]),
        "work_last_J": float(kv["work_last_J"]),
    }


# ------------------------------------------------------------------------------------
# (b), (c) our FMU
# ------------------------------------------------------------------------------------


MASTER_SCRIPT = """
let f = fmu("dist/mtu.fmu");
let s = system();
s.add("mtu", f, #{ n_masses: 0, metabolics: false });
s.square("u", #{ frequency: FREQ, duty: DUTY, amplitude: 1.0, phase: ONSET });
s.sine("len", #{ frequency: FREQ, amplitude: STRAIN * L0, offset: L0, phase: 0.25 });
s.connect("u", "mtu.excitation");
s.connect("len", "mtu.mtu_length");
s.step(STEP);
s.input_order(2);
let best = 1e9; let best_do = 1e9; let w = [];
for i in 0..REPS {
  let t1 = now_seconds();
  let r = s.simulate(T_END, ["mtu.work"]);
  let wall = now_seconds() - t1;
  if wall < best { best = wall; }
  if r.stats.do_step_seconds < best_do { best_do = r.stats.do_step_seconds; }
  w = r.get("mtu.work");
}
let n = w.len() - 1;
print(`wall_s=${best} do_step_s=${best_do} macro_steps=${n} work_first_J=${w[n / CYCLES] - w[0]} work_last_J=${w[n] - w[n - n / CYCLES]}`);
"""


def run_fmu_rust_master(strain: float, reps: int, step: float = 5e-3) -> dict:
    """Our FMU (dist/mtu.fmu) through the Rust master `musclesim`: a scenario script
    (written to a temporary directory) with a `square` excitation and a `sine` length
    signal, macro step `step` (a divisor of 25 ms, so the master's event-aligned steps hit
    every switch), input derivatives up to order 2, `n_masses = 0`, `metabolics = false`.
    The time of `simulate` includes instantiation and initialization (the master offers no
    way to time the stepping alone); the time spent inside `fmi2DoStep` is reported
    beside it."""
    import tempfile

    fmu = ROOT / "dist" / "mtu.fmu"
    if not fmu.exists():
        return {"skipped": "dist/mtu.fmu does not exist (run cargo xtask dist)"}
    if not (ROOT / "crates" / "musclesim" / "Cargo.toml").exists():
        return {"skipped": "the musclesim master is not in the workspace"}
    cargo = shutil.which("cargo")
    if cargo is None:
        return {"skipped": "cargo not found"}
    subprocess.run([cargo, "build", "--release", "-q", "-p", "musclesim"], cwd=ROOT, check=True)
    script = MASTER_SCRIPT
    for key, value in [("T_END", CYCLES / FREQ), ("STRAIN", strain), ("STEP", step),
                       ("FREQ", FREQ), ("DUTY", DUTY), ("ONSET", ONSET), ("L0", L0)]:
        script = script.replace(key, repr(float(value)))
    script = script.replace("REPS", str(reps)).replace("CYCLES", str(CYCLES))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "workloop_bench.rhai"
        path.write_text(script)
        out = subprocess.run(
            [cargo, "run", "--release", "-q", "-p", "musclesim", "--", "run", str(path),
             "--out", str(Path(tmp) / "out"), "--jobs", "1"],
            cwd=ROOT, check=True, capture_output=True, text=True,
        ).stdout
    line = next(ln for ln in out.splitlines() if ln.startswith("wall_s="))
    kv = {k: float(v) for k, v in (item.split("=", 1) for item in line.split())}
    return {"wall_s": kv["wall_s"], "do_step_s": kv["do_step_s"],
            "communication_step_s": step, "steps": int(kv["macro_steps"]),
            "work_first_J": kv["work_first_J"], "work_last_J": kv["work_last_J"]}


def fmu_motion(strain: float, t: float) -> tuple[float, float, float]:
    """The prescribed length and its first two time derivatives."""
    w = 2.0 * math.pi * FREQ
    c, s_ = math.cos(w * t), math.sin(w * t)
    return L0 * (1.0 + strain * c), -L0 * strain * w * s_, -L0 * strain * w * w * c


def excitation_at(t: float) -> float:
    """Square wave, right-continuous (the value held over the step that starts at t)."""
    x = (FREQ * t - ONSET) % 1.0
    return 1.0 if x < DUTY - 1e-9 or x > 1.0 - 1e-9 else 0.0


def run_fmu_fmpy(strain: float, reps: int, step: float = 5e-3) -> dict:
    """Our FMU (dist/mtu.fmu) through fmpy's FMI 2.0 wrapper (`fmpy.fmi2.FMU2Slave`), with
    a Python master loop: communication step `step` (a divisor of 25 ms, so every
    excitation switch is a communication point), `mtu_length` with its exact first and
    second derivatives (`fmi2SetRealInputDerivatives`), `excitation` held over each step;
    `n_masses = 0` (the root model) and `metabolics = false`, like (a). Instantiation and
    initialization are outside the timed region; `work` is read at every cycle end."""
    fmu = ROOT / "dist" / "mtu.fmu"
    if not fmu.exists():
        return {"skipped": "dist/mtu.fmu does not exist (run cargo xtask dist)"}
    try:
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
    except ImportError as e:
        return {"skipped": f"fmpy not importable: {e}"}
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(str(fmu))
    t_end = CYCLES / FREQ
    n_steps = int(round(t_end / step))
    per_cycle = int(round(1.0 / FREQ / step))
    best, works = math.inf, []
    try:
        for _ in range(reps):
            slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                              modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName="bench")
            slave.instantiate()
            slave.setupExperiment(startTime=0.0, stopTime=t_end)
            slave.enterInitializationMode()
            slave.setInteger([vr["n_masses"]], [0])
            slave.setBoolean([vr["metabolics"]], [False])
            x, v, a = fmu_motion(strain, 0.0)
            slave.setReal([vr["mtu_length"], vr["excitation"]], [x, excitation_at(0.0)])
            slave.exitInitializationMode()
            works, w_prev = [], 0.0
            t0 = time.perf_counter()
            for k in range(n_steps):
                t = k * step
                x, v, a = fmu_motion(strain, t)
                slave.setReal([vr["mtu_length"], vr["excitation"]], [x, excitation_at(t)])
                slave.setRealInputDerivatives([vr["mtu_length"]], [1], [v])
                slave.setRealInputDerivatives([vr["mtu_length"]], [2], [a])
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                if (k + 1) % per_cycle == 0:
                    w = slave.getReal([vr["work"]])[0]
                    works.append(w - w_prev)
                    w_prev = w
            best = min(best, time.perf_counter() - t0)
            slave.terminate()
            slave.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    return {"wall_s": best, "communication_step_s": step, "steps": n_steps,
            "work_first_J": works[0], "work_last_J": works[-1]}


# ------------------------------------------------------------------------------------
# (d) OpenSim 4.6
# ------------------------------------------------------------------------------------


def build_opensim(osim, kind: str, strain: float):
    m = osim.Model()
    m.setName(f"workloop_{kind}")
    body = osim.Body("end", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    m.addBody(body)
    joint = osim.SliderJoint("slider", m.getGround(), body)
    m.addJoint(joint)
    coord = joint.updCoordinate()
    coord.setName("x")
    # x(t) = slack + l0 (1 + S cos(w t)) = offset + A sin(w t + pi/2)
    w = 2.0 * math.pi * FREQ
    coord.set_prescribed_function(osim.Sine(strain * L0, w, 0.5 * math.pi, TENDON_SLACK + L0))
    coord.set_prescribed(True)
    if kind == "RigidTendonMuscle":
        mus = osim.RigidTendonMuscle("mus", F0, L0, TENDON_SLACK, 0.0)
    else:
        mus = osim.Millard2012EquilibriumMuscle("mus", F0, L0, TENDON_SLACK, 0.0)
        mus.set_ignore_tendon_compliance(True)
        mus.set_fiber_damping(0.0)
        mus.set_activation_time_constant(TAU_ACT)
        mus.set_deactivation_time_constant(TAU_ACT / BETA)
        mus.set_minimum_activation(0.0)
        mus.setDefaultActivation(0.0)
    mus.set_max_contraction_velocity(VMAX)
    mus.addNewPathPoint("origin", m.getGround(), osim.Vec3(0))
    mus.addNewPathPoint("insertion", body, osim.Vec3(0))
    m.addForce(mus)
    ctrl = osim.PrescribedController()
    ctrl.setName("excitation")
    ctrl.addActuator(mus)
    f = osim.PiecewiseConstantFunction()
    for t, u in switch_times(CYCLES / FREQ):
        f.addPoint(t, u)
    ctrl.prescribeControlForActuator("mus", f)
    m.addController(ctrl)
    names = osim.ArrayStr()
    names.append("mus")
    probe = osim.ActuatorPowerProbe(names, False, 1.0)
    probe.setName("work")
    probe.setOperation("integrate")
    probe.setInitialConditions(osim.Vector(1, 0.0))
    m.addProbe(probe)
    state = m.initSystem()
    return m, state, probe


def run_opensim_once(osim, kind: str, strain: float, method,
                     record: bool) -> tuple[float, list[float], int | None]:
    """One timed run. With `record` OpenSim stores every step's state (its default, and the
    only way to count steps from Python: `getIntegrator()` is opaque); without, storage,
    trajectory recording and analyses are off (the fastest configuration)."""
    m, state, probe = build_opensim(osim, kind, strain)
    manager = osim.Manager(m)
    manager.setIntegratorMethod(method)
    manager.setIntegratorAccuracy(ACCURACY)
    manager.setWriteToStorage(record)
    manager.setRecordStatesTrajectory(False)
    manager.setPerformAnalyses(False)
    state.setTime(0.0)
    manager.initialize(state)
    works = []
    w_prev = 0.0
    t0 = time.perf_counter()
    for k in range(1, CYCLES + 1):
        s = manager.integrate(k / FREQ)
        m.realizeReport(s)
        w = probe.getProbeOutputs(s).get(0)
        works.append(w - w_prev)
        w_prev = w
    wall = time.perf_counter() - t0
    steps = manager.getStateStorage().getSize() if record else None
    return wall, works, steps


def run_opensim(strain: float, reps: int) -> dict:
    try:
        import opensim as osim
    except ImportError as e:
        return {"skipped": f"opensim not importable: {e}"}
    osim.Logger.removeFileSink()  # no opensim.log in the working directory
    osim.Logger.setLevelString("warn")
    methods = {
        "RungeKuttaMerson": osim.Manager.IntegratorMethod_RungeKuttaMerson,
        "RungeKuttaFeldberg": osim.Manager.IntegratorMethod_RungeKuttaFeldberg,
        "RungeKutta3": osim.Manager.IntegratorMethod_RungeKutta3,
        "SemiExplicitEuler2": osim.Manager.IntegratorMethod_SemiExplicitEuler2,
        "CPodes": osim.Manager.IntegratorMethod_CPodes,
    }
    out = {"version": osim.GetVersion()}
    for kind in ("RigidTendonMuscle", "Millard2012EquilibriumMuscle"):
        per = {}
        for name, method in methods.items():
            _, _, steps = run_opensim_once(osim, kind, strain, method, record=True)
            best, works = math.inf, []
            for _ in range(reps):
                wall, works, _ = run_opensim_once(osim, kind, strain, method, record=False)
                best = min(best, wall)
            per[name] = {"wall_s": best, "steps": steps,
                         "work_first_J": works[0], "work_last_J": works[-1]}
        fastest = min(per, key=lambda n: per[n]["wall_s"])
        out[kind] = {"integrators": per, "fastest": fastest, "wall_s": per[fastest]["wall_s"]}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5, help="repetitions, best time counts")
    ap.add_argument("--strain", type=float, default=0.1)
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()

    res = {"machine": machine(), "task": {"cycles": CYCLES, "frequency_Hz": FREQ,
                                          "strain": args.strain, "accuracy": ACCURACY}}
    res["ours_library"] = run_ours(args.strain, max(args.reps, 20))
    res["ours_fmu_rust_master"] = run_fmu_rust_master(args.strain, args.reps)
    res["ours_fmu_fmpy"] = run_fmu_fmpy(args.strain, args.reps)
    res["opensim"] = run_opensim(args.strain, args.reps)

    print(f"machine: {res['machine']}")
    print(f"task: {CYCLES} work-loop cycles at {FREQ} Hz, strain +-{args.strain}, "
          f"tolerance {ACCURACY}")
    ours = res["ours_library"].get("wall_s")
    rows = [("(a) our library (Rust, root model)", res["ours_library"])]
    rows.append(("(b) our FMU via musclesim", res["ours_fmu_rust_master"]))
    rows.append(("(c) our FMU via fmpy", res["ours_fmu_fmpy"]))
    os_res = res["opensim"]
    if "skipped" in os_res:
        rows.append(("(d) OpenSim", os_res))
    else:
        for kind in ("RigidTendonMuscle", "Millard2012EquilibriumMuscle"):
            r = os_res[kind]
            rows.append((f"(d) OpenSim {os_res['version'].split('-')[0]} {kind} "
                         f"[{r['fastest']}]", r["integrators"][r["fastest"]]))
    print("| run | wall time (10 cycles) | x slower than (a) | work, last cycle (J) |")
    print("|---|---|---|---|")
    for name, r in rows:
        if "skipped" in r:
            print(f"| {name} | skipped: {r['skipped']} | | |")
            continue
        ratio = r["wall_s"] / ours if ours else float("nan")
        print(f"| {name} | {r['wall_s'] * 1e3:.3f} ms | {ratio:.1f} | {r['work_last_J']:.4e} |")
    rm = res["ours_fmu_rust_master"]
    if "skipped" not in rm:
        print(f"(b) in detail: the wall time includes instantiation and initialization; "
              f"{rm['steps']} fmi2DoStep calls took {rm['do_step_s'] * 1e3:.3f} ms "
              f"({rm['do_step_s'] / ours:.1f}x the library)")
    if "skipped" not in os_res and ours:
        fastest_os = min(os_res[k]["wall_s"] for k in ("RigidTendonMuscle",
                                                      "Millard2012EquilibriumMuscle"))
        ratio = fastest_os / ours
        res["speedup_vs_fastest_opensim"] = ratio
        print(f"our library vs OpenSim's fastest muscle: {ratio:.0f}x faster "
              f"(target >= 50x: {'met' if ratio >= 50 else 'NOT met'})")
        print("OpenSim, all integrators (wall ms / steps):")
        for kind in ("RigidTendonMuscle", "Millard2012EquilibriumMuscle"):
            per = os_res[kind]["integrators"]
            print(f"  {kind}: " + ", ".join(
                f"{n} {v['wall_s'] * 1e3:.1f}/{v['steps']}" for n, v in per.items()))
    if args.json:
        args.json.write_text(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Side-by-side benchmark of one work-loop task and one oscillator task, run on demand, not in CI.

    python3 -m venv benches/.venv
    benches/.venv/bin/pip install -r benches/requirements.txt
    benches/.venv/bin/python benches/side_by_side.py [--reps N] [--strain S] [--json OUT]

(benches/requirements.txt is the test suite's tests/python/requirements.txt, which pins
opensim==4.6 and fmpy, plus mujoco==4.0.0 for the oscillator task; the test command's
`.venv` has no MuJoCo, and without it that part is skipped.)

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

The oscillator task (the Chapter 3 control condition) anchors the figures to MuJoCo:

(e) our library: `crates/muscle/examples/oscillator_bench.rs`, the massless root model of
    the fast fibre bundle on the damped spring-mass oscillator of Table 2.3, square-wave
    excitation at 1 Hz (duty 0.528821), run to steady state, then 10 steady cycles timed at
    the default tolerances; it also prints the task's constants, which (f) uses;
(f) MuJoCo 4.0 (PyPI `mujoco`): a slide joint with the oscillator's mass, stiffness
    (spring rest length as `springref`) and damping, driven by MuJoCo's `muscle` actuator
    with the same F0, l0 (`lengthrange` 0.5..1.5 l0 over `range` 0.5..1.5, so that MuJoCo's
    normalised length is l / l0), v0 (`vmax` = edot0 in l0/s), time constants tau_act and
    tau_act / beta, F_V plateau `fvmax` = 1.6 and the F_A support `lmin`, `lmax` = 0.4, 1.7,
    and the same square-wave control (sampled at each step's start). Fixed steps with the
    `implicitfast` and the `RK4` integrator, each run 10 cycles from l = the passive
    equilibrium of (e) to settle, then 10 cycles for the work per cycle (the trapezoidal
    integral of actuator force x actuator velocity, two sensors), all through
    `mujoco.rollout` (the stepping loop in C, single thread); the time is the best of 20
    single-cycle rollouts from the settled state (x 10 in the table). For each integrator the reported
    figure is the real-time factor at the largest time step whose work per cycle is within
    0.1 % of that at dt = 1e-5 s, as are those of all smaller steps tried (the error is not
    monotone in the step: the switches of the sampled control move with it).

MuJoCo's muscle is not ours either: its force-length, force-velocity and passive curves are
piecewise quadratics (the passive force starts at l0, ours at 0.7 l0) and its activation
time constants depend on the activation (Millard et al. 2013) where ours are Zajac's; the
work per cycle differs accordingly and is printed beside ours only to show that both run
the same kind of cycle. The anchor is the cost of a simulated second.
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


# ------------------------------------------------------------------------------------
# (e) our library, (f) MuJoCo: the oscillator task
# ------------------------------------------------------------------------------------

MUJOCO_STEPS = [2e-2, 1e-2, 5e-3, 2.5e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 2e-4, 1e-4, 5e-5, 2e-5]
MUJOCO_REFERENCE_STEP = 1e-5
MUJOCO_WORK_TOLERANCE = 1e-3  # relative, against the reference step
OSCILLATOR_CYCLES = 10


def run_ours_oscillator(reps: int) -> dict:
    """Our library on the oscillator task; also returns the task's constants."""
    cargo = shutil.which("cargo")
    if cargo is None:
        return {"skipped": "cargo not found"}
    subprocess.run(
        [cargo, "build", "--release", "-q", "-p", "muscle", "--example", "oscillator_bench"],
        cwd=ROOT, check=True,
    )
    out = subprocess.run(
        [cargo, "run", "--release", "-q", "-p", "muscle", "--example", "oscillator_bench", "--",
         str(reps)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    lines = {ln.split()[0]: dict(item.split("=", 1) for item in ln.split()[1:])
             for ln in out.splitlines() if ln.strip()}
    task = {k: float(v) for k, v in lines["task=oscillator"].items()}
    r = lines["result"]
    return {"task": task, "wall_s": float(r["wall_s"]),
            "realtime_factor": float(r["realtime_factor"]), "steps": int(r["steps"]),
            "work_cycle_J": float(r["work_cycle_J"])}


def mujoco_xml(task: dict, integrator: str, dt: float) -> str:
    l0 = task["l0_m"]
    return f"""<mujoco model="oscillator_muscle">
  <option timestep="{dt!r}" integrator="{integrator}" gravity="0 0 0"/>
  <worldbody>
    <body name="load">
      <joint name="length" type="slide" axis="1 0 0" stiffness="{task['stiffness_N_per_m']!r}"
             springref="{task['rest_length_m']!r}" damping="{task['damping_N_s_per_m']!r}"/>
      <inertial pos="0 0 0" mass="{task['load_mass_kg']!r}" diaginertia="1e-12 1e-12 1e-12"/>
    </body>
  </worldbody>
  <actuator>
    <muscle name="muscle" joint="length" force="{task['f0_N']!r}"
            lengthrange="{0.5 * l0!r} {1.5 * l0!r}" range="0.5 1.5"
            timeconst="{task['tau_act_s']!r} {task['tau_act_s'] / task['beta']!r}"
            vmax="{task['edot0_per_s']!r}" lmin="0.4" lmax="1.7" fvmax="1.6"
            ctrllimited="true" ctrlrange="0 1"/>
  </actuator>
  <sensor>
    <actuatorfrc actuator="muscle"/>
    <actuatorvel actuator="muscle"/>
  </sensor>
</mujoco>"""


def square_wave(task: dict, t):
    """The excitation at the times `t` (phase 0: on from the start of each period)."""
    import numpy as np

    x = np.mod(t * task["frequency_Hz"], 1.0)
    return np.where(x < task["duty"], task["amplitude"], 0.0)


def run_mujoco_case(mujoco, task: dict, integrator: str, dt: float, reps: int) -> dict:
    """Settle for 10 cycles, run 10 more for the work per cycle (from the actuator power,
    trapezoidal rule over the steps), then time single cycles from the settled state, best
    of `reps` (short runs, like (e)'s, so that a shared machine penalises both alike)."""
    import numpy as np
    import mujoco.rollout as rollout

    model = mujoco.MjModel.from_xml_string(mujoco_xml(task, integrator, dt))
    data = mujoco.MjData(model)
    data.qpos[0] = task["start_length_m"]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    period = 1.0 / task["frequency_Hz"]
    per_cycle = int(round(period / dt))
    n = OSCILLATOR_CYCLES * per_cycle
    t = np.arange(n) * dt
    control = square_wave(task, t + 1e-9 * dt)[None, :, None]
    # Settle (same control: the settled run starts at a whole number of periods).
    states, _ = rollout.rollout(model, data, state[None], control)
    settled = states[0, -1].copy()
    settled[0] = 0.0  # time: the control repeats every period
    states, sensors = rollout.rollout(model, data, settled[None], control)
    one_cycle = np.ascontiguousarray(control[:, :per_cycle])
    best = math.inf
    for _ in range(max(reps, 1)):
        t0 = time.perf_counter()
        rollout.rollout(model, data, settled[None], one_cycle)
        best = min(best, time.perf_counter() - t0)
    power = sensors[0, :, 0] * sensors[0, :, 1]  # actuator force x actuator velocity (W)
    # Power at each step's start; close the last step with the power after it.
    data.qpos[0], data.qvel[0] = states[0, -1, 1], states[0, -1, 2]
    data.act[0] = states[0, -1, 3]
    data.ctrl[0] = control[0, 0, 0]
    mujoco.mj_forward(model, data)
    p_end = data.sensordata[0] * data.sensordata[1]
    p = np.append(power, p_end)
    cycle_work = [float(np.trapezoid(p[k * per_cycle:(k + 1) * per_cycle + 1], dx=dt))
                  for k in range(OSCILLATOR_CYCLES)]
    ok = bool(np.all(np.isfinite(states)))
    return {"dt_s": dt, "wall_s": OSCILLATOR_CYCLES * best, "steps": n, "finite": ok,
            "realtime_factor": period / best,
            "work_cycle_J": float(np.mean(cycle_work)) if ok else math.nan,
            "work_drift": (abs(cycle_work[-1] - cycle_work[0]) / abs(cycle_work[-1])
                           if ok and cycle_work[-1] else math.nan)}


def run_mujoco(task: dict | None, reps: int) -> dict:
    if task is None:
        return {"skipped": "needs the task constants from (e) (cargo)"}
    try:
        import mujoco
    except ImportError as e:
        return {"skipped": f"mujoco not importable: {e} (see benches/requirements.txt)"}
    out = {"version": mujoco.__version__}
    for integrator in ("implicitfast", "RK4"):
        ref = run_mujoco_case(mujoco, task, integrator, MUJOCO_REFERENCE_STEP, 1)
        cases = []
        chosen = None
        # From the smallest step up; the chosen step is the largest one below which every
        # step meets the tolerance too (errors that cancel by chance at one large step do
        # not count).
        for dt in sorted(MUJOCO_STEPS):
            c = run_mujoco_case(mujoco, task, integrator, dt, 1)
            c["work_error"] = abs(c["work_cycle_J"] / ref["work_cycle_J"] - 1.0)
            cases.append(c)
            if not (c["finite"] and c["work_error"] <= MUJOCO_WORK_TOLERANCE):
                break
            chosen = dt
        if chosen is None:
            out[integrator] = {"reference": ref, "cases": cases, "skipped":
                               "no step within 0.1 % of the reference work"}
            continue
        best = run_mujoco_case(mujoco, task, integrator, chosen, max(reps, 20))
        best["work_error"] = abs(best["work_cycle_J"] / ref["work_cycle_J"] - 1.0)
        out[integrator] = {"reference": ref, "cases": cases, "chosen": best}
    return out


def print_oscillator(res: dict) -> None:
    """The oscillator task's table, with the work-loop task's real-time factors beside it."""
    ours = res["ours_oscillator"]
    mj = res["mujoco"]
    print()
    print(f"task: Chapter 3 control condition (root model on the Table 2.3 oscillator, 1 Hz), "
          f"{OSCILLATOR_CYCLES} steady cycles")
    if "skipped" in ours:
        print(f"(e) our library: skipped: {ours['skipped']}")
        return
    print("| run | time step | wall time (10 s simulated; MuJoCo: 10 x best cycle) | real-time factor | "
          "ours x faster | work per cycle (J) |")
    print("|---|---|---|---|---|---|")
    rtf = ours["realtime_factor"]
    print(f"| (e) our library (Rust, root model, adaptive) | {ours['steps']} steps | "
          f"{ours['wall_s'] * 1e3:.3f} ms | {rtf:.0f}x | 1.0 | {ours['work_cycle_J']:.4e} |")
    if "skipped" in mj:
        print(f"| (f) MuJoCo | skipped: {mj['skipped']} | | | | |")
    else:
        for integrator in ("implicitfast", "RK4"):
            r = mj[integrator]
            name = f"(f) MuJoCo {mj['version']} muscle, {integrator}"
            if "skipped" in r:
                print(f"| {name} | skipped: {r['skipped']} | | | | |")
                continue
            c = r["chosen"]
            print(f"| {name} | {c['dt_s']:g} s | {c['wall_s'] * 1e3:.3f} ms | "
                  f"{c['realtime_factor']:.0f}x | {rtf / c['realtime_factor']:.1f} | "
                  f"{c['work_cycle_J']:.4e} (dt = 1e-5: {r['reference']['work_cycle_J']:.4e}) |")
        for integrator in ("implicitfast", "RK4"):
            r = mj[integrator]
            print(f"  MuJoCo {integrator}, work error vs dt = 1e-5 by step: " + ", ".join(
                f"{c['dt_s']:g} s {c['work_error']:.1e}" for c in r["cases"]))
    # The work-loop task in the same units.
    lib = res["ours_library"]
    os_res = res["opensim"]
    t_sim = CYCLES / FREQ
    if "skipped" not in lib:
        line = f"work-loop task, real-time factors: our library {t_sim / lib['wall_s']:.0f}x"
        if "skipped" not in os_res:
            fastest = min(os_res[k]["wall_s"] for k in ("RigidTendonMuscle",
                                                        "Millard2012EquilibriumMuscle"))
            line += f", OpenSim's fastest muscle {t_sim / fastest:.0f}x"
        print(line)
    print("The muscles differ (MuJoCo: piecewise-quadratic curves, activation-dependent time "
          "constants; OpenSim: its own curves); the work per cycle is a sanity check only.")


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
    res["ours_oscillator"] = run_ours_oscillator(max(args.reps, 20))
    res["mujoco"] = run_mujoco(res["ours_oscillator"].get("task"), args.reps)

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
    print_oscillator(res)
    if args.json:
        args.json.write_text(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

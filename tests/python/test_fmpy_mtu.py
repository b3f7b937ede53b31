"""fmpy (an independent FMI 2.0 master) against the Rust master `musclesim` on dist/mtu.fmu.

- `fmpy.simulate_fmu` runs a Chapter 4 work loop and a Chapter 6 sinusoidal cycle from an
  input table (structured array: time, excitation, mtu_length); musclesim runs the same
  condition (tests/python/scenarios/fmpy_*.rhai) with the same mtu_length table and its own
  square-wave signal for the excitation, switching at the same grid times; the traces of force,
  work, activation, muscle length, CE work and the heat rate, metabolic rate and metabolic
  energy of all six cost models agree to 1e-6 relative (max |diff| / max |value|) at the
  same 1 ms communication points,
- how fmpy's input handling meets the FMU's input interpolation (see docs/validation.md):
  fmpy sets only values at communication points (linear interpolation of the table, the
  value after the event at a repeated time), and the FMU follows them with its
  three-point parabola; fmpy 0.3.32's `set_input_derivatives=True` fails inside fmpy; the
  FMU's own input-derivative interface through `FMU2Slave` (exact derivatives of the
  sinusoid for `mtu_length`: the same work loop to 1e-4 in work; a derivative for
  `excitation` is refused with a message),
- FMU state get/set and serialize/deserialize of the mtu FMU through fmpy's `FMU2Slave`
  continue bit-identically (same instance and a second instance),
- `fmpy simulate --fmi-logging` prints the FMU's own message for a bad input.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from masters import fmu_path, max_rel_diff, on_grid, read_trace, run_master, square_wave_on_grid

H = 1e-3  # communication step (s), both masters
COST_MODELS = ["b04", "h06", "lw05", "ma97", "u03", "u10"]
OUTPUTS = ["force", "work", "activation", "muscle_length", "ce_work"] + [
    f"{q}_{m}" for m in COST_MODELS for q in ("heat_rate", "metabolic_rate", "metabolic_energy")
]
RTOL = 1e-6

# Conditions: preset parameters (start values), the length sinusoid about the scaled
# optimal length L0 (shortening starts at t = 0: L = L0 (1 + A cos 2 pi f t)), and the
# square wave (library convention: on while frac(f t - phase) < duty).
CONDITIONS = {
    # Chapter 4 in situ work loop: rat plantaris, N = 16, 2 Hz, +-5 % L0, duty 0.4, onset
    # 25 ms (5 % of the cycle) before shortening.
    "ch4_workloop": dict(
        script="fmpy_ch4_workloop.rhai",
        start={"preset": "rat_plantaris", "n_masses": 16},
        l0=0.0403, strain=0.05, frequency=2.0, duty=0.4, phase=-0.05, stop=1.0,
    ),
    # Chapter 6 sinusoidal cycle: fast fibre bundle, N = 16, s = 100 (L0 = 2 m), d = 0.08,
    # 1 Hz, +-10 % L0, D = 0.46, onset 2.6 % of the cycle before shortening.
    "ch6_cycle": dict(
        script="fmpy_ch6_cycle.rhai",
        start={"preset": "fibre_bundle_fast", "n_masses": 16, "scale": 100.0, "damping": 0.08},
        l0=100 * 0.02, strain=0.10, frequency=1.0, duty=0.46, phase=-0.026, stop=1.0,
    ),
}


def input_table(c: dict) -> np.ndarray:
    """The fmpy input: one row per communication point, and at every excitation switch
    (all on the 1 ms grid) a second row at the same time carrying the new value, which
    fmpy applies from that point on (`after_event=True` in its co-simulation loop)."""
    n = int(round(c["stop"] / H))
    t = np.array([k * H for k in range(n + 1)])  # bit-identical to fmpy's start + k * interval
    length = c["l0"] * (1.0 + c["strain"] * np.cos(2 * math.pi * c["frequency"] * t))
    u = square_wave_on_grid(t, c["frequency"], c["duty"], 1.0, c["phase"])
    rows = []
    for k in range(n + 1):
        if k > 0 and u[k] != u[k - 1]:
            rows.append((t[k], u[k - 1], length[k]))
        rows.append((t[k], u[k], length[k]))
    dtype = [("time", np.float64), ("excitation", np.float64), ("mtu_length", np.float64)]
    return np.array(rows, dtype=dtype)


def write_length_csv(path: Path, table: np.ndarray) -> None:
    """The master's `table` signal: time and mtu_length at the grid points (repr() is exact)."""
    keep = np.append(np.diff(table["time"]) != 0, True)
    with open(path, "w") as f:
        f.write("time,mtu_length\n")
        for row in table[keep]:
            f.write(f"{float(row['time'])!r},{float(row['mtu_length'])!r}\n")


@pytest.fixture(scope="module", params=sorted(CONDITIONS))
def both_masters(request, tmp_path_factory):
    """(condition, fmpy result, musclesim trace) for one condition."""
    from fmpy import simulate_fmu

    name = request.param
    c = CONDITIONS[name]
    out = tmp_path_factory.mktemp(name)
    table = input_table(c)
    write_length_csv(out / "input.csv", table)
    run_master(c["script"], out)
    master = on_grid(read_trace(out / "master.csv"), H)
    res = simulate_fmu(
        str(fmu_path("mtu")),
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=c["stop"],
        output_interval=H,
        start_values=c["start"],
        input=table,
        output=OUTPUTS,
    )
    return name, c, res, master


def test_fmpy_and_musclesim_sample_the_same_points(both_masters):
    name, c, res, master = both_masters
    n = int(round(c["stop"] / H)) + 1
    assert len(res) == n, name
    assert len(master["time"]) == n, name
    np.testing.assert_allclose(res["time"], master["time"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("var", OUTPUTS)
def test_fmpy_trace_matches_the_rust_master(both_masters, var):
    name, c, res, master = both_masters
    d = max_rel_diff(res[var], master[f"mtu.{var}"])
    print(f"{name} {var}: {d:.2e}")
    assert d <= RTOL, f"{name}: {var} differs by {d:.3e} (relative to its max)"


def test_the_runs_are_real_work_loops(both_masters):
    """The compared traces are non-trivial: the muscle activates, does net positive work
    and burns metabolic energy (a run that did nothing would match trivially)."""
    name, c, res, master = both_masters
    assert res["activation"].max() > 0.5, name
    assert res["force"].max() > 0.0, name
    assert res["work"][-1] > 0.0, name
    for m in COST_MODELS:
        assert res[f"metabolic_energy_{m}"][-1] > res["work"][-1], (name, m)
    # the length input arrived: muscle length follows the table to the sinusoid's amplitude
    span = res["muscle_length"].max() - res["muscle_length"].min()
    assert abs(span / (2 * c["strain"] * c["l0"]) - 1.0) < 0.05, (name, span)


def test_fmpy_set_input_derivatives_fails_inside_fmpy():
    """fmpy 0.3.32's `set_input_derivatives=True` cannot be used: its Input class keeps a
    fixed 9-element derivative buffer and `derivatives[:] = d` raises unless the table has
    exactly nine continuous inputs (the FMU is never called). Pinned here so that an fmpy
    upgrade that fixes it shows up; the FMU side of input derivatives is tested below."""
    from fmpy import simulate_fmu

    c = CONDITIONS["ch4_workloop"]
    table = input_table(dict(c, stop=0.01))
    with pytest.raises(ValueError, match="same size"):
        simulate_fmu(
            str(fmu_path("mtu")), fmi_type="CoSimulation", stop_time=0.01, output_interval=H,
            start_values=c["start"], input=table, output=["force"],
            set_input_derivatives=True,
        )


# --- FMU state through fmpy's FMU2Slave ------------------------------------------------


def _slave(md, unzipdir, name):
    from fmpy.fmi2 import FMU2Slave

    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    return s


def _drive(slave, vr, k0, k1, c, out_vrs, derivatives=False):
    """Steps k0..k1-1 of the Chapter 4 work loop (inputs set each step), outputs after each;
    with `derivatives`, also the exact first and second derivatives of mtu_length."""
    rows = []
    w = 2 * math.pi * c["frequency"]
    amp = c["l0"] * c["strain"]
    for k in range(k0, k1):
        t = k * H
        u = square_wave_on_grid(np.array([t, t + H]), c["frequency"], c["duty"], 1.0, c["phase"])[0]
        length = c["l0"] + amp * math.cos(w * t)
        slave.setReal([vr["excitation"], vr["mtu_length"]], [u, length])
        if derivatives:
            slave.setRealInputDerivatives([vr["mtu_length"]], [1], [-amp * w * math.sin(w * t)])
            slave.setRealInputDerivatives([vr["mtu_length"]], [2], [-amp * w * w * math.cos(w * t)])
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        rows.append(slave.getReal(out_vrs))
    return np.array(rows)


def _initialized(md, unzipdir, name, c):
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = _slave(md, unzipdir, name)
    s.setString([vr["preset"]], [c["start"]["preset"]])
    s.setInteger([vr["n_masses"]], [c["start"]["n_masses"]])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s


def test_exact_input_derivatives_through_fmu2slave_give_the_same_work_loop(tmp_path, capfd):
    """The FMU's input-derivative interface (what a master with set_input_derivatives would
    use): the Chapter 4 loop with the exact first and second derivatives of the sinusoid
    against the same loop with values only (the FMU's three-point parabola). The
    interpolation differs by O(h^3) per step (and the parabola needs three points to start),
    so they agree to 1e-4 in work and 1e-3 in force (measured 8.1e-6 and 2.0e-4), not to
    rounding; a derivative for the zero-order-hold excitation is refused with our message."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException

    path = str(fmu_path("mtu"))
    md = read_model_description(path)
    unzipdir = extract(path, unzipdir=str(tmp_path / "mtu"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    c = CONDITIONS["ch4_workloop"]
    n = int(round(c["stop"] / H))
    outs = [vr["force"], vr["work"]]
    runs = []
    for derivatives in (False, True):
        s = _initialized(md, unzipdir, f"d{int(derivatives)}", c)
        runs.append(_drive(s, vr, 0, n, c, outs, derivatives=derivatives))
        s.terminate()
        s.freeInstance()
    values_only, exact = runs
    work_rel = abs(exact[-1, 1] / values_only[-1, 1] - 1.0)
    # The master sets mtu_length first at the first step (no initial value in
    # initialization mode): the FMU restarts there (docs/fmi.md), and over the first two steps
    # the values-only track has fewer than three points (no curvature) while the exact run has
    # it, so the force is compared from the third step on.
    force_rel = max_rel_diff(exact[2:, 0], values_only[2:, 0])
    print(f"\nvalues only vs exact derivatives: work {work_rel:.2e}, force {force_rel:.2e}")
    assert work_rel < 1e-4 and force_rel < 1e-3, (work_rel, force_rel)
    assert work_rel > 0.0  # a different input path, not the same numbers

    s = _initialized(md, unzipdir, "bad", c)
    with pytest.raises(FMICallException):
        s.setRealInputDerivatives([vr["excitation"]], [1], [0.0])
    assert "only mtu_length takes input derivatives" in capfd.readouterr().out
    s.freeInstance()


def test_mtu_state_get_set_and_serialize_continue_bit_identically(tmp_path):
    from fmpy import extract, read_model_description

    path = str(fmu_path("mtu"))
    md = read_model_description(path)
    unzipdir = extract(path, unzipdir=str(tmp_path / "mtu"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out_vrs = [vr[n] for n in OUTPUTS]
    c = CONDITIONS["ch4_workloop"]

    a = _initialized(md, unzipdir, "a", c)
    _drive(a, vr, 0, 150, c, out_vrs)  # into the first contraction (onset at 0.475 - 0.5 s)
    state = a.getFMUstate()
    blob = a.serializeFMUstate(state)
    assert bytes(blob[:8]) == b"RSFMI2ST"
    first = _drive(a, vr, 150, 250, c, out_vrs)  # across the excitation switch at 0.175 s

    # the same instance, restored
    a.setFMUstate(state)
    again = _drive(a, vr, 150, 250, c, out_vrs)
    assert np.array_equal(first, again)

    # a second instance of the same FMU, from the serialized bytes only
    b = _slave(md, unzipdir, "b")
    b.setupExperiment(startTime=0.0)
    b.enterInitializationMode()
    b.exitInitializationMode()  # default preset and N: everything comes from the state
    b.setFMUstate(b.deSerializeFMUstate(blob))
    restored = _drive(b, vr, 150, 250, c, out_vrs)
    assert np.array_equal(first, restored)

    # the continuation is not trivially constant
    assert np.ptp(first[:, 0]) > 0.1 * np.max(np.abs(first[:, 0]))
    a.freeFMUstate(state)
    for s in (a, b):
        s.terminate()
        s.freeInstance()


# --- fmpy --fmi-logging ------------------------------------------------------------------


@pytest.mark.parametrize("how,expected", [
    ("start", "value 2 for 'excitation' (vr 0) is outside [0, 1]"),
    ("nan", "value NaN for 'excitation' (vr 0) is not finite"),
])
def test_fmpy_cli_fmi_logging_shows_our_message_for_a_bad_input(tmp_path, how, expected):
    fmpy_cli = Path(sys.executable).parent / "fmpy"
    cmd = [str(fmpy_cli), "simulate", str(fmu_path("mtu")), "--fmi-logging",
           "--stop-time", "0.01", "--output-interval", "0.001",
           "--output-file", str(tmp_path / "out.csv")]
    if how == "start":
        cmd += ["--start-values", "excitation", "2.0"]
    else:
        csv = tmp_path / "bad_input.csv"
        csv.write_text('"time","excitation","mtu_length"\n0,0,0.0403\n0.005,nan,0.0403\n0.01,nan,0.0403\n')
        cmd += ["--input-file", str(csv)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    text = out.stdout + out.stderr
    assert out.returncode != 0, text
    assert "[ERROR] fmi2SetReal: " + expected in text, text  # our message, via fmpy's logger
    assert "[FMI] fmi2SetReal(" in text and "-> ERROR" in text, text  # fmpy's call log

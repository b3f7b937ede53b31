"""fmpy checks of the packaged FMUs in dist/ (built by `cargo xtask dist`).

- `fmpy validate` (CLI and API) reports no problems,
- a short fmpy simulation of the oscillator matches the closed-form solution,
- fmpy's printf-style logger receives readable messages,
- FMU state get/set and serialize/deserialize work through fmpy's FMI 2.0 wrapper.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"
FMUS = ["oscillator", "mtu", "continuum"]


def fmu_path(name: str) -> Path:
    path = DIST / f"{name}.fmu"
    if not path.exists() or os.environ.get("FMU_REBUILD"):
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("dist/ has no FMU and cargo is not available to build it")
        subprocess.run([cargo, "xtask", "dist", "--only", name], cwd=ROOT, check=True)
    return path


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validate_api_reports_no_problems(name):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path(name)))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validate_cli_reports_no_problems(name):
    fmpy_cli = Path(sys.executable).parent / "fmpy"
    out = subprocess.run(
        [str(fmpy_cli), "validate", str(fmu_path(name))],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "No problems found" in out.stdout, out.stdout + out.stderr


@pytest.mark.parametrize("name", FMUS)
def test_model_description_in_fmu_matches_checked_in_xml(name):
    import zipfile

    with zipfile.ZipFile(fmu_path(name)) as z:
        packaged = z.read("modelDescription.xml").decode()
        names = z.namelist()
    checked_in = (ROOT / "modelDescription" / f"{name}.xml").read_text()
    assert packaged == checked_in
    assert "documentation/index.html" in names
    assert "resources/" in names
    assert any(n.startswith("binaries/linux64/") and n.endswith(".so") for n in names)


def critical_closed_form(md, f, t):
    """Closed form for the default (critically damped) oscillator with constant force."""
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None and v.type == "Real"}
    m, k, b, x0 = start["mass"], start["stiffness"], start["damping"], start["rest_length"]
    xi, vi = start["initial_position"], start["initial_velocity"]
    assert abs(b * b / (4 * m * k) - 1) < 1e-12
    sigma = b / (2 * m)
    xeq = x0 - f / k
    a = xi - xeq
    bb = vi + sigma * a
    return xeq + (a + bb * t) * np.exp(-sigma * t)


def test_fmpy_simulation_matches_the_closed_form():
    from fmpy import read_model_description, simulate_fmu

    path = str(fmu_path("oscillator"))
    md = read_model_description(path)
    force = 0.003
    inputs = np.array([(0.0, force), (2.0, force)], dtype=[("time", np.float64), ("force", np.float64)])
    res = simulate_fmu(
        path,
        stop_time=2.0,
        output_interval=1e-3,
        input=inputs,
        output=["position", "velocity", "acceleration"],
    )
    t = res["time"]
    x = res["position"]
    assert len(t) > 1000
    expected = critical_closed_form(md, force, t)
    # fmpy applies the input at each communication point; the force is constant, so the
    # trajectory is exact to rounding.
    assert np.max(np.abs(x[1:] - expected[1:])) < 1e-11


# fmpy 0.3.32 keeps the logger of `simulate_fmu(..., logger=f)` registered process-wide after
# the call has freed it: a later FMU in the same process can then crash the interpreter
# (tests/python/conftest.py). The logger check therefore runs in a child process.
_LOGGER_CHECK = """
import json, sys
from fmpy import simulate_fmu
messages = []
def logger(component, instance_name, status, category, message):
    messages.append((status, category.decode(), message.decode()))
try:
    simulate_fmu(sys.argv[1], stop_time=0.1, start_values={"mass": -1.0}, logger=logger)
    raised = False
except Exception:
    raised = True
print(json.dumps({"raised": raised, "messages": messages}))
"""


def test_fmpy_logger_receives_formatted_messages():
    import json

    out = subprocess.run(
        [sys.executable, "-c", _LOGGER_CHECK, str(fmu_path("oscillator"))],
        capture_output=True, text=True, timeout=120,
    )
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout.strip().splitlines()[-1])
    messages = result["messages"]
    assert result["raised"], "simulate_fmu accepted mass = -1"
    errors = [m for m in messages if m[0] >= 3]
    assert errors, messages
    assert any("outside [1e-9, 1e6]" in m[2] for m in errors), errors
    assert all("%s" not in m[2] for m in messages)


def test_fmpy_state_get_set_and_serialize():
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = str(fmu_path("oscillator"))
    md = read_model_description(path)
    unzipdir = extract(path)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    slaves = []
    for name in ("a", "b"):
        s = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves.append(s)
    a, b = slaves
    t = 0.0
    for _ in range(100):
        a.setReal([vrs["force"]], [0.002])
        a.doStep(t, 1e-3)
        t += 1e-3
    state = a.getFMUstate()
    blob = a.serializeFMUstate(state)
    ref = []
    for _ in range(10):
        a.doStep(t + len(ref) * 1e-3, 1e-3)
        ref.append(a.getReal([vrs["position"]])[0])
    restored = b.deSerializeFMUstate(blob)
    b.setFMUstate(restored)
    got = []
    for _ in range(10):
        b.doStep(t + len(got) * 1e-3, 1e-3)
        got.append(b.getReal([vrs["position"]])[0])
    assert got == ref
    a.freeFMUstate(state)
    b.freeFMUstate(restored)
    for s in slaves:
        s.terminate()
        s.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)


def test_fmpy_simulates_the_mtu_isometric_contraction():
    """fmpy drives dist/mtu.fmu (resources from the archive): a held MTU length with full
    excitation is an isometric contraction, no work is done, F approaches F0 (a + F_P)."""
    from fmpy import simulate_fmu

    names = ["force", "activation", "work", "max_isometric_force", "metabolic_energy_u10"]
    res = simulate_fmu(
        str(fmu_path("mtu")),
        stop_time=0.3,
        output_interval=1e-3,
        start_values={"excitation": 1.0, "damping": 0.08},
        output=names,
    )
    last = res[-1]
    assert 0.99 < last["activation"] < 1.0
    assert abs(last["work"]) < 1e-12
    f0 = last["max_isometric_force"]
    assert abs(f0 - 4.89) < 1e-9  # Table 4.1
    assert 1.0 * f0 < last["force"] < 1.05 * f0
    assert last["metabolic_energy_u10"] > 0.0
    # another preset from resources/presets, by name
    res = simulate_fmu(
        str(fmu_path("mtu")),
        stop_time=0.05,
        output_interval=1e-3,
        start_values={"preset": "fibre_bundle_slow", "mtu_length": 0.02, "n_masses": 4},
        output=["max_isometric_force", "muscle_length"],
    )
    assert abs(res[-1]["max_isometric_force"] - 225e3 * 3.141592653589793 / 4 * (0.02 / 100) ** 2) < 1e-12
    assert res[-1]["muscle_length"] == 0.02


def test_fmpy_simulates_the_continuum_isometric_contraction():
    """dist/continuum.fmu under fmpy: coarse Q1-P0 mesh, held at rest length, full excitation
    for 0.2 s: activation follows the Zajac ODE (tau_act = 0.045 s, beta = 0.6, exact per
    step), the end force rises to a tension of the order of the Q2 isometric force (190 N at
    a = 1, docs/continuum.md), and an isometric end does no work."""
    from fmpy import simulate_fmu

    r = simulate_fmu(
        str(fmu_path("continuum")),
        start_values={"refinement": 1, "element_order": 1, "excitation": 1.0},
        stop_time=0.2,
        step_size=0.01,
        output=["force", "activation", "muscle_length", "work"],
    )
    a_exact = 1.0 - np.exp(-0.2 / 0.045)
    assert abs(r["activation"][-1] - a_exact) < 1e-9
    assert 100.0 < r["force"][-1] < 250.0
    assert np.all(np.diff(r["force"][1:]) > -1e-9)
    assert np.allclose(r["muscle_length"], 0.27, atol=1e-12)
    assert abs(r["work"][-1]) < 1e-9

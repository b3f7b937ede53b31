"""fmpy checks of the FMI 3.0 Co-Simulation FMUs in dist/fmi3/ (built by `cargo xtask dist`).

- `fmpy validate` reports no problems for each of them,
- the packaged model description is the checked-in modelDescription/fmi3/<name>.xml and the
  binary sits under the FMI 3.0 platform tuple,
- fmpy simulates each one, and with the same input signal the outputs equal those of the
  FMI 2.0 FMU of the same model bit for bit,
- FMU state get/serialize/deserialize/set through fmpy's FMI 3.0 wrapper resumes the run
  exactly.
"""

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"
FMUS = ["oscillator", "mtu", "continuum"]


def built(name: str) -> tuple[Path, Path]:
    """(FMI 2.0 FMU, FMI 3.0 FMU) of `name`, packaged on demand."""
    v2, v3 = DIST / f"{name}.fmu", DIST / "fmi3" / f"{name}.fmu"
    if not (v2.exists() and v3.exists()) or os.environ.get("FMU_REBUILD"):
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("dist/ has no FMU and cargo is not available to build it")
        subprocess.run([cargo, "xtask", "dist", "--only", name], cwd=ROOT, check=True)
    return v2, v3


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validate_reports_no_problems(name):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(built(name)[1]))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("name", FMUS)
def test_archive_layout_and_checked_in_description(name):
    from fmpy import read_model_description

    fmu = built(name)[1]
    with zipfile.ZipFile(fmu) as z:
        packaged = z.read("modelDescription.xml").decode()
        names = z.namelist()
    assert packaged == (ROOT / "modelDescription" / "fmi3" / f"{name}.xml").read_text()
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is None
    # fmpy spells the attributes of both versions with a lower-case "s"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert f"binaries/x86_64-linux/{md.coSimulation.modelIdentifier}.so" in names
    assert [v.name for v in md.modelVariables if v.causality == "independent"] == ["time"]
    assert md.outputs and md.initialUnknowns
    assert any(u.displayUnits for u in md.unitDefinitions)


def inputs_for(name: str, stop: float):
    """A time-varying input signal for the FMU's inputs (None for an FMU without inputs)."""
    from fmpy import read_model_description

    md = read_model_description(str(built(name)[0]))
    real_inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    if not real_inputs:
        return None
    t = np.linspace(0.0, stop, 41)
    cols = [("time", np.float64)] + [(v.name, np.float64) for v in real_inputs]
    signal = np.zeros(len(t), dtype=cols)
    signal["time"] = t
    for v in real_inputs:
        start = float(v.start or 0.0)
        x = start * (1 + 0.05 * np.sin(7 * t)) if start != 0 else 0.01 * np.sin(7 * t)
        lo = float(v.min) if v.min is not None else -np.inf
        hi = float(v.max) if v.max is not None else np.inf
        signal[v.name] = np.clip(x, lo, hi)
    return signal


STOP = {"oscillator": 0.5, "mtu": 0.2, "continuum": 0.1}
STEP = {"oscillator": 1e-3, "mtu": 1e-3, "continuum": 1e-2}


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_simulates_and_matches_fmi2_bit_for_bit(name):
    from fmpy import simulate_fmu

    v2, v3 = built(name)
    kw = dict(
        stop_time=STOP[name],
        output_interval=STEP[name],
        input=inputs_for(name, STOP[name]),
        fmi_type="CoSimulation",
    )
    r2 = simulate_fmu(str(v2), **kw)
    r3 = simulate_fmu(str(v3), **kw)
    assert len(r3) == len(r2) > 10
    outputs = [n for n in r2.dtype.names if n != "time"]
    assert outputs and set(outputs) <= set(r3.dtype.names)
    for n in outputs + ["time"]:
        a, b = np.asarray(r2[n]), np.asarray(r3[n])
        assert a.tobytes() == b.tobytes(), f"{name}: {n} differs between FMI 2.0 and FMI 3.0"
    assert any(np.ptp(np.asarray(r3[n], dtype=float)) > 0 for n in outputs), "outputs constant"


@pytest.mark.parametrize("name", ["oscillator", "mtu"])
def test_serialized_state_resumes_exactly(name):
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave

    fmu = built(name)[1]
    md = read_model_description(str(fmu))
    unzipdir = extract(str(fmu))
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]

    def start():
        s = FMU3Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        s.instantiate()
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        return s

    a = start()
    h = 1e-3
    for k in range(20):
        a.doStep(k * h, h)
    state = a.getFMUState()
    blob = a.serializeFMUState(state)
    b = start()
    b.setFMUState(b.deserializeFMUState(blob))
    for k in range(20, 40):
        a.doStep(k * h, h)
        b.doStep(k * h, h)
    ya, yb = a.getFloat64(outs), b.getFloat64(outs)
    assert np.array(ya).tobytes() == np.array(yb).tobytes()
    a.freeFMUState(state)
    for s in (a, b):
        s.terminate()
        s.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)

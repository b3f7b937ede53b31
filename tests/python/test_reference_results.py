"""fmpy reproduces the reference results shipped with each FMU (as modelica/Reference-FMUs
ship them): `crates/<name>-fmu/reference/` holds `experiment.csv` (startTime, stopTime,
stepSize and parameter start values), `input.csv` (piecewise constant inputs: a switch is
two rows at the same time) and `<name>_ref.csv` (every output at every communication
point), written by the Rust importer of `musclesim`:

    cargo xtask dist && cargo run --release -p musclesim --example reference_results

fmpy's `simulate_fmu` (an independent importer) runs dist/<name>.fmu with the same
experiment and input. The two importers make the same FMI call sequence on the same binary
and the CSV holds shortest round-trip decimal text, so on one machine the results agree to
round-off (largest seen: 1.8e-16 relative, the oscillator's acceleration; the mtu and
continuum outputs agree to the bit). The tolerance, |fmpy - ref| <= 1e-10 max(|ref column|, 1e-300) per column, is
a round-off margin only (a rebuild of the FMU by another compiler may differ in the last
bits, which an error-controlled integrator amplifies slightly): any change of the model,
the call sequence or the input handling shows up many orders of magnitude above it.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from masters import ROOT, fmu_path

RTOL = 1e-10
FMUS = {"mtu": "mtu-fmu", "oscillator": "oscillator-fmu", "continuum": "continuum-fmu"}
EXPERIMENT_KEYS = ("startTime", "stopTime", "stepSize")


def reference_dir(name: str) -> Path:
    return ROOT / "crates" / FMUS[name] / "reference"


def read_experiment(path: Path) -> tuple[dict, dict]:
    with open(path, newline="") as f:
        rows = {r["name"].strip(): r["value"].strip() for r in csv.DictReader(f)}
    experiment = {k: float(rows.pop(k)) for k in EXPERIMENT_KEYS}
    return experiment, rows


def read_table(path: Path) -> tuple[list, np.ndarray]:
    with open(path, newline="") as f:
        reader = csv.reader(f)
        names = [n.strip() for n in next(reader)]
        rows = [[float(x) for x in r] for r in reader if r]
    return names, np.array(rows)


def start_values(md, params: dict) -> dict:
    types = {v.name: v.type for v in md.modelVariables}
    out = {}
    for k, text in params.items():
        t = types[k]
        out[k] = float(text) if t == "Real" else (text in ("1", "true") if t == "Boolean" else int(text))
    return out


@pytest.mark.parametrize("name", list(FMUS))
def test_fmpy_reproduces_the_reference_results(name):
    from fmpy import read_model_description, simulate_fmu

    d = reference_dir(name)
    experiment, params = read_experiment(d / "experiment.csv")
    in_names, in_rows = read_table(d / "input.csv")
    ref_names, ref = read_table(d / f"{name}_ref.csv")
    assert in_names[0] == "time" and ref_names[0] == "time"
    assert len(ref) <= 300, "reference files stay small"

    path = fmu_path(name)
    md = read_model_description(str(path))
    outputs = ref_names[1:]
    declared = [v.name for v in md.modelVariables if v.causality == "output"]
    assert sorted(outputs) == sorted(declared), "the reference lists every output"

    signals = np.array(
        [tuple(r) for r in in_rows], dtype=[(n, np.float64) for n in in_names]
    )
    h = experiment["stepSize"]
    res = simulate_fmu(
        str(path),
        start_time=experiment["startTime"],
        stop_time=experiment["stopTime"],
        step_size=h,
        output_interval=h,
        start_values=start_values(md, params),
        input=signals,
        output=outputs,
    )
    assert len(res) == len(ref), (len(res), len(ref))
    np.testing.assert_array_equal(res["time"], ref[:, 0])
    worst = []
    for j, out in enumerate(outputs, start=1):
        got = np.asarray(res[out], dtype=np.float64)
        want = ref[:, j]
        scale = max(np.max(np.abs(want)), 1e-300)
        dev = np.max(np.abs(got - want)) / scale
        worst.append((dev, out))
        assert dev <= RTOL, f"{name}.{out}: max |fmpy - ref| / max |ref| = {dev:.3e}"
    print(f"{name}: largest relative deviation {max(worst)[0]:.3e} ({max(worst)[1]})")


@pytest.mark.parametrize("name", list(FMUS))
def test_reference_results_show_the_response_to_the_input(name):
    """The reference is not a flat line: the outputs named below change after the input
    switches (so a reference of an FMU that ignores its input would fail here)."""
    d = reference_dir(name)
    names, ref = read_table(d / f"{name}_ref.csv")
    col = {n: ref[:, i] for i, n in enumerate(names)}
    t = col["time"]
    if name == "oscillator":
        # force 5 mN on from 0.25 s: the mass is pulled towards smaller position.
        before, after = col["position"][t <= 0.25], col["position"][t >= 0.5]
        assert np.ptp(before) < 1e-12 * max(abs(before[0]), 1.0)
        assert after.min() < before[0] - 1e-3
    else:
        # excitation on at 0.125 s: activation and force rise.
        assert np.all(col["activation"][t <= 0.125] < 0.05)
        assert np.max(col["activation"]) > 0.5
        assert np.max(col["force"]) > 2.0 * abs(col["force"][0]) + 1e-9

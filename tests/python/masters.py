"""Shared helpers of the cross-master tests (test_fmpy_mtu.py, test_libcosim_chapter3.py).

- `fmu_path(name)`: dist/<name>.fmu, packaged with `cargo xtask dist` if it is missing,
- `run_master(script, out_dir)`: runs a Rhai scenario with the Rust master `musclesim`
  (`cargo run -p musclesim -- run <script> --out <out_dir>`, or the binary named by the
  environment variable `MUSCLESIM`, from the repository root, so the scenario's `dist/...`
  paths resolve); the scenario reads its input tables from and writes its CSV files to
  `out_dir`,
- `read_trace(path)`: a CSV written by the master's `write_csv` as a dict of numpy columns,
- `on_grid(trace, h)`: the samples at the communication points k h,
- `square_wave_on_grid(...)`: the library's square-wave convention evaluated per
  communication interval (the value a master holds over `[t_k, t_k + h)`),
- `max_rel_diff(a, b)`: the comparison metric of these tests.
"""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"
SCENARIOS = Path(__file__).resolve().parent / "scenarios"


def fmu_path(name: str) -> Path:
    """dist/<name>.fmu, built with `cargo xtask dist --only <name>` when missing."""
    path = DIST / f"{name}.fmu"
    if not path.exists() or os.environ.get("FMU_REBUILD"):
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("dist/ has no FMU and cargo is not available to build it")
        subprocess.run([cargo, "xtask", "dist", "--only", name], cwd=ROOT, check=True)
    return path


def run_master(script: str, out_dir: Path) -> None:
    """Run tests/python/scenarios/<script> with musclesim; outputs go to out_dir."""
    fmu_path("mtu")
    fmu_path("oscillator")
    args = ["run", str(SCENARIOS / script), "--out", str(out_dir), "--jobs", "1"]
    if os.environ.get("MUSCLESIM"):  # a prebuilt binary (optional)
        cmd = [os.environ["MUSCLESIM"]] + args
    else:
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("cargo is not available to run the Rust master")
        cmd = [cargo, "run", "--quiet", "-p", "musclesim", "--"] + args
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, f"musclesim failed:\n{out.stdout}\n{out.stderr}"


def read_trace(path: Path) -> dict:
    """Columns of a CSV with a header row (the master's trace or an fmpy result)."""
    text = Path(path).read_text()
    assert not text.startswith("# PARTIAL"), text.splitlines()[0]
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=float)
    return {n: np.asarray(data[n]) for n in data.dtype.names}


def on_grid(trace: dict, h: float) -> dict:
    """The samples of a trace at the communication points k h (first sample per point).
    musclesim before 235dd63 accumulated t += h and could end a 10^4-step run with an extra
    step of ~1e-12 s before the stop time; such a sliver is dropped here."""
    k = np.rint(trace["time"] / h)
    assert np.all(np.abs(trace["time"] - k * h) < 1e-9), "a sample off the grid"
    keep = np.append(True, np.diff(k) != 0)
    assert np.array_equal(k[keep], np.arange(len(k[keep]))), "a grid point is missing"
    return {n: c[keep] for n, c in trace.items()}


def square_wave_on_grid(t: np.ndarray, frequency: float, duty: float, amplitude: float,
                        phase: float) -> np.ndarray:
    """`muscle::excitation::SquareWave` (on while frac(f t - phase) < duty) at the
    midpoint of each interval [t_k, t_k+1): the value held over that communication step."""
    h = np.diff(t)
    mid = t[:-1] + 0.5 * h
    x = np.mod(frequency * mid - phase, 1.0)
    u = np.where(x < duty, amplitude, 0.0)
    return np.append(u, u[-1])


def max_rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| over the trace, relative to max |b| over the trace (a trace that passes
    through zero, like force or work, has no pointwise relative error there)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b))
    scale = np.max(np.abs(b))
    assert scale > 0.0
    return float(np.max(np.abs(a - b)) / scale)

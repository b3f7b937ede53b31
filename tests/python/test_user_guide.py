"""The user guide (docs/using-the-fmus.md) stays true.

- Every script in examples/python/ runs as a user runs it (`python X.py OUT_DIR`), writes its
  picture, and its numbers are checked: work loops closed and counter-clockwise where the
  work is positive, with the enclosed area equal to the FMU's `work` output; efficiencies in
  (0, 1) with E - integral of H = W (U10: more, it drops Wdot while lengthening); the mass
  effect in the right direction (W* independent of scale without mass, falling with scale
  with mass); the fmpy and libcosim couplings equal; a restored FMU state continuing bit for
  bit; a user preset reproducing its m_m and F0.
- Every example has checks here, and the guide embeds every example's picture.
- The guide's own code blocks run: the fmpy quick start (same numbers as work_loop.py), the
  repacking of a preset into a copy of the FMU, and the Rhai snippet that loads it and a
  parameter override in musclesim; the error messages the guide quotes are the ones the
  FMUs log for those mistakes.
- The generated reference modelDescription/<name>.md lists every variable of dist/<name>.fmu
  as fmpy reads it (name, causality, type, unit, range, start, variability, vr,
  description): an independent parser of the model description against the Rust generator.
"""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from masters import DIST, ROOT, fmu_path

EXAMPLES = ROOT / "examples" / "python"
GUIDE = ROOT / "docs" / "using-the-fmus.md"
FMUS = ["mtu", "oscillator", "continuum"]
COST_MODELS = ["b04", "h06", "lw05", "ma97", "u03", "u10"]


@pytest.fixture(scope="module", autouse=True)
def built():
    for name in FMUS:
        fmu_path(name)


_cache = {}


def result(name, tmp_path_factory):
    """run() of examples/python/<name>.py (once per pytest run), output in a temp dir."""
    if name not in _cache:
        spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        _cache[name] = module.run(tmp_path_factory.mktemp(name))
    return _cache[name]


def check_png(path):
    """A real plot: a PNG of a sensible size that is neither blank nor filled."""
    import matplotlib.image

    img = matplotlib.image.imread(str(path))
    assert img.ndim == 3 and img.shape[0] >= 300 and img.shape[1] >= 400, img.shape
    ink = np.mean(np.any(img[:, :, :3] < 0.9, axis=2))
    assert 0.02 < ink < 0.6, f"{path}: {ink:.3f} of the pixels are not white"


def shoelace(x, y):
    """Signed area of the closed polygon (x, y): > 0 when counter-clockwise."""
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def check_loop(length, force, work, rtol):
    """One sampled cycle: closed (it ends where it starts), counter-clockwise in the
    (length, force) plane exactly when the net work -closed integral of F dl is positive, and
    enclosing an area equal to `work` (the FMU's own quadrature) to rtol."""
    length, force = np.asarray(length), np.asarray(force)
    span_l, span_f = np.ptp(length), np.ptp(force)
    assert abs(length[-1] - length[0]) < 1e-6 * span_l, "the loop's length does not close"
    assert abs(force[-1] - force[0]) < 0.02 * span_f, "the loop's force does not close"
    area = shoelace(length, force)
    assert np.sign(area) == np.sign(work) and work > 0, (area, work)
    assert abs(area / work - 1.0) < rtol, (area, work)


# --- the examples ------------------------------------------------------------------------


def all_examples():
    return sorted(p.stem for p in EXAMPLES.glob("*.py"))


CHECKED = ["work_loop", "efficiency", "mass_sweep", "coupled_oscillator", "coupled_ssp_libcosim",
           "continuum_quick", "optimise_phase", "own_muscle"]


def test_every_example_is_checked_and_its_picture_is_in_the_guide():
    assert all_examples() == sorted(CHECKED)
    guide = GUIDE.read_text()
    for name in CHECKED:
        assert f"img/{name}.png" in guide, f"the guide does not show {name}.png"
        assert (ROOT / "docs" / "img" / f"{name}.png").is_file(), name
        assert f"examples/python/{name}.py" in guide, f"the guide does not name {name}.py"


@pytest.mark.parametrize("name", CHECKED)
def test_example_runs_as_a_script_and_writes_its_picture(name, tmp_path):
    out = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py"), str(tmp_path)],
                         capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    assert f"wrote {tmp_path / name}.png" in out.stdout, out.stdout
    check_png(tmp_path / f"{name}.png")


def test_work_loop(tmp_path_factory):
    r = result("work_loop", tmp_path_factory)
    check_png(r["png"])
    assert abs(r["muscle_mass"] / 5.71e-4 - 1) < 1e-9  # thesis Table 4.1
    check_loop(r["loop_length"], r["loop_force"], r["work_per_cycle"], rtol=2e-3)
    assert 0.3 * 4.89 < r["peak_force"] < 4.89  # shortening under a fraction of F0
    assert 5.0 < r["w_star"] < 30.0, r["w_star"]
    for m, e in r["metabolic_energy_per_cycle"].items():
        assert 0.0 < r["work_per_cycle"] / e < 1.0, (m, e)


def test_efficiency(tmp_path_factory):
    r = result("efficiency", tmp_path_factory)
    check_png(r["png"])
    for preset, res in r["results"].items():
        w = res["work"]
        assert w > 0, preset
        for m in COST_MODELS:
            d = res["models"][m]
            assert 0.0 < d["efficiency_abs"] <= d["efficiency"] < 1.0, (preset, m, d)
            # E = H + Wdot: over the cycle, E - integral of H is the work rate's integral
            # (trapezoidal H at 1 ms against the FMU's quadrature: 1 %)
            from_heat = (d["E"] - d["heat"]) / w
            if m == "u10":  # U10 leaves out Wdot while lengthening (eq. 6.44)
                assert from_heat > 1.01, (preset, from_heat)
                assert abs(d["E_abs"] / d["E"] - 1) < 1e-12
            else:
                assert abs(from_heat - 1.0) < 0.01, (preset, m, from_heat)
            if m == "ma97":
                assert abs(d["E_abs"] / d["E"] - 1) < 1e-12


def test_mass_sweep(tmp_path_factory):
    r = result("mass_sweep", tmp_path_factory)
    check_png(r["png"])
    s = np.array(r["scales"])
    w = r["w_star"]
    np.testing.assert_allclose(r["muscle_mass"] / r["muscle_mass"][0], s**3, rtol=1e-9)
    # massless: geometrically similar, W* the same at every scale; one mass rides on the
    # prescribed end and changes nothing
    np.testing.assert_allclose(w[0], w[0][0], rtol=1e-6)
    np.testing.assert_allclose(w[1], w[0], rtol=1e-6)
    for n in (4, 16):
        ratio = r["ratio"][n]
        assert ratio[0] > 0.9999, (n, ratio)
        assert np.all(np.diff(ratio) < 1e-6), (n, ratio)  # falls with scale
        assert ratio[s.tolist().index(100.0)] < 0.97, (n, ratio)
        assert ratio[-1] < 0.7, (n, ratio)
    assert np.max(np.abs(r["ratio"][4] - r["ratio"][16])) < 0.03  # N = 4 is close to N = 16


def test_coupled_oscillator_and_libcosim(tmp_path_factory):
    fm = result("coupled_oscillator", tmp_path_factory)
    lc = result("coupled_ssp_libcosim", tmp_path_factory)
    check_png(fm["png"])
    check_png(lc["png"])
    p = fm["p_star"]
    assert len(p) == 5
    assert abs(p[-1] / p[-2] - 1) < 1e-6  # the limit cycle
    # the library's monolithic solution of the Chapter 3 control condition is 41.64 W/kg
    # (docs/model.md); Jacobi at 1 ms with the grid-sampled off-switch is within 0.1 %
    assert abs(p[-1] / 41.64 - 1) < 1e-3, p
    np.testing.assert_allclose(lc["p_star"], p, rtol=1e-8)  # two masters, same numbers
    assert lc["muscle_mass"] == fm["muscle_mass"]
    w = fm["work"]
    n = len(fm["loop_length"]) - 1
    check_loop(fm["loop_length"], fm["loop_force"], w[-1] - w[-1 - n], rtol=5e-3)
    check_loop(lc["loop_length"], lc["loop_force"], lc["work"][-1] - lc["work"][-1 - n],
               rtol=5e-3)


def test_continuum_quick(tmp_path_factory):
    r = result("continuum_quick", tmp_path_factory)
    check_png(r["png"])
    s = np.array(r["scales"])
    masses = np.array([r["runs"][x]["mass"] for x in r["scales"]])
    np.testing.assert_allclose(masses / masses[0], s**3, rtol=1e-9)
    for x in r["scales"]:
        c = r["runs"][x]
        check_loop(c["length"], c["force"], c["work_trapezoid"], rtol=1e-9)
        # backward Euler's right-endpoint work (the FMU's output) is about 10 % lower
        assert 0.8 < c["work_output"] / c["work_trapezoid"] < 0.95, c["work_output"]
    w = r["w_star"]
    assert np.all(np.diff(w) < 0), w  # the mass effect: W* falls with scale
    assert w[-1] / w[0] > 0.97, w  # ... by less than 3 % at s = 3.5 on this mesh


def test_optimise_phase(tmp_path_factory):
    r = result("optimise_phase", tmp_path_factory)
    check_png(r["png"])
    w = r["work"]
    best = int(np.argmax(w))
    assert 0 < best < len(w) - 1, "the optimum must be inside the searched range"
    assert r["best_work"] == w[best]
    assert r["work_from_bytes"] == r["best_work"]  # serialized state: bit for bit
    assert r["work_fresh"] == r["best_work"]  # the restored prefix = the prefix run again
    # the Chapter 4 protocol's candidate (onset -5 %) is work_loop.py's steady cycle
    k = int(np.argmin(np.abs(r["phases"] + 0.05)))
    ref = result("work_loop", tmp_path_factory)["work_per_cycle"]
    assert abs(w[k] / ref - 1) < 1e-4, (w[k], ref)


def test_own_muscle(tmp_path_factory):
    r = result("own_muscle", tmp_path_factory)
    check_png(r["png"])
    m = r["muscle"]
    runs = r["runs"]
    for c in runs.values():
        assert abs(c["muscle_mass"] / m["mass"] - 1) < 1e-9, c["muscle_mass"]
        assert abs(c["max_isometric_force"] / m["max_isometric_force"] - 1) < 1e-9
    thesis, by_path, stiff = (runs["thesis curves"], runs["thesis.toml by path"],
                              runs["stiffer passive curve"])
    assert np.array_equal(thesis["force"], by_path["force"])  # the same curves, read from a file
    # the stiffer parallel elastic element: more passive force, the same net work (elastic)
    assert r["passive_force"]["stiffer passive curve"] > 2 * r["passive_force"]["thesis curves"]
    assert np.max(stiff["force"] - thesis["force"]) > 1.0
    assert abs(stiff["work"] / thesis["work"] - 1) < 1e-3
    n = len(thesis["length"])
    check_loop(thesis["length"], thesis["force"], thesis["work"], rtol=2e-3)
    assert n > 400


# --- the guide's own code ----------------------------------------------------------------


def guide_block(language, after):
    """The first ```language block of the guide after the heading line `after`."""
    text = GUIDE.read_text()
    start = text.index(after)
    m = re.search(rf"```{language}\n(.*?)```", text[start:], re.S)
    assert m, f"no {language} block after {after!r}"
    return m.group(1)


def test_quick_start_snippet_runs_and_prints_the_work_loop(tmp_path_factory):
    code = guide_block("python", "## Quick start")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    work, w_star = (float(x) for x in out.stdout.split())
    r = result("work_loop", tmp_path_factory)
    assert work == r["work_per_cycle"] and w_star == r["w_star"], (work, w_star)
    assert f"{work:.2e} J, {w_star:.1f} J/kg" in code  # the numbers in its comment


def test_preset_in_a_copy_of_the_fmu_and_the_rhai_snippet(tmp_path, tmp_path_factory):
    spec = importlib.util.spec_from_file_location("own_muscle_for_rhai", EXAMPLES / "own_muscle.py")
    own = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(own)
    (tmp_path / "my_muscle.toml").write_text(own.preset_toml(own.MUSCLE))
    (tmp_path / "dist").symlink_to(DIST)
    repack = guide_block("python", "For tools that only take `.fmu` files")
    out = subprocess.run([sys.executable, "-c", repack], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    copy = tmp_path / "mtu_my_muscle.fmu"
    assert copy.is_file()

    script = guide_block("rhai", "In a `musclesim` scenario")
    assert '"mtu_my_muscle.fmu"' in script
    script_file = tmp_path / "own.rhai"
    script_file.write_text(script.replace('"mtu_my_muscle.fmu"', f'"{copy}"'))
    args = ["run", str(script_file), "--out", str(tmp_path / "out"), "--jobs", "1"]
    if os.environ.get("MUSCLESIM"):
        cmd = [os.environ["MUSCLESIM"]] + args
    else:
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("cargo is not available to run musclesim")
        cmd = [cargo, "run", "--quiet", "-p", "musclesim", "--"] + args
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout + out.stderr
    m = re.search(r"m_m = (\S+) kg and (\S+) kg", out.stdout + out.stderr)
    assert m, out.stdout + out.stderr
    from_preset, from_parameters = float(m.group(1)), float(m.group(2))
    assert abs(from_preset / own.MUSCLE["mass"] - 1) < 1e-12, from_preset
    assert abs(from_parameters / own.MUSCLE["mass"] - 1) < 1e-4, from_parameters
    assert from_parameters != from_preset  # aspect_ratio rounded: a different path


# (start values or input rows, the message the guide quotes)
ERRORS = {
    "range": ({"tau_act": 0.0}, "value 0 for 'tau_act' (vr 217) is outside [1e-4, 10]"),
    "preset": ({"preset": "rat_soleus"},
               'invalid parameter `preset` = "rat_soleus": no such preset'),
    "tendon": ({"tendon": True, "n_masses": 0},
               "invalid parameter `tendon` = true: a tendon needs a muscle with point masses"),
    "index": ({"added_mass": 1e-4, "added_mass_index": 20},
              "invalid parameter `added_mass_index` = 20: must be in 1..=16"),
    "curves": ({"curves": "/nonexistent/curves.toml"},
               'invalid parameter `curves` = "/nonexistent/curves.toml": cannot read'),
    "input": ({"excitation": 2.0}, "value 2 for 'excitation' (vr 0) is outside [0, 1]"),
    "length": ([(0.0, 0.0, 0.0403), (0.01, 0.0, 0.0)],
               "mtu_length extrapolated from the input and its derivatives to"),
    "typo": ({"exitation": 1.0},
             "The start values for the following variables could not be set: exitation"),
}


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_the_guide_quotes_the_fmus_error_messages(case, capfd):
    from fmpy import simulate_fmu

    given, message = ERRORS[case]
    assert message in GUIDE.read_text(), f"the guide does not quote {message!r}"
    kwargs = {"start_values": given} if isinstance(given, dict) else {
        "input": np.array(given, dtype=[("time", float), ("excitation", float),
                                        ("mtu_length", float)])}
    # A discarded step's reason is logged under logStatusDiscard, which needs debug logging.
    with pytest.raises(Exception) as err:
        simulate_fmu(str(DIST / "mtu.fmu"), stop_time=0.01, output_interval=1e-3,
                     output=["force"], debug_logging=case == "length", **kwargs)
    logged = capfd.readouterr().out + str(err.value)
    assert message in logged, logged


# --- the generated reference -----------------------------------------------------------


def split_row(line):
    """Cells of a Markdown table row, with the generator's escapes (\\| \\* \\< \\` \\\\) undone."""
    cells, cur, i = [], "", 1
    while i < len(line):
        c = line[i]
        if c == "\\" and i + 1 < len(line):
            cur += line[i + 1]
            i += 2
            continue
        if c == "|":
            cells.append(cur.strip())
            cur = ""
        else:
            cur += c
        i += 1
    return cells


def reference_tables(text):
    """{variable name: {column: cell, 'causality': ...}} from modelDescription/<name>.md."""
    rows = {}
    causality, header = None, None
    for line in text.splitlines():
        m = re.match(r"## .* \(causality `(\w+)`\)", line)
        if m:
            causality, header = m.group(1), None
            continue
        if line.startswith("## "):
            causality, header = None, None
        if causality is None or not line.startswith("|"):
            continue
        cells = split_row(line)
        if header is None:
            header = cells
        elif not set(line) <= set("|-"):
            row = dict(zip(header, cells), causality=causality)
            name = row["name"].strip("`")
            assert name not in rows, f"{name} listed twice"
            rows[name] = row
    return rows


@pytest.mark.parametrize("name", FMUS)
def test_reference_lists_every_variable_as_fmpy_reads_it(name):
    import zipfile

    from fmpy import read_model_description

    fmu = DIST / f"{name}.fmu"
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
    assert xml == (ROOT / "modelDescription" / f"{name}.xml").read_text(), \
        f"dist/{name}.fmu is not the checked-in modelDescription/{name}.xml: run `cargo xtask dist`"
    md = read_model_description(str(fmu))
    rows = reference_tables((ROOT / "modelDescription" / f"{name}.md").read_text())
    assert sorted(rows) == sorted(v.name for v in md.modelVariables)
    deps = {u.variable.name: u for u in md.outputs}
    for v in md.modelVariables:
        row = rows[v.name]
        assert row["causality"] == v.causality, v.name
        assert row["type"].split(" ")[0] == v.type, v.name
        assert row["unit"] == (v.unit or ""), v.name
        lo, hi = v.min, v.max
        want = (f"[{lo}, {hi}]" if lo is not None and hi is not None else
                f">= {lo}" if lo is not None else f"<= {hi}" if hi is not None else "")
        assert row["range"] == want, v.name
        start = "" if v.start is None else (f'"{v.start}"' if v.type == "String" else v.start)
        assert row["start"] == start, v.name
        assert row["variability"] == v.variability, v.name
        assert int(row["vr"]) == v.valueReference, v.name
        assert row["description"] == (v.description or ""), v.name
        if v.causality == "output":
            u = deps[v.name]  # fmpy: None when the XML gives no dependencies (all inputs)
            names = None if u.dependencies is None else [f"`{d.name}`" for d in u.dependencies]
            want = "all inputs" if names is None else ", ".join(names) if names else "none"
            assert row["depends on"] == want, (v.name, row["depends on"])

"""libcosim (libcosimpy, a second independent FMI 2.0 master) against the Rust master on the
Chapter 3 control condition, loaded from the SSP file dist/chapter3_control.ssp.

- `CosimExecution.from_ssp_file` loads dist/chapter3_control.ssp (packed by
  `cargo xtask dist` from ssp/chapter3_control/SystemStructure.ssd and the two FMUs): the
  root fast fibre bundle (mtu.fmu, N = 0) and the Table 2.3 oscillator (oscillator.fmu with
  `use_scaling`), mtu.force -> osc.force and osc.position -> mtu.mtu_length, fixed 1 ms
  macro step from the SSD's OSP annotation,
- the excitation (1 Hz, duty of Table 2.3, u_max = 1) is a libcosim scenario: override
  events of mtu.excitation at the switch times, which a fixed-step master applies at the
  first macro step that starts at or after them, so the off-switch of each cycle
  (0.528821 s) takes effect at 0.529 s; the Rust master (musclesim, Jacobi, input_order 0,
  tests/python/scenarios/cosim_ch3_control.rhai) gets the same grid-sampled wave,
- traces of force, work, activation and oscillator position and velocity, and P* of every
  cycle, agree to 1e-6 relative; also P* with the exact off-switch (musclesim's own square
  wave with event-aligned steps) is reported next to it in docs/validation.md.
"""

import json
import math
import zipfile

import numpy as np
import pytest

from masters import (DIST, ROOT, fmu_path, max_rel_diff, on_grid, read_trace, run_master,
                     square_wave_on_grid)

H = 1e-3
STOP = 10.0
TABLE_2_3_DUTY = 0.528821  # muscle::params::TABLE_2_3_DUTY
RTOL = 1e-6
SSP = DIST / "chapter3_control.ssp"
COMPARED = [("mtu", "force"), ("mtu", "work"), ("mtu", "activation"),
            ("osc", "position"), ("osc", "velocity")]


def ssp_path():
    if not SSP.exists():
        # packed by `cargo xtask dist` (tests/run_all.sh runs it first)
        fmu_path("mtu")
        fmu_path("oscillator")
    if not SSP.exists():
        pytest.skip("dist/chapter3_control.ssp is missing: run `cargo xtask dist`")
    return SSP


def grid():
    n = int(round(STOP / H))
    return np.array([k * H for k in range(n + 1)])


def excitation_on_grid(t):
    """Table 2.3 square wave (onset at t = 0) held over each macro step [t_k, t_k + h)."""
    return square_wave_on_grid(t, 1.0, TABLE_2_3_DUTY, 1.0, 0.0)


def scenario_events(t, u):
    """libcosim override events: one at every grid time where the held value changes."""
    events = [{"time": 0.0, "value": float(u[0])}]
    for k in range(1, len(t)):
        if u[k] != u[k - 1]:
            events.append({"time": round(float(t[k]), 9), "value": float(u[k])})
    return events


def test_ssp_archive_holds_the_ssd_and_both_fmus():
    with zipfile.ZipFile(ssp_path()) as z:
        names = z.namelist()
        ssd = z.read("SystemStructure.ssd").decode()
    assert "resources/mtu.fmu" in names and "resources/oscillator.fmu" in names
    assert ssd == (ROOT / "ssp" / "chapter3_control" / "SystemStructure.ssd").read_text()
    for name in ("mtu", "oscillator"):
        with zipfile.ZipFile(ssp_path()) as z:
            assert z.read(f"resources/{name}.fmu") == fmu_path(name).read_bytes()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """(libcosim samples, musclesim trace, muscle mass) on the same 1 ms grid."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    # libcosim logs every FMI call at trace level by default; keep warnings and errors.
    log_output_level(CosimLogLevel.WARNING)

    out = tmp_path_factory.mktemp("ch3")
    t = grid()
    u = excitation_on_grid(t)
    with open(out / "excitation.csv", "w") as f:
        f.write("time,u\n")
        for tk, uk in zip(t, u):
            f.write(f"{float(tk)!r},{float(uk)!r}\n")
    scenario = out / "excitation_scenario.json"
    scenario.write_text(json.dumps({
        "description": "Chapter 3 control excitation: 1 Hz square wave, duty of Table 2.3, on the 1 ms grid",
        "defaults": {"model": "mtu", "variable": "excitation", "action": "override"},
        "events": scenario_events(t, u),
        "end": 2 * STOP,  # after the last step: the overrides stay in force to the end
    }, indent=1))

    run_master("cosim_ch3_control.rhai", out)
    master = on_grid(read_trace(out / "master.csv"), H)
    muscle_mass = float((out / "muscle_mass.txt").read_text())

    ex = CosimExecution.from_ssp_file(str(ssp_path()))
    assert ex.num_slaves() == 2
    idx = {n: ex.slave_index_from_instance_name(n) for n in ("mtu", "osc")}
    vrs = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    manip = CosimManipulator.create_scenario_manager()
    assert ex.add_manipulator(manip)
    assert ex.load_scenario(manip, str(scenario))
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)

    samples = {key: [] for key in COMPARED}
    times = []

    def sample():
        times.append(ex.status().current_time * 1e-9)
        for comp, var in COMPARED:
            samples[(comp, var)].append(obs.last_real_values(idx[comp], [vrs[comp][var]])[0])

    n = len(t) - 1
    assert ex.step(1)  # the first step also initialises the FMUs (outputs at t = 0 exist after it)
    sample()
    for _ in range(n - 1):
        assert ex.step(1), f"libcosim step failed at t = {times[-1]}"
        sample()
    cosim = {key: np.array(v) for key, v in samples.items()}
    cosim["time"] = np.array(times)
    return cosim, master, muscle_mass


def test_libcosim_ran_the_whole_grid(runs):
    cosim, master, _ = runs
    np.testing.assert_allclose(cosim["time"], master["time"][1:], rtol=0, atol=1e-9)


@pytest.mark.parametrize("comp,var", COMPARED)
def test_libcosim_trace_matches_the_rust_master_jacobi(runs, comp, var):
    cosim, master, _ = runs
    d = max_rel_diff(cosim[(comp, var)], master[f"{comp}.{var}"][1:])
    print(f"{comp}.{var}: {d:.2e}")
    assert d <= RTOL, f"{comp}.{var} differs by {d:.3e} (relative to its max)"


def cycle_p_star(time, work, mass):
    """P* of each whole cycle (W/kg): net work over the 1 s cycle / (T m_m)."""
    out = []
    for k in range(1, int(round(STOP)) + 1):
        i0 = int(np.argmin(np.abs(time - (k - 1))))
        i1 = int(np.argmin(np.abs(time - k)))
        assert abs(time[i0] - (k - 1)) < 1e-9 and abs(time[i1] - k) < 1e-9
        out.append((work[i1] - work[i0]) / (1.0 * mass))
    return np.array(out)


def test_p_star_of_every_cycle_matches_and_is_the_control_condition(runs):
    cosim, master, mass = runs
    # libcosim's trace starts after the first step; the work at t = 0 is 0 on both sides.
    assert master["mtu.work"][0] == 0.0
    c_time = np.append(0.0, cosim["time"])
    c_work = np.append(0.0, cosim[("mtu", "work")])
    p_cosim = cycle_p_star(c_time, c_work, mass)
    p_master = cycle_p_star(master["time"], master["mtu.work"], mass)
    rel = np.abs(p_cosim / p_master - 1.0)
    assert rel.max() <= RTOL, (p_cosim, p_master)
    # the last cycle is the limit cycle of the control condition (thesis: P* = 42 W/kg;
    # docs/model.md reports the library's value): net positive work, periodic to 1e-3
    assert 30.0 < p_master[-1] < 50.0, p_master
    assert abs(p_master[-1] / p_master[-2] - 1.0) < 1e-3, p_master
    print(f"\nP* per cycle (W/kg), libcosim: {p_cosim}\nmusclesim: {p_master}\nmax rel diff {rel.max():.2e}")

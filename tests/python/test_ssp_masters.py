"""dist/chapter3_control.ssp in two more masters, against the Rust master's P* of the
Chapter 3 control condition (root fast fibre bundle N = 0 driving the Table 2.3 oscillator,
1 Hz, u_max = 1, Table 2.3 duty on the 1 ms grid; tests/python/scenarios/cosim_ch3_control.rhai):

- the Ecos engine (PyPI `ecospy`, needs Debian `libtbb12`) loads the SSP and applies its one
  parameter set `chapter3_control` (both components' bindings carry that name: Ecos applies
  one named set to the whole system);
- fmu-manipulation-toolbox builds an FMU container from the SSP. Its SSP import (marked
  alpha) reads the components and connections but ignores ParameterBindings and unconnected
  inputs, so the test hands the SSP's parameter set to the container as the container's own
  start values and exposes `mtu.excitation` as a container input; the container then runs
  in fmpy, which drives the excitation.

P* of every cycle must agree with the Rust master's within 0.1 %.
"""

import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from masters import on_grid, read_trace, run_master
from test_libcosim_chapter3 import (H, STOP, cycle_p_star, excitation_on_grid, grid,
                                    ssp_path)

RTOL_P_STAR = 1e-3
PARAMETER_SET = "chapter3_control"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"


def ssp_parameters():
    """{component: [(name, kind, value string)]} of the SSP's one parameter set."""
    with zipfile.ZipFile(ssp_path()) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    out = {}
    for comp in root.iter(f"{SSD}Component"):
        sets = list(comp.iter(f"{SSV}ParameterSet"))
        assert [s.get("name") for s in sets] == [PARAMETER_SET], comp.get("name")
        params = []
        for p in sets[0].iter(f"{SSV}Parameter"):
            (typed,) = list(p)
            params.append((p.get("name"), typed.tag.replace(SSV, ""), typed.get("value")))
        out[comp.get("name")] = params
    return out


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    out = tmp_path_factory.mktemp("ch3_master")
    t = grid()
    with open(out / "excitation.csv", "w") as f:  # the grid-sampled wave the script reads
        f.write("time,u\n")
        for tk, uk in zip(t, excitation_on_grid(t)):
            f.write(f"{float(tk)!r},{float(uk)!r}\n")
    run_master("cosim_ch3_control.rhai", out)
    trace = on_grid(read_trace(out / "master.csv"), H)
    mass = float((out / "muscle_mass.txt").read_text())
    return cycle_p_star(trace["time"], trace["mtu.work"], mass), mass


def test_the_ssp_has_one_parameter_set_and_consistent_start_values():
    p = ssp_parameters()
    assert set(p) == {"mtu", "osc"}
    mtu = dict((n, v) for n, _, v in p["mtu"])
    osc = dict((n, v) for n, _, v in p["osc"])
    # the connected pair osc.position -> mtu.mtu_length starts at the same value
    assert float(mtu["mtu_length"]) == float(osc["initial_position"]) == 0.02


# Ecos runs in a child process: its bundled native libraries and libcosimpy's cannot share
# one process (loading libcosim after ecospy crashes it), and the suite loads both.
ECOS_RUN = r"""
import json, sys
from ecospy import EcosSimulation
ssp, h, parameter_set = sys.argv[1], float(sys.argv[2]), sys.argv[3]
u = json.loads(sys.stdin.read())
out = {}
with EcosSimulation(step_size=h, ssp_path=ssp) as sim:
    out["init"] = bool(sim.init(parameter_set=parameter_set))
    out["n_masses"] = sim.get_integer("mtu::n_masses")
    out["preset"] = sim.get_string("mtu::preset")
    out["use_scaling"] = bool(sim.get_bool("osc::use_scaling"))
    out["muscle_mass"] = sim.get_real("mtu::muscle_mass")
    work = [0.0]
    for uk in u:
        sim.set_real("mtu::excitation", uk)
        sim.step(1)
        work.append(sim.get_real("mtu::work"))
    out["work"] = work
    out["time"] = sim.get_time()
print("ECOS_RESULT " + json.dumps(out))
"""


def test_ecos_runs_the_ssp_with_its_parameter_set(master):
    p_master, mass = master
    t = grid()
    u = [float(x) for x in excitation_on_grid(t)[:-1]]
    run = subprocess.run([sys.executable, "-c", ECOS_RUN, str(ssp_path()), repr(H), PARAMETER_SET],
                         input=json.dumps(u), capture_output=True, text=True, timeout=600)
    lines = [ln for ln in run.stdout.splitlines() if ln.startswith("ECOS_RESULT ")]
    assert run.returncode == 0 and lines, f"ecospy failed:\n{run.stdout[-2000:]}\n{run.stderr[-2000:]}"
    r = json.loads(lines[-1][len("ECOS_RESULT "):])
    assert r["init"]
    # the set reached both components
    assert r["n_masses"] == 0 and r["preset"] == "fibre_bundle_fast" and r["use_scaling"], r
    assert r["muscle_mass"] == pytest.approx(mass, rel=1e-12)
    assert r["time"] == pytest.approx(STOP, abs=1e-9)
    p_ecos = cycle_p_star(t, np.array(r["work"]), mass)
    rel = np.abs(p_ecos / p_master - 1.0)
    print(f"\nP* per cycle (W/kg), Ecos: {p_ecos}\nmusclesim: {p_master}\nmax rel diff {rel.max():.2e}")
    assert rel.max() <= RTOL_P_STAR, (p_ecos, p_master)


@pytest.fixture(scope="module")
def container(tmp_path_factory):
    """The FMU container built by fmu-manipulation-toolbox from the SSP (path)."""
    from fmu_manipulation_toolbox.assembly import Assembly

    d = tmp_path_factory.mktemp("container")
    shutil.copy(ssp_path(), d / "chapter3_control.ssp")
    asm = Assembly("chapter3_control.ssp", fmu_directory=d, default_step_size=H,
                   default_auto_input=False, default_auto_output=False)
    root = asm.root
    fmu_of = {}
    for name in root.fmu_names_list:
        fmu_of["mtu" if "mtu" in name else "osc"] = name
    assert len(fmu_of) == 2, root.fmu_names_list
    for comp, params in ssp_parameters().items():
        for name, kind, value in params:
            root.add_start_value(fmu_of[comp], name, value)
    root.add_input("excitation", fmu_of["mtu"], "excitation")
    for var in ("work", "force"):
        root.add_output(fmu_of["mtu"], var, var)
    root.add_output(fmu_of["osc"], "position", "position")
    asm.make_fmu()
    path = d / "chapter3_control.fmu"
    assert path.exists(), list(d.iterdir())
    return path


def test_fmu_container_runs_the_ssp(master, container):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    p_master, mass = master
    md = read_model_description(str(container))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(container))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ch3")
    t = grid()
    u = excitation_on_grid(t)
    work = [0.0]
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["excitation"]], [float(u[0])])
        fmu.exitInitializationMode()
        for k in range(len(t) - 1):
            fmu.setReal([vr["excitation"]], [float(u[k])])
            fmu.doStep(currentCommunicationPoint=float(t[k]), communicationStepSize=H)
            work.append(fmu.getReal([vr["work"]])[0])
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzip, ignore_errors=True)
    p_cont = cycle_p_star(t, np.array(work), mass)
    rel = np.abs(p_cont / p_master - 1.0)
    print(f"\nP* per cycle (W/kg), container: {p_cont}\nmusclesim: {p_master}\nmax rel diff {rel.max():.2e}")
    assert rel.max() <= RTOL_P_STAR, (p_cont, p_master)

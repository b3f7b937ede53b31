"""OpenSim 4.6 cross-check of our U10 and B04 metabolic models.

Our models are the pure functions `muscle::metabolics::{u10, b04}`, evaluated through the
example `crates/muscle/examples/metabolic_rates.rs` (CSV in, CSV out). OpenSim's are
`Umberger2010MuscleMetabolicsProbe` and `Bhargava2004MuscleMetabolicsProbe` of the PyPI
wheel `opensim==4.6`, attached to a one-muscle model:

* ground --SliderJoint(x)--> body; a `Millard2012EquilibriumMuscle` whose path runs from
  the ground origin to the body origin, so the path length is the coordinate `x`;
* rigid tendon (`ignore_tendon_compliance = true`), pennation 0, fibre damping 0: the fibre
  length is exactly `x - tendon_slack_length` and the fibre velocity exactly `xdot`, so a
  state is set by `x`, `xdot` and the activation state; the excitation is set with
  `Model.setControls` (no controller); `minimum_activation = 0` so `a = 0` is reachable;
* the body's mass is the muscle mass `m_m`, so that OpenSim's whole-body basal rate
  `basal_coefficient * mass^basal_exponent` (with 0.0225 and 1) equals our B04
  `H_basal = 0.0225 m_m` (spec section 8).

Every grid state is realized, OpenSim's own muscle quantities (activation, excitation,
fibre length, velocity, active/passive fibre force, `F_A`) are read back, and the same
numbers are fed to our functions; the probes' totals are compared with ours to 1e-6
relative (`|ours - OpenSim| <= 1e-6 |OpenSim| + 1e-9 W`; the absolute term only matters
where a clamp makes E exactly 0). Each probe is attached twice: with
`mechanical_work_rate_on = true` it reports `E`, with `false` the (clamped) heat `H`.

Grid: l^ = 0.6, 0.9, 1.0, 1.2, 1.45, 1.6 (both U10 length branches; all four pieces of
B04's L(l^)); v = -6, -3, -0.5, 0, 0.5, 3 l0/s (shortening, isometric, lengthening;
-6 l0/s exercises OpenSim's slow-twitch cap); a = 0, 0.05, 0.5, 1 and u = 0, 0.3, 1
(u > a and u <= a branches of U10's A); fast and slow fibres; four clamp variants (none,
heat floor, no negative power, both).

Options, OpenSim side (every one is set explicitly) and ours:

| OpenSim property | U10 | B04 | our side |
|---|---|---|---|
| `activation_maintenance_rate_on` / `activation_rate_on`, `maintenance_rate_on` | true | true | always on |
| `shortening_rate_on` | true | true | always on |
| `basal_rate_on`, `basal_coefficient`, `basal_exponent` | false | true, 0.0225, 1 (body mass = m_m) | U10: none; B04: 0.0225 m_m |
| `mechanical_work_rate_on` | true (E) / false (H) | true (E) / false (H) | `Rates.e` / `Rates.heat` |
| `enforce_minimum_heat_rate_per_muscle` | variant | variant | `MetabolicOptions.heat_floor_1w_per_kg` |
| `forbid_negative_total_power` | variant | variant | `MetabolicOptions.no_negative_power` |
| `include_negative_mechanical_work` | false (U10 as published: Wdot = 0 and alpha_L = 0.3 alpha_S,ST while lengthening) | true | U10 eq. 6.44-6.45; B04 E = H + Wdot |
| `use_Bhargava_recruitment_model` | false (`ratio_slow_twitch_fibers` used as is) | (no such option: always on) | pure fibre types |
| `use_force_dependent_shortening_prop_constant` | - | true (alpha = 0.16 F_iso + 0.18 F / 0.157 F) | eq. 6.16 |
| `normalized_fiber_length_dependence_on_maintenance_rate` | - | piecewise linear (0, 0.5) (0.5, 0.5) (1, 1) (1.5, 0) (2, 0) | eq. 6.14 |
| `aerobic_factor` | 1.0 fast, 1.5 slow | - | S of U03/U10 |
| `ratio_slow_twitch_fibers` | 0 fast, 1 slow | 0 fast, 1 slow | `FibreType` |
| `activation_constant_*`, `maintenance_constant_*` | - | 133 / 40, 111 / 74 | B04Params |
| muscle mass | fast: `specific_tension` 0.25 MPa, `density` 1059.7 kg/m^3 (m = F0 l0 rho / sigma); slow: `use_provided_muscle_mass`, 0.3 kg | same | `MuscleProps.mass` = the same number |
| `muscle_effort_scaling_factor` | 1 | 1 | - |
| `report_total_metabolics_only` | true | true | - |

Differences found, and how each is bridged (nothing is tuned; every transform is exact):

1. U10 fibre speeds. OpenSim takes `v0,fast = Vmax` and `v0,slow = Vmax / 2.5` from the
   muscle's `max_contraction_velocity` (l0/s); the thesis fixes v0,fast = 10 and
   v0,slow = 5 (ratio 2). Slow shortening and all lengthening (alpha_L = 0.3 * 100 /
   v0,slow, for both fibre types) use v0,slow; fast shortening uses v0,fast. A pure muscle
   uses one of them per branch, so OpenSim's `Vmax` is set to 10 l0/s for fast-fibre
   shortening states and 12.5 l0/s for every other state. (`Vmax` also changes the
   Millard force-velocity value, hence the force; our side gets OpenSim's force.)
2. U10 slow shortening cap: OpenSim caps `alpha_S,ST (-v/l0)` at 100 W/kg (i.e. from
   -v > 5 l0/s); the thesis has no cap, and `MetabolicOptions` has no option for it. The
   test adds OpenSim's cap to our result: H_os = H_ours - m_m S A^2 g (20 (-v/l0) - 100)
   with g = F_A for l^ > 1, else 1 (only at v = -6 l0/s, slow fibres; no clamp is active in
   those states, which the test checks, so the correction adds to E as well).
3. U10 mechanical power: OpenSim uses the *active* fibre force, Wdot = -F_act v; our
   `MuscleState.force` is set to OpenSim's active fibre force for U10 (U10's heat does not
   use the force).
4. B04 recruitment: OpenSim always splits the excitation into u_slow = r sin(pi u / 2) and
   u_fast = (1 - r)(1 - cos(pi u / 2)) (Bhargava's recruitment model, no option); ours uses
   u_fast = u (fast) or u_slow = u (slow). Our state gets the recruited excitation
   u' = 1 - cos(pi u / 2) (fast) or sin(pi u / 2) (slow); u enters our B04 only through
   u_fast / u_slow and phi.
5. B04 activation-heat decay: OpenSim 4.6 uses `decay_function_value = 1` instead of
   phi = 0.06 + exp(-t_stim u / tau_phi). Our state gets t_stim = tau_phi ln(1/0.94) / u',
   which makes phi = 1 (t_stim is irrelevant when u' = 0, where H_act = 0).
6. B04 forces: OpenSim's alpha uses the total fibre force F_act + F_pas, its Wdot the active
   force only. Our `MuscleState.force` is the total fibre force (so H matches exactly),
   and the test adds OpenSim's work-rate difference to our E: E_os = E_ours + F_pas v
   (clamps off). With a clamp on, Wdot enters the clamp, so those comparisons use the states
   with F_pas = 0 (l^ <= 1, where the Millard passive curve is exactly 0).
7. B04 basal rate and the clamps: both sides clamp the muscle's own heat and add the basal
   rate afterwards (ours since the lead moved `H_basal` outside the clamps to match OpenSim;
   before that our clamps included it and E differed by exactly H_basal wherever a clamp
   acted). The test still counts the states where a clamp acts on one side only: there must
   be none.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

import opensim as osim  # PyPI opensim==4.6, pinned in requirements.txt

osim.Logger.removeFileSink()  # no opensim.log in the working directory
osim.Logger.setLevelString("warn")

ROOT = Path(__file__).resolve().parents[2]

REL = 1e-6
ABS = 1e-9  # W

L0 = 0.125  # m, optimal fibre length (binary-exact, so l^ = 1 is hit exactly)
F0 = 1000.0  # N
TENDON_SLACK = 0.0625  # m (rigid tendon; binary-exact)
SIGMA = 0.25e6  # Pa, specific tension
RHO = 1059.7  # kg/m^3
SLOW_MASS = 0.3  # kg, provided muscle mass for the slow muscle
B04_BASAL = 0.0225  # W/kg (spec section 8)
B04_PHI_TARGET = 1.0  # OpenSim's decay_function_value
TAU_PHI = {"fast": 0.025, "slow": 0.045}  # s
UMB_S = {"fast": 1.0, "slow": 1.5}

L_NORM = [0.6, 0.9, 1.0, 1.2, 1.45, 1.6]
V_REL = [-6.0, -3.0, -0.5, 0.0, 0.5, 3.0]  # l0/s
ACT = [0.0, 0.05, 0.5, 1.0]
EXC = [0.0, 0.3, 1.0]
FIBRES = ["fast", "slow"]
VARIANTS = [(False, False), (True, False), (False, True), (True, True)]  # (floor, no_neg)


def muscle_mass(fibre: str) -> float:
    return F0 / SIGMA * RHO * L0 if fibre == "fast" else SLOW_MASS


def opensim_vmax(fibre: str, v: float) -> float:
    """Difference 1: OpenSim's max_contraction_velocity that reproduces the thesis's fibre
    speeds on the branch the state uses."""
    return 10.0 if (fibre == "fast" and v < 0.0) else 12.5


# ------------------------------------------------------------------------------------
# OpenSim side
# ------------------------------------------------------------------------------------


class OpenSimRig:
    """One-muscle model with 16 probes: {U10, B04} x 4 clamp variants x {E, H}."""

    def __init__(self, fibre: str, vmax: float):
        self.fibre = fibre
        self.mass = muscle_mass(fibre)
        ratio_slow = 0.0 if fibre == "fast" else 1.0
        m = osim.Model()
        m.setName(f"metabolics_{fibre}_{vmax}")
        body = osim.Body("slider_body", self.mass, osim.Vec3(0), osim.Inertia(1e-4))
        m.addBody(body)
        joint = osim.SliderJoint("slider", m.getGround(), body)
        m.addJoint(joint)
        self.coord = joint.updCoordinate()
        self.coord.setName("x")
        self.coord.setRangeMin(0.0)
        self.coord.setRangeMax(1.0)
        mus = osim.Millard2012EquilibriumMuscle("mus", F0, L0, TENDON_SLACK, 0.0)
        mus.set_ignore_tendon_compliance(True)
        mus.set_fiber_damping(0.0)
        mus.set_minimum_activation(0.0)
        mus.set_max_contraction_velocity(vmax)
        mus.addNewPathPoint("origin", m.getGround(), osim.Vec3(0))
        mus.addNewPathPoint("insertion", body, osim.Vec3(0))
        m.addForce(mus)
        self.probes = {}
        for floor, no_neg in VARIANTS:
            for with_work in (True, False):
                key = ("u10", floor, no_neg, with_work)
                p = osim.Umberger2010MuscleMetabolicsProbe()
                p.setName("u10_%d%d%d" % (floor, no_neg, with_work))
                p.set_activation_maintenance_rate_on(True)
                p.set_shortening_rate_on(True)
                p.set_basal_rate_on(False)
                p.set_mechanical_work_rate_on(with_work)
                p.set_enforce_minimum_heat_rate_per_muscle(floor)
                p.set_forbid_negative_total_power(no_neg)
                p.set_include_negative_mechanical_work(False)
                p.set_use_Bhargava_recruitment_model(False)
                p.set_aerobic_factor(UMB_S[fibre])
                p.set_muscle_effort_scaling_factor(1.0)
                p.set_report_total_metabolics_only(True)
                if fibre == "fast":
                    p.addMuscle("mus", ratio_slow)
                else:
                    p.addMuscle("mus", ratio_slow, SLOW_MASS)
                m.addProbe(p)
                self.probes[key] = p

                key = ("b04", floor, no_neg, with_work)
                p = osim.Bhargava2004MuscleMetabolicsProbe()
                p.setName("b04_%d%d%d" % (floor, no_neg, with_work))
                p.set_activation_rate_on(True)
                p.set_maintenance_rate_on(True)
                p.set_shortening_rate_on(True)
                p.set_basal_rate_on(True)
                p.set_basal_coefficient(B04_BASAL)
                p.set_basal_exponent(1.0)
                p.set_mechanical_work_rate_on(with_work)
                p.set_enforce_minimum_heat_rate_per_muscle(floor)
                p.set_forbid_negative_total_power(no_neg)
                p.set_include_negative_mechanical_work(True)
                p.set_use_force_dependent_shortening_prop_constant(True)
                p.set_muscle_effort_scaling_factor(1.0)
                p.set_report_total_metabolics_only(True)
                fl = osim.PiecewiseLinearFunction()
                for x, y in [(0.0, 0.5), (0.5, 0.5), (1.0, 1.0), (1.5, 0.0), (2.0, 0.0)]:
                    fl.addPoint(x, y)
                p.set_normalized_fiber_length_dependence_on_maintenance_rate(fl)
                # addMuscle(name, ratio_slow, act_slow, act_fast, maint_slow, maint_fast[, mass])
                if fibre == "fast":
                    p.addMuscle("mus", ratio_slow, 40.0, 133.0, 74.0, 111.0)
                else:
                    p.addMuscle("mus", ratio_slow, 40.0, 133.0, 74.0, 111.0, SLOW_MASS)
                m.addProbe(p)
                self.probes[key] = p
        # the per-muscle parameters can only be edited by name once the probes are connected
        m.finalizeConnections()
        if fibre == "fast":
            for p in self.probes.values():
                p.useCalculatedMass("mus")
                p.setSpecificTension("mus", SIGMA)
                p.setDensity("mus", RHO)
        self.model = m
        self.muscle = mus
        self.state = m.initSystem()
        # the probes use the same muscle mass as our side
        self.probe_masses = [p.getMuscleMass("mus") for p in self.probes.values()]

    def evaluate(self, l_norm: float, v_rel: float, a: float, u: float) -> dict:
        m, s, mus = self.model, self.state, self.muscle
        self.coord.setValue(s, TENDON_SLACK + l_norm * L0, False)
        self.coord.setSpeedValue(s, v_rel * L0)
        mus.setActivation(s, a)
        m.realizeVelocity(s)
        controls = m.updControls(s)
        controls.set(0, u)
        m.setControls(s, controls)
        m.realizeReport(s)
        out = {
            "a": mus.getActivation(s),
            "u": mus.getControl(s),
            "l": mus.getFiberLength(s),
            "v": mus.getFiberVelocity(s),
            "f_act": mus.getActiveFiberForce(s),
            "f_pas": mus.getPassiveFiberForce(s),
            "f_a": mus.getActiveForceLengthMultiplier(s),
        }
        for key, p in self.probes.items():
            out[key] = p.getProbeOutputs(s).get(0)
        return out


# ------------------------------------------------------------------------------------
# Our side
# ------------------------------------------------------------------------------------


def metabolic_rates_binary() -> Path:
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.fail("cargo is needed to build crates/muscle/examples/metabolic_rates.rs")
    out = subprocess.run(
        [cargo, "build", "--quiet", "-p", "muscle", "--example", "metabolic_rates",
         "--message-format=json"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "metabolic_rates":
            return Path(msg["executable"])
    pytest.fail("cargo did not report the metabolic_rates executable")


OURS_COLUMNS = ["model", "fibre", "l0", "f0", "mass", "edot0", "heat_floor",
                "no_negative_power", "a", "u", "l", "v", "force", "f_a", "t_stim"]


def run_ours(rows: list[dict]) -> list[dict]:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=OURS_COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    proc = subprocess.run([str(metabolic_rates_binary())], input=buf.getvalue(),
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = list(csv.DictReader(io.StringIO(proc.stdout)))
    assert len(out) == len(rows)
    return [{k: (v if k == "model" else float(v)) for k, v in r.items()} for r in out]


def b04_recruited(fibre: str, u: float) -> float:
    """Difference 4: OpenSim's recruited excitation of a pure fast or slow muscle."""
    return 1.0 - math.cos(0.5 * math.pi * u) if fibre == "fast" else math.sin(0.5 * math.pi * u)


def b04_t_stim(fibre: str, u_rec: float) -> float:
    """Difference 5: t_stim that makes phi = 0.06 + exp(-t_stim u / tau) equal to 1."""
    if u_rec <= 0.0:
        return 0.0
    return TAU_PHI[fibre] * math.log(1.0 / (B04_PHI_TARGET - 0.06)) / u_rec


def u10_slow_cap_correction(fibre: str, os_state: dict) -> float:
    """Difference 2: OpenSim's 100 W/kg cap on the slow shortening heat (W, <= 0)."""
    if fibre != "slow":
        return 0.0
    w = -os_state["v"] / L0
    excess = 20.0 * w - 100.0
    if w <= 0.0 or excess <= 0.0:
        return 0.0
    u, a = os_state["u"], os_state["a"]
    big_a = max(u if u > a else 0.5 * (u + a), 0.0)
    g = os_state["f_a"] if os_state["l"] / L0 > 1.0 else 1.0
    return -muscle_mass(fibre) * UMB_S[fibre] * big_a**2 * g * excess


# ------------------------------------------------------------------------------------
# The comparison
# ------------------------------------------------------------------------------------


@dataclass
class Case:
    fibre: str
    l_norm: float
    v_rel: float
    a: float
    u: float
    os: dict


@pytest.fixture(scope="module")
def rigs() -> dict:
    return {}


@pytest.fixture(scope="module")
def cases(rigs) -> list[Case]:
    out = []
    for fibre in FIBRES:
        for l_norm in L_NORM:
            for v_rel in V_REL:
                vmax = opensim_vmax(fibre, v_rel)
                rig = rigs.get((fibre, vmax))
                if rig is None:
                    rig = rigs[(fibre, vmax)] = OpenSimRig(fibre, vmax)
                for a in ACT:
                    for u in EXC:
                        os_state = rig.evaluate(l_norm, v_rel, a, u)
                        out.append(Case(fibre, l_norm, v_rel, a, u, os_state))
    return out


def ours_row(model: str, c: Case, floor: bool, no_neg: bool) -> dict:
    o = c.os
    row = {"model": model, "fibre": c.fibre, "l0": L0, "f0": F0, "mass": muscle_mass(c.fibre),
           "edot0": 10.0, "heat_floor": int(floor), "no_negative_power": int(no_neg),
           "a": o["a"], "u": o["u"], "l": o["l"], "v": o["v"], "f_a": o["f_a"], "t_stim": 0.0}
    if model == "u10":
        row["force"] = o["f_act"]  # difference 3
    else:
        row["force"] = o["f_act"] + o["f_pas"]  # difference 6
        row["u"] = b04_recruited(c.fibre, o["u"])  # difference 4
        row["t_stim"] = b04_t_stim(c.fibre, row["u"])  # difference 5
    return row


def close(ours: float, theirs: float) -> bool:
    return abs(ours - theirs) <= REL * abs(theirs) + ABS


def rel_err(ours: float, theirs: float) -> float:
    return abs(ours - theirs) / max(abs(theirs), ABS)


def test_states_are_set_exactly(cases, rigs):
    """OpenSim realizes the requested state: l, v, a, u as set (rigid tendon, no pennation)."""
    assert len(cases) == len(FIBRES) * len(L_NORM) * len(V_REL) * len(ACT) * len(EXC)
    for rig in rigs.values():
        assert rig.probe_masses == pytest.approx([muscle_mass(rig.fibre)] * 16, rel=1e-14)
    for c in cases:
        o = c.os
        assert o["l"] == pytest.approx(c.l_norm * L0, rel=1e-12)
        assert o["v"] == pytest.approx(c.v_rel * L0, rel=1e-12, abs=1e-15)
        assert o["a"] == c.a and o["u"] == c.u
    # the grid covers what the issue asks: shortening, lengthening, isometric; l^ < 1 and > 1
    assert {math.copysign(1, c.v_rel) if c.v_rel else 0 for c in cases} == {-1, 0, 1}
    assert min(c.l_norm for c in cases) < 1 < max(c.l_norm for c in cases)
    # the passive force is exactly zero up to l^ = 1 (used by difference 6) and not beyond
    assert all(c.os["f_pas"] == 0.0 for c in cases if c.l_norm <= 1.0)
    assert all(c.os["f_pas"] > 0.0 for c in cases if c.l_norm > 1.0)


def test_u10_matches_opensim(cases):
    rows, keys = [], []
    for floor, no_neg in VARIANTS:
        for c in cases:
            rows.append(ours_row("u10", c, floor, no_neg))
            keys.append((c, floor, no_neg))
    ours = run_ours(rows)
    worst, capped, clamped = 0.0, 0, 0
    failures = []
    for (c, floor, no_neg), r in zip(keys, ours):
        cap = u10_slow_cap_correction(c.fibre, c.os)
        h_os = c.os[("u10", floor, no_neg, False)]
        e_os = c.os[("u10", floor, no_neg, True)]
        if cap != 0.0:
            capped += 1
            # the cap only shifts a heat that no clamp touches (checked on OpenSim's side)
            assert h_os > muscle_mass(c.fibre) and e_os > 0.0
        h, e = r["heat"] + cap, r["e"] + cap
        if floor or no_neg:
            base = c.os[("u10", False, False, False)]
            clamped += h_os != pytest.approx(base, rel=1e-12, abs=1e-12)
        for what, ours_v, os_v in (("H", h, h_os), ("E", e, e_os)):
            worst = max(worst, rel_err(ours_v, os_v))
            if not close(ours_v, os_v):
                failures.append(f"{what} {c.fibre} l^={c.l_norm} v={c.v_rel} a={c.a} u={c.u} "
                                f"floor={floor} no_neg={no_neg}: ours {ours_v!r} OpenSim {os_v!r}")
    print(f"U10: {len(keys)} comparisons x (H, E), max rel. error {worst:.2e}, "
          f"{capped} with the slow cap, {clamped} with a clamp acting")
    assert not failures, "\n".join(failures[:20]) + f"\n({len(failures)} mismatches)"
    assert capped > 0 and clamped > 0  # both transforms/clamps were exercised
    assert worst < REL


def test_b04_matches_opensim_without_clamps(cases):
    rows = [ours_row("b04", c, False, False) for c in cases]
    ours = run_ours(rows)
    worst = 0.0
    failures = []
    for c, r in zip(cases, ours):
        h_os = c.os[("b04", False, False, False)]
        e_os = c.os[("b04", False, False, True)]
        h = r["heat"]
        e = r["e"] + c.os["f_pas"] * c.os["v"]  # difference 6: OpenSim's Wdot is -F_act v
        for what, ours_v, os_v in (("H", h, h_os), ("E", e, e_os)):
            worst = max(worst, rel_err(ours_v, os_v))
            if not close(ours_v, os_v):
                failures.append(f"{what} {c.fibre} l^={c.l_norm} v={c.v_rel} a={c.a} u={c.u}: "
                                f"ours {ours_v!r} OpenSim {os_v!r}")
    print(f"B04 (no clamps): {len(cases)} states x (H, E), max rel. error {worst:.2e}")
    assert not failures, "\n".join(failures[:20]) + f"\n({len(failures)} mismatches)"
    assert worst < REL


def test_b04_matches_opensim_with_clamps(cases):
    """Difference 7: both sides add the basal rate after the clamps, so no bridge is needed."""
    passive_free = [c for c in cases if c.os["f_pas"] == 0.0]
    rows, keys = [], []
    for floor, no_neg in VARIANTS[1:]:
        for c in passive_free:
            rows.append(ours_row("b04", c, floor, no_neg))
            rows.append(ours_row("b04", c, False, False))
            keys.append((c, floor, no_neg))
    ours = run_ours(rows)
    worst, both, neither, one_sided = 0.0, 0, 0, 0
    failures = []
    for i, (c, floor, no_neg) in enumerate(keys):
        r, r0 = ours[2 * i], ours[2 * i + 1]
        h_os = c.os[("b04", floor, no_neg, False)]
        e_os = c.os[("b04", floor, no_neg, True)]
        h_os0 = c.os[("b04", False, False, False)]
        ours_acts = r["heat"] != r0["heat"]
        os_acts = not math.isclose(h_os, h_os0, rel_tol=1e-12, abs_tol=1e-12)
        if ours_acts != os_acts:
            one_sided += 1
            continue  # counted; the assertion below rejects the grid
        delta = 0.0
        both += ours_acts
        neither += not ours_acts
        for what, ours_v, os_v in (("H", r["heat"] + delta, h_os), ("E", r["e"] + delta, e_os)):
            worst = max(worst, rel_err(ours_v, os_v))
            if not close(ours_v, os_v):
                failures.append(f"{what} {c.fibre} l^={c.l_norm} v={c.v_rel} a={c.a} u={c.u} "
                                f"floor={floor} no_neg={no_neg}: ours+{delta} {ours_v!r} "
                                f"OpenSim {os_v!r}")
    print(f"B04 (clamps): {both} states with clamps acting on both sides, {neither} on neither, "
          f"{one_sided} one-sided (not comparable); max rel. error {worst:.2e}")
    assert not failures, "\n".join(failures[:20]) + f"\n({len(failures)} mismatches)"
    assert both > 0 and neither > 0
    assert one_sided == 0, f"{one_sided} states with a clamp acting on one side only"
    assert worst < REL

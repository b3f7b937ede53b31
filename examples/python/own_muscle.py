"""Bring your own muscle to dist/mtu.fmu: a preset TOML and a curve set.

1. From the quantities usually measured, muscle mass m_m, optimal length L0 and maximum
   isometric force F0, the script derives the model's geometric parameters (as
   crates/muscle/presets/rat_plantaris.toml does for thesis Table 4.1):
       A = m_m / (rho L0),  sigma0 = F0 / A,  aspect ratio R = L0 / sqrt(4 A / pi),
   writes them with the activation and force-velocity constants into `my_muscle.toml`, and
   puts it into the `resources/presets/` folder of an unpacked copy of the FMU, where the
   `preset` parameter finds it by name. The FMU's calculated parameters `muscle_mass` and
   `max_isometric_force` then give back m_m and F0.
2. A curve set: a copy of the FMU's `resources/curves/thesis.toml` with the passive
   force-length curve moved 0.2 L0 to shorter lengths (a stiffer parallel elastic element),
   passed to the `curves` parameter as an absolute path.

THE MUSCLE NUMBERS BELOW ARE PLACEHOLDERS for the example, not data: put in your own.

    python own_muscle.py [OUT_DIR]     # writes OUT_DIR/own_muscle.png

Needs: fmpy, numpy, matplotlib, and dist/mtu.fmu (`cargo xtask dist`).
"""

import math
import re
import shutil
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import extract, simulate_fmu  # noqa: E402

FMU = Path(__file__).resolve().parents[2] / "dist" / "mtu.fmu"

# --- your muscle (placeholder values) ------------------------------------------------------
MUSCLE = {
    "name": "my_muscle",
    "mass": 2.0e-3,  # m_m (kg)
    "optimal_length": 0.03,  # L0 (m)
    "max_isometric_force": 12.0,  # F0 (N)
    "density": 1060.0,  # rho (kg/m^3), muscle tissue
    "fibre_type": "slow",  # "fast" or "slow": selects the metabolic constants only
    "max_strain_rate": 5.0,  # edot0 (1/s): maximum shortening velocity in L0 per second
    "tau_act": 0.045,  # activation time constant (s); deactivation tau_act / beta
    "beta": 0.6,
    "n_masses": 16,
}
STRAIN, FREQUENCY, DUTY, PHASE, CYCLES, H = 0.10, 2.0, 0.3, -0.05, 3, 1e-3
CENTRE = 1.1  # loop centre, in L0: long enough for the passive curve to matter


def preset_toml(m):
    """The preset file: every field is a MuscleParams field (unknown fields are rejected)."""
    area = m["mass"] / (m["density"] * m["optimal_length"])
    sigma0 = m["max_isometric_force"] / area
    aspect = m["optimal_length"] / math.sqrt(4.0 * area / math.pi)
    return f"""# {m['name']}: m_m = {m['mass']} kg, L0 = {m['optimal_length']} m, F0 = {m['max_isometric_force']} N
# A = m_m / (rho L0) = {area!r} m^2, sigma0 = F0 / A, R = L0 / sqrt(4 A / pi)
name = "{m['name']}"
fibre_type = "{m['fibre_type']}"
optimal_length = {m['optimal_length']!r}
max_isometric_stress = {sigma0!r}
density = {m['density']!r}
aspect_ratio = {aspect!r}
max_strain_rate = {m['max_strain_rate']!r}
tau_act = {m['tau_act']!r}
beta = {m['beta']!r}
damping = 0.0
n_masses = {m['n_masses']}
"""


def shifted_passive_curve(thesis_toml, shift):
    """thesis.toml with every x of [passive_force_length] moved by `shift` (x = l / L0)."""
    head, rest = thesis_toml.split("[passive_force_length]", 1)
    table, tail = rest.split("[tendon]", 1)

    def move(match):
        return f"[{float(match.group(1)) + shift!r}, {match.group(2)}]"

    table = re.sub(r"\[\s*([-0-9.e]+)\s*,\s*([-0-9.e]+)\s*\]", move, table)
    return head + "[passive_force_length]" + table + "[tendon]" + tail


def input_table(l0, stop, h=H):
    t = np.arange(round(stop / h) + 1) * h
    length = l0 * (CENTRE + STRAIN * np.cos(2 * math.pi * FREQUENCY * t))
    u = (np.mod(FREQUENCY * (t + 0.5 * h) - PHASE, 1.0) < DUTY).astype(float)
    rows = []
    for k in range(len(t)):
        if k > 0 and u[k] != u[k - 1]:
            rows.append((t[k], u[k - 1], length[k]))
        rows.append((t[k], u[k], length[k]))
    return np.array(rows, dtype=[("time", float), ("excitation", float), ("mtu_length", float)])


def simulate(fmu_dir, start):
    stop = CYCLES / FREQUENCY
    r = simulate_fmu(str(fmu_dir), stop_time=stop, output_interval=H, start_values=start,
                     input=input_table(MUSCLE["optimal_length"], stop),
                     output=["force", "muscle_length", "work", "muscle_mass",
                             "max_isometric_force"])
    i0 = int(np.argmin(np.abs(r["time"] - (stop - 1.0 / FREQUENCY))))
    return {"length": r["muscle_length"][i0:], "force": r["force"][i0:],
            "work": float(r["work"][-1] - r["work"][i0]),
            "muscle_mass": float(r["muscle_mass"][0]),
            "max_isometric_force": float(r["max_isometric_force"][0])}


def run(out_dir="."):
    tmp = Path(tempfile.mkdtemp())
    try:
        # an unpacked copy of the FMU with the new preset in resources/presets/
        fmu_dir = Path(extract(str(FMU), unzipdir=str(tmp / "mtu")))
        (fmu_dir / "resources" / "presets" / "my_muscle.toml").write_text(preset_toml(MUSCLE))
        # a curve file anywhere, by absolute path
        thesis = (fmu_dir / "resources" / "curves" / "thesis.toml").read_text()
        stiff = tmp / "stiff_passive.toml"
        stiff.write_text(shifted_passive_curve(thesis, -0.2))
        copy = tmp / "thesis_copy.toml"
        copy.write_text(thesis)

        base = {"preset": MUSCLE["name"]}  # n_masses etc. come from the preset
        runs = {
            "thesis curves": simulate(fmu_dir, base),
            "thesis.toml by path": simulate(fmu_dir, dict(base, curves=str(copy))),
            "stiffer passive curve": simulate(fmu_dir, dict(base, curves=str(stiff))),
        }
        # passive only (excitation never on): the parallel elastic element alone
        passive = {}
        for name, curves in (("thesis curves", ""), ("stiffer passive curve", str(stiff))):
            r = simulate_fmu(str(fmu_dir), stop_time=0.5, output_interval=H,
                             start_values=dict(base, curves=curves),
                             input=np.array([(0.0, 0.0, CENTRE * MUSCLE["optimal_length"] * 1.1),
                                             (0.5, 0.0, CENTRE * MUSCLE["optimal_length"] * 1.1)],
                                            dtype=[("time", float), ("excitation", float),
                                                   ("mtu_length", float)]),
                             output=["force"])
            passive[name] = float(r["force"][-1])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    mass = runs["thesis curves"]["muscle_mass"]
    fig, ax = plt.subplots(figsize=(6.5, 4.4))
    for j, name in enumerate(["thesis curves", "stiffer passive curve"]):
        c = runs[name]
        ax.plot(1e3 * c["length"], c["force"], color=f"C{j}",
                label=f"{name}: W* = {c['work'] / mass:.1f} J/kg")
    ax.set_xlabel("muscle length (mm)")
    ax.set_ylabel("force (N)")
    ax.set_title(f"preset my_muscle (m_m = {mass * 1e3:.2f} g, "
                 f"F0 = {runs['thesis curves']['max_isometric_force']:.1f} N), last cycle\n"
                 "an elastic curve moves the loop, not its area (the work)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = Path(out_dir) / "own_muscle.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return {"png": png, "runs": runs, "passive_force": passive, "muscle": MUSCLE,
            "preset_toml": preset_toml(MUSCLE)}


if __name__ == "__main__":
    r = run(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(r["preset_toml"])
    for name, c in r["runs"].items():
        print(f"{name}: m_m = {c['muscle_mass']:.6g} kg, F0 = {c['max_isometric_force']:.6g} N, "
              f"W = {c['work']:.6g} J")
    for name, f in r["passive_force"].items():
        print(f"passive force at {1.1 * CENTRE:.2f} L0, {name}: {f:.4g} N")
    print(f"wrote {r['png']}")

"""Cross-check of the Chapter 4 linear mixed models (crates/stats, `musclestats`) with statsmodels.

The Rust side maximises the exact profile likelihood in the variance ratio; here statsmodels'
MixedLM fits the same four models (ML, ``reml=False``) with several optimisers, the best
log-likelihood is kept (some optimiser settings stop short of the maximum and give a wrong
mass p-value, spec section 9), and estimates, standard errors, variance components, Wald
chi-square main effects, Holm-adjusted pairwise Wald z tests and likelihood-ratio tests are
compared with the Rust output. The data are read from the shipped CSV and the "relative to
unloaded" response is rebuilt here with pandas, independently of the Rust code.

The Rust numbers come from running ``cargo run -p musclestats --example ch4_stats -- --json``.
"""

from __future__ import annotations

import json
import os
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "insitu_work_loops.csv"

# Imported, not importorskip'ed: a missing install must fail the run, not skip the check.
import statsmodels.formula.api as sm_formula  # noqa: E402
from scipy import stats  # noqa: E402
from statsmodels.regression.mixed_linear_model import MixedLMParams  # noqa: E402
from statsmodels.stats.multitest import multipletests  # noqa: E402

# Optimisers tried for every fit; the one with the highest log-likelihood is kept.
METHODS = ["bfgs", "lbfgs", "cg", "nm", "powell"]
MASS_LEVELS = ["0", "85", "123"]
STRAIN_LEVELS = ["5", "7.5", "10"]
# The comparison tolerance of the issue: estimates relative, p-values absolute.
TOL = 1e-4
FULL = "work ~ C(mass) + C(strain)"


def _strain_label(s: float) -> str:
    return {0.05: "5", 0.075: "7.5", 0.1: "10"}[round(s, 3)]


def _frames() -> dict[str, pd.DataFrame]:
    d = pd.read_csv(DATA)
    d = d.rename(columns={"mean_work": "work"})
    d["mass"] = pd.Categorical(d["added_mass_pct"].astype(str), categories=MASS_LEVELS)
    d["strain"] = pd.Categorical([_strain_label(s) for s in d["strain_amplitude"]], categories=STRAIN_LEVELS)
    out = {}
    for cond in ["active", "passive"]:
        c = d[d["force_condition"] == cond].reset_index(drop=True)
        base = c[c["added_mass_pct"] == 0][["rat", "strain_amplitude", "work"]].rename(columns={"work": "work0"})
        rel = c[c["added_mass_pct"] != 0].merge(base, on=["rat", "strain_amplitude"], how="left", validate="many_to_one")
        assert rel["work0"].notna().all()
        rel["work"] = rel["work"] / rel["work0"]
        rel["mass"] = pd.Categorical(rel["added_mass_pct"].astype(str), categories=["85", "123"])
        out[f"{cond}_absolute"] = c
        out[f"{cond}_relative"] = rel.reset_index(drop=True)
    return out


def _fit_best(formula: str, df: pd.DataFrame):
    """ML fits with every optimiser; returns (best result, [(method, llf or None)])."""
    tried = []
    best = None
    for method in METHODS:
        model = sm_formula.mixedlm(formula, df, groups=df["rat"])
        with warnings.catch_warnings():
            # statsmodels warns "MLE may be on the boundary" from the absolute size of the
            # group variance (7.6e-5 on a response of order 0.04); the profile derivative on
            # the Rust side shows an interior maximum (ratio 9.29). Convergence warnings of
            # optimisers that stop short are handled by keeping the best log-likelihood.
            warnings.simplefilter("ignore")
            try:
                res = model.fit(reml=False, method=method)
            except (np.linalg.LinAlgError, ValueError) as exc:  # an optimiser may fail outright
                tried.append((method, f"failed: {exc}"))
                continue
        tried.append((method, float(res.llf)))
        if np.isfinite(res.llf) and (best is None or res.llf > best.llf):
            best = res
    assert best is not None, f"no statsmodels optimiser succeeded: {tried}"
    return best, tried


def _sm_name(rust_name: str) -> str:
    if rust_name == "(Intercept)":
        return "Intercept"
    for term in ("mass", "strain"):
        if rust_name.startswith(term):
            return f"C({term})[T.{rust_name[len(term):]}]"
    raise KeyError(rust_name)


@pytest.fixture(scope="module")
def rust(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("ch4_stats") / "ch4_stats.json"
    cmd = ["cargo", "run", "--quiet", "-p", "musclestats", "--example", "ch4_stats", "--", "--json", str(out)]
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL, env=os.environ.copy(), timeout=1800)
    report = json.loads(out.read_text())
    return {m["key"]: m for m in report["models"]} | {"_comparison": report["comparison"]}


@pytest.fixture(scope="module")
def frames() -> dict[str, pd.DataFrame]:
    return _frames()


@pytest.fixture(scope="module")
def fits(frames) -> dict:
    return {key: _fit_best(FULL, df) for key, df in frames.items()}


MODELS = ["active_absolute", "active_relative", "passive_absolute", "passive_relative"]


@pytest.mark.parametrize("key", MODELS)
def test_loglik_and_variance_components(key, rust, frames, fits):
    r = rust[key]
    res, tried = fits[key]
    print(f"{key}: statsmodels optimisers {tried}; Rust {r['loglik']:.10f}")
    assert len(frames[key]) == r["n_obs"]
    # The Rust profile maximum is the maximum: no optimiser beats it, the best reaches it.
    assert res.llf <= r["loglik"] + 1e-8
    assert abs(res.llf - r["loglik"]) < 1e-6
    # statsmodels' own likelihood evaluated at the Rust estimates (scale profiled out; its
    # cov_re is the variance ratio sigma_b^2 / sigma^2) is the Rust log-likelihood. (The
    # fitted result's model carries the ML settings that loglike needs.)
    model = res.model
    assert model.reml is False
    fe = np.array([c["estimate"] for c in r["coefficients"]])
    params = MixedLMParams.from_components(fe_params=fe, cov_re=np.array([[r["variance_ratio"]]]))
    assert model.loglike(params, profile_fe=False) == pytest.approx(r["loglik"], rel=1e-12)
    # ... and moving the ratio by 1 % lowers it (a maximum, not a saddle or a boundary).
    for f in (0.99, 1.01):
        p = MixedLMParams.from_components(fe_params=fe, cov_re=np.array([[r["variance_ratio"] * f]]))
        assert model.loglike(p, profile_fe=True) < r["loglik"]
    assert res.scale == pytest.approx(r["sigma2"], rel=TOL)
    assert float(res.cov_re.iloc[0, 0]) == pytest.approx(r["sigma2_subject"], rel=TOL)
    assert float(res.cov_re.iloc[0, 0]) / res.scale == pytest.approx(r["variance_ratio"], rel=TOL)
    assert not r["at_boundary"]


@pytest.mark.parametrize("key", MODELS)
def test_fixed_effects(key, rust, fits):
    res, _ = fits[key]
    bse = res.bse_fe
    for c in rust[key]["coefficients"]:
        name = _sm_name(c["name"])
        assert res.fe_params[name] == pytest.approx(c["estimate"], rel=TOL, abs=1e-12), name
        assert bse[name] == pytest.approx(c["std_error"], rel=TOL), name
        assert res.pvalues[name] == pytest.approx(c["p_value"], abs=TOL), name


def _constraint_matrix(res, names: list[str]) -> np.ndarray:
    """Rows selecting the named fixed effects, over all parameters (wald_test's layout)."""
    cols = list(res.params.index)
    r = np.zeros((len(names), len(cols)))
    for i, n in enumerate(names):
        r[i, cols.index(n)] = 1.0
    return r


@pytest.mark.parametrize("key", MODELS)
def test_main_effects_wald_and_lrt(key, rust, frames, fits):
    res, _ = fits[key]
    for me in rust[key]["main_effects"]:
        term = me["term"]
        names = [n for n in res.fe_params.index if n.startswith(f"C({term})")]
        w = res.wald_test(_constraint_matrix(res, names), scalar=True, use_f=False)
        assert float(w.statistic) == pytest.approx(me["wald"]["statistic"], rel=TOL), term
        assert float(w.pvalue) == pytest.approx(me["wald"]["p_value"], abs=TOL), term
        assert len(names) == me["wald"]["df"]
        other = "strain" if term == "mass" else "mass"
        reduced, _ = _fit_best(f"work ~ C({other})", frames[key])
        assert reduced.llf == pytest.approx(me["reduced_loglik"], abs=1e-6)
        lr = 2.0 * (res.llf - reduced.llf)
        assert stats.chi2.sf(lr, len(names)) == pytest.approx(me["lrt"]["p_value"], abs=TOL), term


@pytest.mark.parametrize("key", MODELS)
def test_pairwise_holm(key, rust, fits):
    res, _ = fits[key]
    assert not res.use_t  # normal (z) tests, as multcomp::glht on an lmer fit
    cols = list(res.fe_params.index)
    for term in ("mass", "strain"):
        rows = [p for p in rust[key]["pairwise"] if p["term"] == term]
        raw = []
        for p in rows:
            lmat = np.zeros((1, len(cols)))
            for level, sign in ((p["level_b"], 1.0), (p["level_a"], -1.0)):
                name = f"C({term})[T.{level}]"
                if name in cols:  # the reference level has no column
                    lmat[0, cols.index(name)] += sign
            t = res.t_test(lmat)
            assert float(np.squeeze(t.effect)) == pytest.approx(p["test"]["estimate"], rel=TOL, abs=1e-12)
            assert float(np.squeeze(t.sd)) == pytest.approx(p["test"]["std_error"], rel=TOL)
            assert float(np.squeeze(t.pvalue)) == pytest.approx(p["test"]["p_value"], abs=TOL)
            raw.append(float(np.squeeze(t.pvalue)))
        holm = multipletests(raw, method="holm")[1]
        for p, h in zip(rows, holm):
            assert h == pytest.approx(p["p_holm"], abs=TOL), (term, p["level_a"], p["level_b"])


def test_statsmodels_reproduces_the_thesis(fits):
    """The thesis's section 4.3 numbers from statsmodels alone (to the reported precision)."""
    aa, _ = fits["active_absolute"]
    mass = _constraint_matrix(aa, ["C(mass)[T.85]", "C(mass)[T.123]"])
    assert round(float(aa.wald_test(mass, scalar=True, use_f=False).pvalue), 3) == 0.021
    assert round(aa.llf, 4) == 264.0256
    ar, _ = fits["active_relative"]
    strain = _constraint_matrix(ar, ["C(strain)[T.7.5]", "C(strain)[T.10]"])
    assert round(float(ar.wald_test(strain, scalar=True, use_f=False).pvalue), 3) == 0.003
    pa, _ = fits["passive_absolute"]
    assert round(float(pa.wald_test(mass, scalar=True, use_f=False).pvalue), 3) == 0.078
    pr, _ = fits["passive_relative"]
    assert round(float(pr.wald_test(strain, scalar=True, use_f=False).pvalue), 3) == 0.834


def test_rust_reproduces_every_reported_number(rust):
    rows = rust["_comparison"]
    assert len(rows) == 21
    missed = [(r["model"], r["quantity"], r["thesis"], r["ours"]) for r in rows if not r["matches"]]
    assert not missed, missed

#!/usr/bin/env bash
# The project's test command (README): installs what the tests need and runs them all.
# Works from a clean clone on a fresh machine: Rust toolchain (rustup: cargo, rustfmt,
# clippy) and python3 are on the machine image; everything else is set up here.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (all targets, warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings

step "package the FMUs (release build) into dist/"
cargo xtask dist

step "cargo build (workspace: the FMU-level tests load the debug cdylibs)"
cargo build --workspace

step "cargo test (workspace)"
cargo test --workspace

step "Slurm integration test (a private single-node Slurm: Debian slurm-wlm + munge)"
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq slurm-wlm munge >/dev/null
fi
cargo test -p musclesim --test slurm -- --ignored

if [ -f tests/python/requirements.txt ]; then
  # ecospy (the Ecos engine, tests/python/test_ssp_masters.py) needs Debian's libtbb12.
  if ! dpkg -s libtbb12 >/dev/null 2>&1; then
    step "apt-get install libtbb12 (for ecospy)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libtbb12 >/dev/null
  fi
  step "Python validation (fmpy & co.) in .venv"
  if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
  fi
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
  set +e
  .venv/bin/python -m pytest -q tests/python
  rc=$?
  set -e
  # pytest exit 5 = no tests collected: not a pass.
  if [ "$rc" -ne 0 ]; then
    echo "python tests failed (pytest exit $rc)" >&2
    exit "$rc"
  fi
fi

step "all tests passed"

#!/usr/bin/env bash
# The same sweep locally (`musclesim run --jobs 2`) and through Slurm (`musclesim submit
# --slurm`, one CPU per array element), side by side: wall times, tasks, stages, and whether
# the outputs are byte-identical (files a script writes from the clock, such as ch5's
# timing.txt, excluded). Needs a Slurm cluster that this shell can submit to (SLURM_CONF set
# if it is not the system's); run from the project root after `cargo xtask dist` and
# `cargo build --release -p musclesim`:
#
#   bash crates/musclesim/benches/slurm_vs_local.sh ch5 --quick
#   bash crates/musclesim/benches/slurm_vs_local.sh ch3 --quick
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 SCRIPT [run options: --quick, --set NAME=VALUE ...]" >&2; exit 2; }
M=${MUSCLESIM:-$PWD/target/release/musclesim}
command -v sbatch >/dev/null || { echo "sbatch not found: this needs a Slurm cluster" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
t0=$(date +%s.%N)
"$M" run "$@" --jobs 2 --out "$work/local" >/dev/null 2>&1
t1=$(date +%s.%N)
"$M" submit "$@" --slurm --jobs 1 --cpus-per-task 1 --store "$work/store" >/dev/null
# Done when the state says so and the last driver job has left the queue.
finished() {
  grep -qE '^(finished|failed)' "$work/store/state.txt" 2>/dev/null || return 1
  local last driver
  last=$(ls "$work"/store/stages/*.jobs | sort -V | tail -1)
  driver=$(awk '{print $2}' "$last")
  [ -z "$(squeue -h -o %i -j "$driver" 2>/dev/null)" ]
}
until finished; do sleep 0.2; done
t2=$(date +%s.%N)
n=$(cat "$work"/store/stages/*.tasks | wc -l)
stages=$(ls "$work"/store/stages/*.tasks | wc -l)
if diff -r -x timing.txt "$work/local" "$work/store/out" >/dev/null; then same=identical; else same=DIFFERENT; fi
awk -v a="$t0" -v b="$t1" -v c="$t2" -v n="$n" -v s="$stages" -v same="$same" -v what="$*" 'BEGIN {
  l = b - a; q = c - b;
  printf "%s: %d tasks in %d stage(s); local --jobs 2: %.1f s; Slurm (2 CPUs): %.1f s; ", what, n, s, l, q;
  printf "overhead per task: %.2f CPU-s ((Slurm - local) x 2 / tasks); outputs %s\n", (q - l) * 2 / n, same }'
echo "state: $(cat "$work/store/state.txt")"
lscpu | grep 'Model name' || true

#!/usr/bin/env bash
# The ablation table of docs/learning.md: the tuned profile with one mechanism changed at a time,
# over seeds 1..SEEDS, one run after the other (single-threaded training; `friq eval` uses the
# machine's cores). Prints a Markdown table on stdout.
#
#   cargo build --release -p friq-host
#   SEEDS=10 docs/learning-ablation.sh target/release/friq > /tmp/ablation.md
set -euo pipefail
friq=${1:-target/release/friq}
seeds=${SEEDS:-10}
here=$(cd "$(dirname "$0")/.." && pwd)
tuned="$here/fixtures/profiles/tuned.toml"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# name|sed expression applied to the tuned profile ("" keeps it)
variants=(
  "tuned|"
  "no keep-best (final rule base)|s/^eval_every = 1/eval_every = 0/"
  "FRIRL stop criterion|s/^stop = \"none\"/stop = \"frirl\"/"
  "no exploring starts|s/^episode_starts = \"box\"/episode_starts = \"fixed\"/"
  "greedy (no ε)|s/^policy = \"epsilon_greedy\"/policy = \"greedy\"/"
  "ε 0.1 decaying ×0.995 to 0.01|s/^epsilon = 0.05/epsilon = 0.1/;s/^epsilon_decay = 1.0/epsilon_decay = 0.995/;s/^epsilon_min = 0.0/epsilon_min = 0.01/"
  "γ = 1|s/^gamma = 0.99/gamma = 1.0/"
  "initial_q = 0|s/^initial_q = 1000.0/initial_q = 0.0/"
  "γ = 1 and initial_q = 0|s/^gamma = 0.99/gamma = 1.0/;s/^initial_q = 1000.0/initial_q = 0.0/"
  "reference update (overwrite)|s/^update = \"paper\"/update = \"reference\"/"
  "α = 0.5|s/^alpha = 0.3/alpha = 0.5/"
  "+ replay, 1 backward sweep|s/^replay_sweeps = 0/replay_sweeps = 1/"
  "+ replay, 2 backward sweeps|s/^replay_sweeps = 0/replay_sweeps = 2/"
  "+ early stop, patience 100|s/^eval_every = 1/eval_every = 1\npatience = 100/"
  "keep-best on start+grid:5x3|s/^eval_starts = \"start\"/eval_starts = \"start+grid:5x3\"/"
  "step reward -1, goal 100|s/^goal_reward = 1000.0/goal_reward = 100.0/;s/^step_reward = -10.0/step_reward = -1.0/;s/^initial_q = 1000.0/initial_q = 100.0/;s/^insert_above = 1.0/insert_above = 0.1/;s/^insert_below = -4.0/insert_below = -0.4/"
  "finer grid 19 × 6|s/^grid = \[-1.5, .*/grid = [-1.5, -1.3975, -1.295, -1.1925, -1.09, -0.9875, -0.885, -0.7825, -0.68, -0.5775, -0.475, -0.3725, -0.27, -0.1675, -0.065, 0.0375, 0.14, 0.2425, 0.345]/;s/^step = 0.205/step = 0.1025/;/^terms = \[\"LEFT8\"/d"
)

# mean and spread (min–max) of a column of numbers
stat() { awk '{s+=$1; if(NR==1||$1<lo)lo=$1; if(NR==1||$1>hi)hi=$1} END{printf "%.1f (%g–%g)", s/NR, lo, hi}'; }
statf() { awk '{s+=$1; if(NR==1||$1<lo)lo=$1; if(NR==1||$1>hi)hi=$1} END{printf "%.3f (%.3f–%.3f)", s/NR, lo, hi}'; }
stat1() { awk '{s+=$1; if(NR==1||$1<lo)lo=$1; if(NR==1||$1>hi)hi=$1} END{printf "%.1f (%.1f–%.1f)", s/NR, lo, hi}'; }
stat3() { awk '{s+=$1; if(NR==1||$1<lo)lo=$1; if(NR==1||$1>hi)hi=$1} END{printf "%.3f (%.3f–%.3f)", s/NR, lo, hi}'; }

echo "| variant | steps from (−0.5, 0) | runs ≤ 125 | grid:21x15 success | grid:21x15 mean steps | rules | episodes run | episode kept | training CPU s |"
echo "|---|---|---|---|---|---|---|---|---|"
run_variant() {
  local name=$1 profile=$2 d=$work/rows
  : >"$d"
  for seed in $(seq 1 "$seeds"); do
    local m=$work/m.friq
    # The training process's user + system CPU seconds (getrusage of the child, to microseconds).
    local cpu
    cpu=$(python3 -c 'import resource, subprocess, sys
with open(sys.argv[1], "w") as out:
    subprocess.run(sys.argv[2:], stdout=out, stderr=subprocess.DEVNULL, check=True)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(r.ru_utime + r.ru_stime)' "$work/train.out" "$friq" train $profile --quiet --seed "$seed" --model-out "$m")
    local summary episodes kept rules
    summary=$(grep '^summary:' "$work/train.out")
    episodes=$(sed -E 's/.* episodes=([0-9]+).*/\1/' <<<"$summary")
    kept=$(grep -o 'best_episode=[0-9]*' <<<"$summary" | cut -d= -f2 || true)
    rules=$(grep -o 'best_rules=[0-9]*' <<<"$summary" | cut -d= -f2 || true)
    [ -n "$rules" ] || rules=$(sed -E 's/.* rules=([0-9]+).*/\1/' <<<"$summary")
    [ -n "$kept" ] || kept=$episodes
    local run steps
    run=$("$friq" run --model "$m" $profile)
    steps=$(sed -nE 's/^steps: ([0-9]+)/\1/p' <<<"$run")
    grep -q '^outcome: goal' <<<"$run" || steps=1000
    local ev
    ev=$("$friq" eval "$m" $profile --starts grid:21x15)
    echo "$steps $(sed -nE 's/^success rate: ([0-9.]+).*/\1/p' <<<"$ev") $(sed -nE 's/^steps: mean ([0-9.]+).*/\1/p' <<<"$ev") $rules $episodes $kept $cpu" >>"$d"
  done
  local ok
  ok=$(awk '$1<=125{n++} END{print n+0}' "$d")
  printf "| %s | %s | %s/%s | %s | %s | %s | %s | %s | %s |\n" "$name" \
    "$(cut -d' ' -f1 "$d" | stat)" "$ok" "$seeds" "$(cut -d' ' -f2 "$d" | statf)" \
    "$(cut -d' ' -f3 "$d" | stat1)" "$(cut -d' ' -f4 "$d" | stat)" \
    "$(cut -d' ' -f5 "$d" | stat)" "$(cut -d' ' -f6 "$d" | stat)" "$(cut -d' ' -f7 "$d" | stat3)"
}
run_variant "reference profile" "--profile reference"
for v in "${variants[@]}"; do
  name=${v%%|*}
  expr=${v#*|}
  sed -E "$expr" "$tuned" >"$work/v.toml"
  if [ -n "$expr" ] && cmp -s "$tuned" "$work/v.toml"; then
    echo "variant \`$name\` changes nothing in $tuned" >&2
    exit 1
  fi
  run_variant "$name" "--config $work/v.toml"
done

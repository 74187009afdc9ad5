#!/usr/bin/env bash
# Usage: [FUZZ_MAX_LEN=BYTES] ci/fuzz.sh [SECONDS] [TARGET ...]
# Runs every fuzz target (or just the TARGETs named) for SECONDS seconds each (default 20):
# installs cargo-fuzz from crates.io if missing, builds the targets with nightly, seeds each from a
# copy of fixtures/fuzz/<target>/, prints the executions per target and exits non-zero on a crash.
#
# Targets are enumerated from the files in fuzz/fuzz_targets/ (a new file `foo.rs` is the target
# `foo`, also declared as a [[bin]] in fuzz/Cargo.toml, with its entry point in
# tests/fuzzing.rs and seeds in fixtures/fuzz/foo/), so e.g. a `model_decode` target is
# picked up without touching this script. Crash inputs land in fuzz/artifacts/<target>/; keep the
# ones you fix in fixtures/fuzz/<target>/ (tests/tests/fuzz_corpus.rs replays them on stable).
# New inputs the fuzzer finds stay in the scratch corpus fuzz/corpus/<target>/ (not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-20}"
TOOLCHAIN="${FUZZ_TOOLCHAIN:-nightly}"
# Longest input the fuzzer makes; FUZZ_MAX_LEN=400000 lets expert_parse grow files as large as
# its largest seed (fixtures/fuzz/expert_parse/large-5000.toml).
MAX_LEN="${FUZZ_MAX_LEN:-4096}"

if ! cargo +"$TOOLCHAIN" fuzz --version >/dev/null 2>&1; then
    echo "ci/fuzz.sh: installing cargo-fuzz" >&2
    cargo +"$TOOLCHAIN" install cargo-fuzz --locked
fi

cd fuzz
# Debug assertions on: integer overflow and heapless/std debug checks count as crashes too.
cargo +"$TOOLCHAIN" fuzz build -a
status=0
summary=""
shift || true
if [ "$#" -gt 0 ]; then
    targets=("$@")
else
    targets=()
    for src in fuzz_targets/*.rs; do
        targets+=("$(basename "$src" .rs)")
    done
fi
for target in "${targets[@]}"; do
    if [ ! -f "fuzz_targets/$target.rs" ]; then
        echo "ci/fuzz.sh: no fuzz target '$target' (no fuzz/fuzz_targets/$target.rs)" >&2
        exit 2
    fi
    corpus="corpus/$target"
    mkdir -p "$corpus" "artifacts/$target"
    if [ -d "../fixtures/fuzz/$target" ]; then
        cp -n ../fixtures/fuzz/"$target"/* "$corpus"/ 2>/dev/null || true
    fi
    log="artifacts/$target/fuzz.log"
    echo "ci/fuzz.sh: $target for ${SECONDS_PER_TARGET}s" >&2
    set +e
    cargo +"$TOOLCHAIN" fuzz run -a "$target" "$corpus" -- \
        -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 \
        -max_len="$MAX_LEN" -print_final_stats=1 >"$log" 2>&1
    rc=$?
    set -e
    execs="$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' | tail -1)"
    line="$target: ${execs:-?} executions in ${SECONDS_PER_TARGET}s"
    if [ "$rc" != 0 ]; then
        line="$line: CRASH (exit $rc; see fuzz/$log and fuzz/artifacts/$target/)"
        tail -40 "$log" >&2
        status=1
    fi
    echo "$line"
    summary="$summary$line"$'\n'
done
echo "---"
printf '%s' "$summary"
exit "$status"

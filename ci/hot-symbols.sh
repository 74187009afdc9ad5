#!/usr/bin/env bash
# Regenerates friq-host/hot-symbols.txt, the order in which the static CLI's linker places the
# functions that runs execute (docs/performance-log.md, item 25): every function of the static
# binary that the three benchmarks' training runs and `friq profiles` execute, as callgrind
# names them (mangled), the reference run's first and the most executed first.
#
# Run it after a change that renames, adds or removes functions on those paths, or after a
# toolchain or dependency update (the mangled names carry hashes of the crates' versions and
# flags). A stale list costs speed, not correctness: the linker skips names the binary lacks.
#
# `ci/hot-symbols.sh --check` builds the static binary and fails if a function of the list is
# missing from it, when the list was made by the compiler in use (with another, it only warns:
# every Rust name then differs).
set -euo pipefail
cd "$(dirname "$0")/.."
out=friq-host/hot-symbols.txt
bin=target/x86_64-unknown-linux-gnu/release/friq
compiler=$(rustc -V)
header="# The static CLI's hot functions, in link order: made by ci/hot-symbols.sh with $compiler."

if [ "${1:-}" = "--check" ]; then
    cargo build-static
    if [ "$(head -n 1 "$out")" != "$header" ]; then
        echo "ci/hot-symbols.sh: warning: $out was not made with $compiler;" \
            "the static binary keeps part of its order only (run ci/hot-symbols.sh)" >&2
        exit 0
    fi
    missing=$(grep -v '^#' "$out" | sort -u | comm -23 - <(nm "$bin" | awk '{print $NF}' | sort -u))
    if [ -n "$missing" ]; then
        echo "ci/hot-symbols.sh: $(wc -l <<<"$missing") of the functions $out names are not in" \
            "$bin, for example:" >&2
        head -n 5 <<<"$missing" >&2
        echo "ci/hot-symbols.sh: run ci/hot-symbols.sh to list the present ones" >&2
        exit 1
    fi
    echo "ci/hot-symbols.sh: all $(grep -vc '^#' "$out") functions of $out are in $bin" >&2
    exit 0
fi

bash ci/setup.sh
cargo build-static
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
runs=(
    "train --profile reference --quiet"
    "train --profile acrobot --quiet"
    "train --profile cartpole --quiet"
    "profiles"
)
for i in "${!runs[@]}"; do
    # shellcheck disable=SC2086 # each entry is a command line, split on purpose
    valgrind --tool=callgrind --demangle=no --callgrind-out-file="$work/$i.out" \
        "$bin" ${runs[$i]} >/dev/null 2>"$work/$i.log" ||
        { cat "$work/$i.log" >&2; exit 1; }
    # Functions by instructions executed in them, most first (`???:` stands for the source file
    # a release build has no line tables for). Callgrind marks a recursive function's inner
    # levels `'2`, `'3`, ..., and names functions without a symbol (the vDSO's) by address.
    # A Rust name with a numeric suffix (`write_str.688`) is a local copy that LLVM numbered,
    # and the numbers shift with any change to the code: such names are left out, so that the
    # list holds only names that stay (glibc's `.constprop.0` and the like come from its
    # archive, and stay too).
    callgrind_annotate --threshold=100 "$work/$i.out" |
        sed -nE "s/^ *[0-9,]+ +\([ 0-9.]+%\) +[^ ]*:([^ ']+)('[0-9]+)? \[.*\]$/\1/p" |
        grep -vE '^0x|^(_R|_ZN).*\.[0-9]+$' >"$work/$i.txt"
done
{
    echo "$header"
    cat "$work"/[0-9]*.txt | awk '!seen[$0]++'
} >"$out.new"
mv "$out.new" "$out"
echo "ci/hot-symbols.sh: $(grep -vc '^#' "$out") functions in $out" >&2

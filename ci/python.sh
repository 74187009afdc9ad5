#!/usr/bin/env bash
# The Python package's tests (friq-py/tests, pytest on the real gymnasium): a virtual environment
# in target/py-venv with maturin, gymnasium, pytest and numpy from PyPI, the package built into it
# in the test command's `ci` profile (the same target directory as the cargo tests, so friq-core
# and friq-host are reused), and the `friq` binary of that build for the CLI round trips.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/py-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
# maturin's build hook runs `maturin` from PATH.
export PATH="$PWD/$venv/bin:$PATH"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check maturin gymnasium pytest numpy
# The `friq` binary of the test build (the same command as ci/test.sh's, so after it nothing is
# rebuilt: a `-p friq-host` build unifies other features and builds friq-core and friq-host again).
cargo test --workspace --exclude friq-py --profile ci --no-run --quiet
# No build isolation: the maturin just installed, not a fresh copy per build.
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps ${FRIQ_PIP_VERBOSE:+-v} ./friq-py
FRIQ_BIN="$PWD/target/ci/friq" "$venv/bin/python" -m pytest -q friq-py/tests "$@"

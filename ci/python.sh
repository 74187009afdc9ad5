#!/usr/bin/env bash
# The Python package's tests (friq-py/tests, pytest on the real gymnasium), after ci/test.sh's
# cargo tests. The extension is built by cargo with the whole workspace selected, as those tests
# built it (`pip install ./friq-py`, i.e. maturin, selects friq-py alone, which unifies other
# features and rebuilds friq-core and friq-host: minutes), and the package is staged from
# friq-py/python with it into target/py-stage. A virtual environment in target/py-venv gets
# gymnasium, pytest and numpy from PyPI. With --maturin the package is instead installed by pip
# as a user installs it.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/py-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check gymnasium pytest numpy
if [ "${1:-}" = "--maturin" ]; then
    shift
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check maturin
    PATH="$PWD/$venv/bin:$PATH" "$venv/bin/python" -m pip install --quiet \
        --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps ./friq-py
    export PYTHONPATH=
else
    # The extension and the `friq` binary of the test build: nothing else is rebuilt.
    PYO3_BUILD_EXTENSION_MODULE=1 cargo build --workspace --profile ci --all-targets --quiet
    stage=target/py-stage
    rm -rf "$stage"
    mkdir -p "$stage"
    cp -r friq-py/python/friq "$stage/"
    cp target/ci/lib_friq.so "$stage/friq/_friq.abi3.so"
    export PYTHONPATH="$PWD/$stage"
fi
FRIQ_BIN="$PWD/target/ci/friq" "$venv/bin/python" -m pytest -q friq-py/tests "$@"

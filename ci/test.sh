#!/usr/bin/env bash
# The test command of README.md: installs what the tests need, then tests the whole workspace
# (unit tests, the end-to-end tests in tests/, doc-tests) in the `ci` profile of Cargo.toml:
# optimised, for the end-to-end tests train real rule bases, without the release build's fat LTO.
# The Python extension (friq-py) has no cargo tests: ci/python.sh builds it (in the same feature
# set, so it reuses this build) and runs its pytest suite after the cargo tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash ci/setup.sh
cargo test --workspace --profile ci "$@"
bash ci/python.sh

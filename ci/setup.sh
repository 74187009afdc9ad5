#!/usr/bin/env bash
# Installs what the project's builds and tests need beyond a Rust toolchain: the Cortex-M4F and
# Cortex-M0 targets, QEMU for the firmware test and valgrind for the instruction budgets.
# Idempotent: does nothing when everything is present.
set -euo pipefail

for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    if ! rustup target list --installed 2>/dev/null | grep -qx "$target"; then
        echo "ci/setup.sh: adding rust target $target" >&2
        rustup target add "$target"
    fi
done

missing=()
command -v qemu-system-arm >/dev/null 2>&1 || missing+=(qemu-system-arm)
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
if [ ${#missing[@]} -gt 0 ]; then
    echo "ci/setup.sh: installing ${missing[*]}" >&2
    SUDO=""
    if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

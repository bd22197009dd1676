#!/usr/bin/env bash
# Builds (scripts/setup.sh) and runs the whole test suite. Tests on real data read ../shared/data
# beside the checkout and skip themselves when it is absent.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure -j1

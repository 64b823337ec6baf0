#!/bin/bash
# Sets up (packages + Release build) and runs every test: unit tests and MPI tests on 1 and 2 ranks.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT/build"
ctest --output-on-failure "$@"

#!/bin/bash
# Usage: scripts/run.sh [options-file] [extra lamina options]
# Sets up (packages + Release build) and runs the default scene on 2 MPI ranks.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
args=(-scene solcx -mx 64 -my 64)
if [ $# -gt 0 ] && [ -f "$1" ]; then
  args=(-options_file "$1"); shift
fi
OUT="${OUTPUT_DIR:-$ROOT/output}"
mpiexec -n 2 "$ROOT/build/lamina" "${args[@]}" -output_dir "$OUT" -summary "$OUT/summary.json" "$@"
echo "run.sh: output in $OUT (open the .xdmf in ParaView), summary in $OUT/summary.json"

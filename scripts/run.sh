#!/bin/bash
# Usage: scripts/run.sh [options-file] [extra lamina options]
# Sets up (packages + Release build) and runs on 2 MPI ranks. Without an options file: the
# paper's case 1 at q = 2 pi (input/paper/case1_q2.opts) at 128 x 64 elements to 40% shortening
# (about a minute here), then draws the amplitude plot and the layer snapshot.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The run's own directory (Lamina writes only into a directory that holds nothing but its own
# files); the plots go beside it.
OUT="${OUTPUT_DIR:-$ROOT/output/run}"
PLOTS="${OUT}_plots"
args=(-options_file "$ROOT/input/paper/case1_q2.opts" -mx 128 -my 64 -output_every 20)
fold=1
if [ $# -gt 0 ] && [[ "$1" != -* ]]; then
  if [ ! -f "$1" ]; then
    echo "run.sh: error: '$1' is not an options file (missing, or a directory)" >&2
    exit 1
  fi
  args=(-options_file "$1"); shift
  fold=0
  grep -q -- "-scene fold" "${args[1]}" && fold=1
fi
source "$ROOT/scripts/setup.sh"
mpiexec -n 2 "$ROOT/build/lamina" "${args[@]}" -output_dir "$OUT" -summary "$OUT/summary.json" "$@"
echo "run.sh: XDMF $(ls "$OUT"/*.xdmf | head -1) (open it in ParaView), summary $OUT/summary.json"
if [ $fold = 1 ]; then
  mkdir -p "$PLOTS"
  /usr/bin/python3 "$ROOT/scripts/plot_fold.py" "$OUT/summary.json" -o "$PLOTS/fold_amplitude.png" --snapshot "$OUT" \
    --title "$(basename "${args[1]}" .opts)"
  echo "run.sh: amplitude plot $PLOTS/fold_amplitude.png, layer snapshot $PLOTS/fold_amplitude_snapshot.png, series $OUT/fold_series.csv"
fi

#!/usr/bin/env bash
# Regenerate the two calibrated built-in models (li2020-model, li2020-rig) from the published
# position tables: two half-sine bows (one over the bit span, one in the middle of the collar)
# whose amplitudes, the second one's phase and the first one's extent are fitted.
# Usage: scripts/calibrate_builtins.sh OUTDIR [model ...]   (then copy OUTDIR/<model>/model.toml
# to src/bhadyn/data/models/<model>.toml)
set -euo pipefail
out=${1:-calibration}
shift || true
models=${*:-li2020-model li2020-rig}
for name in $models; do
  bhadyn calibrate "$name" --out "$out/$name" \
    --set bows.0.shape=half_sine --set bows.0.start=0 --set bows.0.end=0.5 \
    --set bows.1.shape=half_sine --set bows.1.start=0.7 --set bows.1.end=1.3 \
    --set 'bows.0.amplitude="0.4 mm"' --set 'bows.1.amplitude="1.0 mm"' \
    --fit "bows.0.amplitude=0:1.5 mm" --fit "bows.1.amplitude=0:1.5 mm" \
    --fit "bows.1.phase=-3.14159:3.14159" \
    --max-iterations 4
done

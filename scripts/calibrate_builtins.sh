#!/usr/bin/env bash
# Regenerate the two calibrated built-in models from the published position tables of
# Li et al. (2020): li2020-model (the study's numerical model) and li2020-rig (the rig's
# laser measurements). Each collar gets three small half-sine bows that turn with it; the
# bows' spans are chosen (docs/calibration.md), their amplitudes and phases are fitted.
# Afterwards copy OUT/<model>/model.toml to src/bhadyn/data/models/<model>.toml.
#
# Usage: scripts/calibrate_builtins.sh OUT [model ...]   (default: both; $WORKERS processes)
set -euo pipefail
out=${1:-calibration}
shift || true
models=${*:-li2020-model li2020-rig}
for name in $models; do
  case $name in
    li2020-model)
      # the study's model: its arc swings ride the wall at 0.3 and 1.0 m, so the middle bow
      # is long (0.7-1.3 m) and keeps the collar on the wall; the near-bit orbits come from a
      # bow over the bit span (0-0.25 m) and a longer one reaching past the touchdown point
      # (0-0.5 m), with a fitted relative phase
      shapes=(--set bows.0.shape=half_sine --set bows.0.start=0 --set bows.0.end=0.25
              --set bows.1.shape=half_sine --set bows.1.start=0 --set bows.1.end=0.5
              --set bows.2.shape=half_sine --set bows.2.start=0.7 --set bows.2.end=1.3
              --set 'bows.0.amplitude="0.085 mm"' --set 'bows.0.phase=2.66'
              --set 'bows.1.amplitude="0.470 mm"' --set 'bows.2.amplitude="0.942 mm"')
      fits=(--fit "bows.0.amplitude=0:0.6 mm" --fit "bows.0.phase=-3.14159:3.14159"
            --fit "bows.1.amplitude=0:1.0 mm" --fit "bows.2.amplitude=0:1.5 mm")
      # from a least-squares optimum (these start values are where earlier fits ended), the
      # soft-L1 loss trades the Y ranges a wall-riding arc cannot reach for X ranges it can
      how=(--loss soft_l1 --max-iterations 4) ;;
    li2020-rig)
      # the rig's rod: larger, rounder orbits everywhere (Y close to X); three short bows —
      # over the bit span (0-0.2 m), across the touchdown region (0.2-0.4 m) and in the
      # middle (0.9-1.1 m) — lift the collar off the wall once a turn
      shapes=(--set bows.0.shape=half_sine --set bows.0.start=0 --set bows.0.end=0.2
              --set bows.1.shape=half_sine --set bows.1.start=0.2 --set bows.1.end=0.4
              --set bows.2.shape=half_sine --set bows.2.start=0.9 --set bows.2.end=1.1
              --set 'bows.0.amplitude="0.326 mm"' --set 'bows.1.amplitude="0.695 mm"'
              --set 'bows.2.amplitude="0.663 mm"' --set bows.1.phase=0.881
              --set bows.2.phase=0.586)
      fits=(--fit "bows.0.amplitude=0:1.0 mm" --fit "bows.1.amplitude=0:1.0 mm"
            --fit "bows.2.amplitude=0:1.5 mm"
            --fit "bows.1.phase=-3.14159:3.14159" --fit "bows.2.phase=-3.14159:3.14159")
      # (these start values are where a least-squares fit after a 24-point Latin-hypercube
      # scan, --starts 24, ended)
      how=(--max-iterations 4) ;;
    *) echo "unknown model $name" >&2; exit 2 ;;
  esac
  bhadyn calibrate "$name" --out "$out/$name" --workers "${WORKERS:-2}" \
    "${shapes[@]}" "${fits[@]}" "${how[@]}"
done

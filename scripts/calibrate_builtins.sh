#!/usr/bin/env bash
# Regenerate the two calibrated built-in models from the published position tables of
# Li et al. (2020): li2020-model (the study's numerical model) and li2020-rig (the rig's
# laser measurements). Each collar gets small half-sine bows that turn with it; the bows'
# layout is a modelling choice (docs/calibration.md), their amplitudes and phases (and, for
# li2020-model, the ends of the two near-bit bows) are fitted.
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
      # bow over the bit span and a longer one reaching past the touchdown point, whose ends
      # are fitted with the amplitudes and the phases of the bit-span and the middle bow. The
      # table names the four states (arc, arc, "8", dot): --state-weight 5 makes a state the
      # classifier does not name cost like a relative error five times its distance from
      # that state (docs/calibration.md), so the fit keeps them.
      shapes=(--set bows.0.shape=half_sine --set bows.0.start=0 --set bows.0.end=0.168159
              --set bows.1.shape=half_sine --set bows.1.start=0 --set bows.1.end=0.43256
              --set bows.2.shape=half_sine --set bows.2.start=0.7 --set bows.2.end=1.3
              --set 'bows.0.amplitude="0.103344 mm"' --set 'bows.0.phase=2.79131'
              --set 'bows.1.amplitude="0.462047 mm"' --set 'bows.2.amplitude="0.984552 mm"'
              --set 'bows.2.phase=2.0613')
      fits=(--fit "bows.0.amplitude=0:0.6 mm" --fit "bows.0.phase=-3.14159:3.14159"
            --fit "bows.1.amplitude=0:1.0 mm" --fit "bows.2.amplitude=0:1.5 mm"
            --fit "bows.2.phase=-3.14159:3.14159"
            --fit "bows.0.end=0.1:0.3" --fit "bows.1.end=0.3:0.6")
      # (these start values are where the fits described in docs/calibration.md ended: a
      # 100-point Latin-hypercube scan, then least squares, then soft-L1 with the states, at
      # fixed 1 ms steps; from them the fit under the default error-controlled steps moves
      # each value by less than 0.3 % and gives the shipped model)
      how=(--loss soft_l1 --state-weight 5 --state-margin 0.2 --max-iterations 6) ;;
    li2020-rig)
      # the rig's rod: larger, rounder orbits everywhere (Y close to X); four short bows —
      # over the bit span (0-0.2 m), across the touchdown region (0.2-0.4 m), beyond it
      # (0.45-0.8 m) and in the middle (0.9-1.1 m) — lift the collar off the wall once a turn
      shapes=(--set bows.0.shape=half_sine --set bows.0.start=0 --set bows.0.end=0.2
              --set bows.1.shape=half_sine --set bows.1.start=0.2 --set bows.1.end=0.4
              --set bows.2.shape=half_sine --set bows.2.start=0.9 --set bows.2.end=1.1
              --set bows.3.shape=half_sine --set bows.3.start=0.45 --set bows.3.end=0.8
              --set 'bows.0.amplitude="0.350392 mm"' --set 'bows.1.amplitude="0.72281 mm"'
              --set 'bows.2.amplitude="0.763564 mm"' --set 'bows.3.amplitude="0.746278 mm"'
              --set bows.1.phase=0.877679 --set bows.2.phase=0.996306 --set bows.3.phase=1.91573)
      fits=(--fit "bows.0.amplitude=0:1.0 mm" --fit "bows.1.amplitude=0:1.0 mm"
            --fit "bows.2.amplitude=0:1.5 mm" --fit "bows.3.amplitude=0:1.2 mm"
            --fit "bows.1.phase=-3.14159:3.14159" --fit "bows.2.phase=-3.14159:3.14159"
            --fit "bows.3.phase=-3.14159:3.14159")
      # (these start values are where the fits described in docs/calibration.md ended: the
      # three-bow fit, a 40-point scan of the fourth bow, then soft-L1 over all seven)
      how=(--loss soft_l1 --max-iterations 4) ;;
    *) echo "unknown model $name" >&2; exit 2 ;;
  esac
  bhadyn calibrate "$name" --out "$out/$name" --workers "${WORKERS:-2}" \
    "${shapes[@]}" "${fits[@]}" "${how[@]}"
done

#!/usr/bin/env bash
# agglo-bonds on each finished point's frame at the peak and at the start of loading.
cd "$(dirname "$0")/../../.."
bin=${AGGLO_BIN:-build/release/apps}
mu=${MU:-0.80}
grep "peak at loading step" out/peak-bonds/run.log | while read -r _ p _ m _ _ _ _ lp _ _ _ _ every _; do
  out=out/peak-bonds/$p/mu$mu
  [ -f $out/summary.json ] || continue
  dst=docs/reproduction/peak-bonds/$p/mu$mu
  mkdir -p $dst
  k=$((lp / every))
  $bin/agglo-bonds $out/vtk --frame $k --config out/paper-grid/runs/$p/mu$mu/config.toml --out $dst/peak.json --quiet
  $bin/agglo-bonds $out/vtk --frame 0 --config out/paper-grid/runs/$p/mu$mu/config.toml --out $dst/start.json --quiet
  /usr/bin/python3 - $dst/peak.json docs/reproduction/paper-grid/runs/$p/mu$mu/compress/summary.json <<'PY'
import json,sys
a=json.load(open(sys.argv[1])); s=json.load(open(sys.argv[2]))
assert abs(a['strain']-s['peak_strain'])<1e-12, (a['strain'], s['peak_strain'])
PY
done

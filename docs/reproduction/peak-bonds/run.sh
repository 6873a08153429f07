#!/usr/bin/env bash
# Frames at the failure peak of committed grid points (MU, default 0.80): the same run as the grid's
# (its granule and configuration in out/paper-grid, as agglo-study left them),
# stopped just past the peak, a VTK frame every 1/k of the loading steps to the peak.
cd "$(dirname "$0")/../../.."
bin=${AGGLO_BIN:-build/release/apps}
export OMP_WAIT_POLICY=passive  # one job beside others
mu=${MU:-0.80}
for p in sr1/s0 sr5/s0 sr1/s1 sr5/s1 sr1/s2 sr5/s2 sr2/s0 sr2/s1 sr2/s2; do
  rec=docs/reproduction/paper-grid/runs/$p/mu$mu/compress
  src=out/paper-grid/runs/$p/mu$mu
  out=out/peak-bonds/$p/mu$mu
  [ -f $out/summary.json ] && continue
  read lp eps every <<<$(/usr/bin/python3 - $rec <<'PY'
import json,sys,csv
d=sys.argv[1]; s=json.load(open(d+'/summary.json'))
rows=list(csv.reader(open(d+'/series.csv')))[1:]
first=int(rows[0][0]); eps=s['peak_strain']
step=[int(r[0]) for r in rows if float(r[1])==eps][0]
lp=step-first
# frames about every 0.01 of strain, one of them on the peak
per=eps/lp
best=min((k for k in range(1,41) if lp%k==0), key=lambda k: abs(lp/k*per-0.01))
print(lp, eps, lp//best)
PY
)
  echo "=== $p mu $mu: peak at loading step $lp (strain $eps), frames every $every $(date -u +%FT%TZ)"
  mkdir -p $out
  $bin/agglo-compress --granule $src/granule/granule.xyzr --config $src/config.toml \
    --set compress.strain_max=$(/usr/bin/python3 -c "print($eps+0.005)") --set compress.vtk_every=$every \
    --threads 1 --quiet --out $out > $out/log 2>&1
  echo "=== $p done rc=$? $(date -u +%FT%TZ)"
done

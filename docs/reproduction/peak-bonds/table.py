#!/usr/bin/python3
"""The Rumpf-type decomposition of the peak stress, from agglo-bonds' JSON of each point's frame at
its failure peak and at the start of loading, and the point's committed summary.json.

  docs/reproduction/peak-bonds/table.py docs/reproduction/peak-bonds MU

prints the per-point table, the size ratios' means with standard errors, and the ratio of each
factor between size ratios 5 and 1 (markdown)."""
import json, math, sys, glob, os

root, mu = sys.argv[1], sys.argv[2]
grid = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'paper-grid', 'runs')
rows = []
for peak in sorted(glob.glob(f'{root}/sr*/s*/mu{mu}/peak.json')):
    parts = peak.split('/')
    sr, s = parts[-4], parts[-3]
    b = json.load(open(peak))
    b0 = json.load(open(peak.replace('peak.json', 'start.json')))
    summ = json.load(open(f'{grid}/{sr}/{s}/mu{mu}/compress/summary.json'))
    phi = summ['packing_fraction']
    a = b['all']
    rows.append(dict(sr=int(sr[2:]), s=s, S=summ['peak_stress_ratio'], eps=summ['peak_strain'],
                     phi=phi, Z=b['coordination'], xt=b['tension_fraction'],
                     m=a['mean_tensile_moment_over_gamma_r2'], g=b['size_factor'],
                     SR=phi * a['rumpf_over_phi'], SR0=phi * b0['all']['rumpf_over_phi'],
                     Z0=b0['coordination'], xt0=b0['tension_fraction'],
                     m0=b0['all']['mean_tensile_moment_over_gamma_r2'],
                     touch=a['carried_over_touching'], classes=b['classes'], edges=b['class_edges']))

keys = [('S', 'σ_p/σ_c'), ('phi', 'Φ'), ('Z', 'Z (pairs at the peak)'), ('xt', 'x_t'),
        ('m', '⟨|f| l⟩_t / γ⟨R⟩²'), ('g', 'g = ⟨R⟩³/⟨R³⟩'), ('SR', 'S_R'),
        ('touch', 'carried / touching')]
print('| size ratio | granule | ε_p | ' + ' | '.join(k[1] for k in keys) + ' | S_R at ε = 0 |')
print('|' + '---|' * (len(keys) + 4))
for r in rows:
    print(f"| {r['sr']} | {r['s']} | {r['eps']:.4f} | " +
          ' | '.join(f"{r[k]:.4g}" for k, _ in keys) + f" | {r['SR0']:.4g} |")

def stats(vals):
    n = len(vals); m = sum(vals) / n
    se = math.sqrt(sum((v - m) ** 2 for v in vals) / (n - 1) / n) if n > 1 else float('nan')
    return m, se

print()
by = {}
for r in rows: by.setdefault(r['sr'], []).append(r)
print('| size ratio | n | ' + ' | '.join(k[1] for k in keys) + ' |')
print('|' + '---|' * (len(keys) + 2))
means = {}
for sr in sorted(by):
    means[sr] = {k: stats([r[k] for r in by[sr]]) for k, _ in keys}
    print(f'| {sr} | {len(by[sr])} | ' + ' | '.join(f'{means[sr][k][0]:.4g} ± {means[sr][k][1]:.2g}' for k, _ in keys) + ' |')

for hi in (2, 5):
    if 1 not in means or hi not in means: continue
    print(f'\nratio of size ratio {hi} to size ratio 1 (means):\n')
    for k, name in keys:
        print(f'- {name}: {means[hi][k][0] / means[1][k][0]:.4f}')
    prod = 1.0
    for k in ('phi', 'Z', 'xt', 'm', 'g'): prod *= means[hi][k][0] / means[1][k][0]
    print(f'- product of the five factors: {prod:.4f}')

for sr in (2, 5):
    group = by.get(sr, [])
    if not group: continue
    print(f'\nby class of pair, size ratio {sr} (mean over {len(group)} granules):\n')
    print('| smaller sphere (µm) | larger sphere (µm) | pairs | in tension | ⟨|f| l⟩_t / γ⟨R⟩² | carried / touching | share of S_R |')
    print('|---|---|---:|---:|---:|---:|---:|')
    e = group[0]['edges']
    name = lambda k: f"{1e6 * e[k]:.2f}–{1e6 * e[k + 1]:.2f}"
    for c in range(len(group[0]['classes'])):
        rows_c = [r['classes'][c] for r in group]
        mean = lambda key: sum(x[key] for x in rows_c) / len(rows_c)
        first = rows_c[0]
        print(f"| {name(first['small_class'])} | {name(first['large_class'])} | {mean('pairs'):.0f} | "
              f"{mean('tension_fraction'):.3f} | {mean('mean_tensile_moment_over_gamma_r2'):.3g} | "
              f"{mean('carried_over_touching'):.3f} | {mean('share_of_rumpf'):.3f} |")

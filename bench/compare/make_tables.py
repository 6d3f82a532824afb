#!/usr/bin/env python3
"""Turns run.sh outputs (compare_qp output, one file per run) into markdown tables on stdout:
timing per run, correctness (first run), the per-run claims ours vs best other, per-m timing.

    make_tables.py RESULTS/run1.txt [RESULTS/run2.txt ...] > tables.md
"""
import re, sys
from collections import OrderedDict

def parse(path):
    time, timem, check = OrderedDict(), {}, OrderedDict()
    for line in open(path):
        kv = dict(re.findall(r'(\w+)=(\S+)', line))
        if line.startswith('TIME '):
            time[(int(kv['n']), kv['solver'])] = {k: float(kv[k]) for k in ('p50', 'p90', 'p99', 'max', 'mean')}
        elif line.startswith('TIMEM '):
            timem[(int(kv['n']), kv['solver'], int(kv['m']))] = {k: float(kv[k]) for k in ('p50', 'p90', 'p99')}
        elif line.startswith('CHECK '):
            st = line.split('statuses=')[1].strip()
            check[(int(kv['n']), kv['solver'])] = (int(kv['dis_vs_ours']), float(kv['max_vs_ours']),
                                                   int(kv['dis_vs_xstar']), float(kv['max_vs_xstar']), st)
    return time, timem, check

runs = [parse(p) for p in sys.argv[1:]]
names = [p.split('/')[-1].replace('.txt', '') for p in sys.argv[1:]]
ns = [1, 6, 12, 20, 32]
solvers = list(OrderedDict.fromkeys(s for (_, s) in runs[0][2]))
timed = list(OrderedDict.fromkeys(s for (_, s) in runs[0][0]))

for name, (time, timem, check) in zip(names, runs):
    print(f'\n### Timing, {name}: p50 / p90 / p99 / mean [ns]\n')
    print('| solver | ' + ' | '.join(f'n={n}' for n in ns) + ' |')
    print('|---|' + '---|' * len(ns))
    for s in timed:
        cells = []
        for n in ns:
            t = time.get((n, s))
            cells.append('—' if t is None else f"{t['p50']:.0f} / {t['p90']:.0f} / {t['p99']:.0f} / {t['mean']:.0f}")
        print(f'| {s} | ' + ' | '.join(cells) + ' |')

time, timem, check = runs[0]
print('\n### Correctness (all 4096 instances per n): disagreements > 1e-6 vs ours | vs x* (max |dx|), statuses\n')
print('| solver | n | dis vs ours | max vs ours | dis vs x* | max vs x* | statuses |')
print('|---|---|---|---|---|---|---|')
for s in solvers:
    for n in ns:
        c = check.get((n, s))
        if c: print(f'| {s} | {n} | {c[0]} | {c[1]:.2g} | {c[2]} | {c[3]:.2g} | {c[4]} |')

print('\n### Claims per run: ours p50 vs best other p50 (ratio), ours p99 / ours p50\n')
print('| run | n | ours p50 | best other (p50) | other/ours | ours ≤ ½·best? | ours p99 | p99/p50 | p99 ≤ 2·p50? | ours mean | best other mean | mean ratio |')
print('|---|---|---|---|---|---|---|---|---|---|---|---|')
for name, (time, timem, check) in zip(names, runs):
    for n in ns:
        o = time[(n, 'ours')]
        others = [(time[(n, s)]['p50'], s) for s in timed if s != 'ours' and (n, s) in time]
        bp, bs = min(others)
        bm, bms = min((time[(n, s)]['mean'], s) for s in timed if s != 'ours' and (n, s) in time)
        print(f"| {name} | {n} | {o['p50']:.0f} | {bs} ({bp:.0f}) | {bp/o['p50']:.2f} | {'yes' if o['p50'] <= bp/2 else 'NO'} | "
              f"{o['p99']:.0f} | {o['p99']/o['p50']:.2f} | {'yes' if o['p99'] <= 2*o['p50'] else 'NO'} | {o['mean']:.0f} | {bms} ({bm:.0f}) | {bm/o['mean']:.2f} |")

for name, (time, timem, check) in zip(names, runs):
    print(f'\n### Per active-row count m (instances i ≡ m mod 4), {name}: p50 / p90 / p99 [ns]\n')
    print('| solver | m | ' + ' | '.join(f'n={n}' for n in ns) + ' |')
    print('|---|---|' + '---|' * len(ns))
    for s in timed:
        for m in range(4):
            cells = []
            for n in ns:
                t = timem.get((n, s, m))
                cells.append('—' if t is None else f"{t['p50']:.0f} / {t['p90']:.0f} / {t['p99']:.0f}")
            print(f'| {s} | {m} | ' + ' | '.join(cells) + ' |')

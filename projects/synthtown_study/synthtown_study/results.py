"""The study's results: the paper-layout tables of every detector and test history in
``OUT/results.md``, and the same figures in ``OUT/results.json``."""
import os.path as osp
from typing import List, Optional

from asyncdepth_plugin.utils import atomic_write, dump_atomic

from .comparison import format_comparison
from .history_buckets import bucket_files, format_history_buckets

__all__ = ['write_results', 'UNITS']

#: What the numbers of each ``results.json`` entry are.
UNITS = dict(rows='metric fraction (0.0675 is 6.75 mAP)',
             baseline_seed_spread='metric fraction, as rows',
             gains='mAP points', gain_intervals='mAP points', seed_gains='mAP points')


def write_results(out: str, world: dict, iters: Optional[int], train_seed: int,
                  options: dict, rows_by_detector: dict, gains: dict, ablations: dict,
                  figure_files: List[str], spreads: dict, intervals: Optional[dict] = None,
                  buckets: Optional[dict] = None,
                  seed_gains: Optional[dict] = None,
                  bucket_baselines: Optional[dict] = None) -> dict:
    """Write ``OUT/results.md`` (the paper-layout tables, one per detector and test
    history) and ``OUT/results.json`` atomically; returns their paths and the rows.

    ``intervals``: per table, per AsyncDepth run, the paired bootstrap interval of its mAP
    gain (``paired_bootstrap_gain``); ``buckets``: per table, per run, the metric's
    ``by_history`` (a table and ``OUT/history_buckets_<table>.png``), each run's bucket gain
    over the baseline that ``bucket_baselines`` (per table, run -> baseline run) names or
    over the table's first row; ``seed_gains``: per
    table, the AsyncDepth gain of every training seed over the baseline of its seed, their
    mean and the AsyncDepth seed spread. ``results.json`` names the unit of each entry
    under ``units`` (``UNITS``)."""
    intervals, buckets, seed_gains = intervals or {}, buckets or {}, seed_gains or {}
    bucket_baselines = bucket_baselines or {}
    md = [f'# SynthTown study: preset {world["preset"]}, {world["format"]} layout, world '
          f'seed {world["seed"]}'
          + (f', {world["drives"]} drives a route' if 'drives' in world else ''), '',
          f'Training: {"config default" if iters is None else iters} iterations, seed '
          f'{train_seed}, the same schedule for every run. Evaluation: the held-out '
          f'{"region" if world["format"] == "lyft" else "dates"}, the paper\'s metric '
          '(AP in %).' + (f' Options: `{options}`.' if options else ''), '']
    for det, rows in rows_by_detector.items():
        g = gains[det]
        title = det.split('@')[0]
        if '@' in det:
            title += (f', test samples with {det.split("@")[1]}-only history (the same '
                      'checkpoints)')
        md += [f'## {title}: baseline vs +AsyncDepth (Table I / II layout)', '',
               format_comparison(rows, ['Method']), '',
               'Gain of AsyncDepth: ' + ', '.join(f'{k} {v:+.2f}' for k, v in g.items()), '']
        for run, iv in intervals.get(det, {}).items():
            md += [_interval_line(run, iv), '']
        if det in spreads:
            md += [f'Baseline seed spread (largest minus smallest mAP): '
                   f'{100 * spreads[det]:.2f}', '']
        if det in seed_gains:
            md += [_seed_gain_line(seed_gains[det]), '']
        if det in buckets:
            md += ['mAP by the number of earlier drives of the test sample\'s place (the '
                   'same checkpoints and samples; bucket 0: a road without history):', '',
                   format_history_buckets(buckets[det], rows[0]['labels'][0],
                                          bucket_baselines.get(det)), '',
                   f'Plot: `history_buckets_{det.replace("@", "_at_")}.png`', '']
        if det in ablations:
            md += [f'Test-time ablations: `{osp.relpath(ablations[det]["markdown"], out)}`',
                   '', open(ablations[det]['markdown']).read().split('\n', 2)[-1], '']
    if figure_files:
        md += ['## Figures', ''] + [f'- `{osp.relpath(f, out)}`' for f in figure_files] + ['']
    plots = bucket_files(out, buckets)
    text = '\n'.join(md)
    md_path, json_path = osp.join(out, 'results.md'), osp.join(out, 'results.json')
    dump_atomic(dict(world=world, iters=iters, train_seed=train_seed, options=options,
                     rows={d: r for d, r in rows_by_detector.items()}, gains=gains,
                     baseline_seed_spread=spreads, gain_intervals=intervals,
                     seed_gains=seed_gains,
                     history_buckets=buckets, history_plots=plots,
                     history_bucket_baselines=bucket_baselines,
                     ablation={d: a['json'] for d, a in ablations.items()},
                     figures=figure_files, units=UNITS), json_path)
    atomic_write(md_path, lambda f: f.write(text.encode()))
    return dict(results=md_path, json=json_path, rows=rows_by_detector, gains=gains,
                ablation={d: a['markdown'] for d, a in ablations.items()},
                figures=figure_files, intervals=intervals, history_plots=plots)



def _interval_line(run: str, iv: dict) -> str:
    """'Gain of RUN: mAP +x.xx, 95 % paired bootstrap interval [a, b] over N test scenes'."""
    if iv.get('low') is None:
        return (f'Gain of {run}: no bootstrap interval ({iv.get("num_groups", 0)} test scene; '
                'the paired bootstrap resamples at least 2)')
    return (f'Gain of {run}: mAP {iv["gain"]:+.2f}, {100 * iv["level"]:.0f} % paired bootstrap '
            f'interval [{iv["low"]:+.2f}, {iv["high"]:+.2f}] over {iv["num_groups"]} test '
            f'scenes ({iv["num_resamples"]} resamples, seed {iv["seed"]})')


def _seed_gain_line(sg: dict) -> str:
    """'Gain per training seed (over the baseline of the same seed): ...; mean ...'."""
    per = ', '.join(f'seed {s} {"n/a" if g is None else f"{g:+.2f}"}'
                    for s, g in zip(sg['seeds'], sg['gains']))
    mean = 'n/a' if sg['mean_gain'] is None else f'{sg["mean_gain"]:+.2f}'
    return (f'Gain per training seed (each over the baseline of its seed where one was '
            f'trained): {per}; mean {mean}. AsyncDepth seed spread (largest minus smallest '
            f'mAP): {sg["asyncdepth_spread"]:.2f}')

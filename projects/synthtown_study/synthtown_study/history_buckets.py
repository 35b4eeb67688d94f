"""The study's table and plot of AP by available history: the test samples grouped by the
number of earlier drives of their place (the metric's ``by_history``), the baseline and
each AsyncDepth run on the same samples."""
import os.path as osp
from typing import Dict, List, Optional

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from asyncdepth_plugin.utils import atomic_write  # noqa: E402

__all__ = ['format_history_buckets', 'plot_history_buckets']


def _pct(v: Optional[float]) -> str:
    return 'n/a' if v is None else f'{100 * v:.1f}'


def format_history_buckets(by_run: Dict[str, dict], baseline: str,
                           baselines: Optional[Dict[str, str]] = None) -> str:
    """A markdown table: one row per bucket of earlier drives, its frames, the baseline's
    mAP, each other run's mAP and its gain over its baseline.

    Args:
        by_run (dict): run name -> the metric's ``by_history`` (bucket -> ``num_frames``,
            ``mAP``, ...), the baselines among them.
        baseline (str): The baseline's run name (the first column; the baseline of every
            run that ``baselines`` does not name).
        baselines (dict, optional): run name -> the run its gain is over (an AsyncDepth
            seed over the baseline of the same training seed); its column says so.
    """
    baselines = dict(baselines or {})
    for run, base in baselines.items():
        if run not in by_run or base not in by_run:
            raise KeyError(f'history buckets: no run {run if run not in by_run else base!r} '
                           f'among {sorted(by_run)}')
    others = [r for r in by_run if r != baseline]
    head = ['earlier drives', 'test frames', f'{baseline} mAP'] + [
        x for r in others for x in (
            f'{r} mAP', 'gain' if baselines.get(r, baseline) == baseline
            else f'gain over {baselines[r]}')]
    lines = ['| ' + ' | '.join(head) + ' |', '| ' + ' | '.join('---' for _ in head) + ' |']
    for bucket, base in by_run[baseline].items():
        cells = [bucket, str(base['num_frames']), _pct(base['mAP'])]
        for r in others:
            v = by_run[r][bucket]['mAP']
            ref = by_run[baselines.get(r, baseline)][bucket]['mAP']
            gain = None if v is None or ref is None else f'{100 * (v - ref):+.1f}'
            cells += [_pct(v), gain or 'n/a']
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def plot_history_buckets(by_run: Dict[str, dict], path: str, title: str) -> str:
    """Grouped bars: mAP per bucket of earlier drives, one bar per run; written to ``path``
    atomically. Empty buckets are left blank."""
    runs = list(by_run)
    buckets = list(by_run[runs[0]])
    width = 0.8 / max(len(runs), 1)
    fig, ax = plt.subplots(figsize=(1.6 + 1.3 * len(buckets), 3.6))
    for i, run in enumerate(runs):
        vals = [by_run[run][b]['mAP'] for b in buckets]
        xs = [k + (i - (len(runs) - 1) / 2) * width for k in range(len(buckets))]
        ax.bar([x for x, v in zip(xs, vals) if v is not None],
               [100 * v for v in vals if v is not None], width, label=run,
               color=f'C{i}', edgecolor='black', linewidth=0.5)
    frames = [by_run[runs[0]][b]['num_frames'] for b in buckets]
    ax.set_xticks(range(len(buckets)))
    ax.set_xticklabels([f'{b}\n({n} frames)' for b, n in zip(buckets, frames)], fontsize=8)
    ax.set_xlabel('earlier drives of the place')
    ax.set_ylabel('mAP 0-50 m (%)')
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(axis='y', alpha=0.3)
    fig.tight_layout()
    try:
        atomic_write(path, lambda f: fig.savefig(f, format='png', dpi=110,
                                                 bbox_inches='tight'))
    finally:
        plt.close(fig)
    return path


def bucket_files(out: str, by_detector: Dict[str, Dict[str, dict]]) -> List[str]:
    """One plot per detector and history: ``OUT/history_buckets_<detector>.png``."""
    paths = []
    for key, by_run in by_detector.items():
        name = key.replace('@', '_at_')
        paths.append(plot_history_buckets(
            by_run, osp.join(out, f'history_buckets_{name}.png'),
            f'{key.split("@")[0]}: mAP by earlier drives (past-only history)'))
    return paths

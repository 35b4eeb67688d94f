"""The report's plots, drawn from the saved results of the SynthTown study.

    python -m projects.synthtown_study.synthtown_study.report_plots \\
        --results projects/synthtown_study/results --out projects/synthtown_study/figures

Reads the JSON files of ``--results`` (the measured figures, each entry with its setting,
seeds and command) and writes one PNG per plot to ``--out``:

- ``gain_by_range_fcos3d.png``, ``gain_by_range_lift-splat.png``: AsyncDepth minus
  baseline, car AP at 0-30 m and 30-50 m and pedestrian AP at 0-50 m, per setting
  (``detector_comparisons.json``);
- ``nmax.png``: AP against the number of past traversals at test time (``nmax.json``);
- ``localisation_noise.png``: mAP and car AP against test-time translation noise
  (``localisation_noise.json``);
- ``depth_branches_latency.png``: mAP against the latency of each depth branch
  (``depth_branches.json``);
- ``history.png``: the gain of AsyncDepth when the test samples' traversals may be any
  drive (the paper's protocol) and when they are earlier drives only (``history.json``);
- ``traversal_dropout.png``: per setting, mAP against N_max and mAP per bucket of earlier
  drives (past-only history) of the baseline, AsyncDepth and AsyncDepth trained with
  traversal dropout (``traversal_dropout.json``).

Every PNG is written to a temporary file in ``--out`` and renamed, so a plot on disk is
complete or absent. A missing file, key or a value of the wrong type raises
:class:`ResultsError` naming the file and the key.
"""
import argparse
import json
import os.path as osp
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from asyncdepth_plugin.utils import atomic_write  # noqa: E402

__all__ = ['ResultsError', 'load_results', 'plot_gain_by_range', 'plot_nmax',
           'plot_localisation_noise', 'plot_depth_branches', 'plot_history',
           'plot_traversal_dropout', 'model_colours', 'make_plots', 'main']

COMPARISONS = 'detector_comparisons.json'
NMAX = 'nmax.json'
NOISE = 'localisation_noise.json'
BRANCHES = 'depth_branches.json'
HISTORY = 'history.json'
DROPOUT = 'traversal_dropout.json'
RANGE_METRICS = [('car_0_30', 'car 0-30 m'), ('car_30_50', 'car 30-50 m'),
                 ('pedestrian_0_50', 'pedestrian 0-50 m')]
HISTORY_METRICS = [('mAP', 'mAP 0-50 m')] + RANGE_METRICS
DETECTOR_FILES = {'FCOS3D': 'gain_by_range_fcos3d.png',
                  'Lift-Splat': 'gain_by_range_lift-splat.png'}


class ResultsError(ValueError):
    """A results file is missing, unreadable, or lacks a key the plots need."""


class _Entry:
    """A mapping read from a results file that names the file and its own place in it
    in every error."""

    def __init__(self, data: Any, path: str, where: str):
        if not isinstance(data, dict):
            raise ResultsError(f'{path}: {where or "top level"} must be a JSON object, '
                               f'got {type(data).__name__}')
        self.data, self.path, self.where = data, path, where

    def _name(self, key: str) -> str:
        return f'{self.where}.{key}' if self.where else key

    def has(self, key: str) -> bool:
        return key in self.data

    def get(self, key: str) -> Any:
        if key not in self.data:
            raise ResultsError(f"{self.path}: missing key '{self._name(key)}'")
        return self.data[key]

    def text(self, key: str) -> str:
        value = self.get(key)
        if not isinstance(value, str) or not value:
            raise ResultsError(f"{self.path}: key '{self._name(key)}' must be a non-empty "
                               f'string, got {value!r}')
        return value

    def num(self, key: str) -> float:
        value = self.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ResultsError(f"{self.path}: key '{self._name(key)}' must be a number, "
                               f'got {value!r}')
        return float(value)

    def span(self, key: str) -> List[float]:
        """A number, or a [low, high] range of two numbers, as [low, high]."""
        value = self.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return [float(value), float(value)]
        if (isinstance(value, list) and len(value) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                        for v in value) and value[0] <= value[1]):
            return [float(v) for v in value]
        raise ResultsError(f"{self.path}: key '{self._name(key)}' must be a number or a "
                           f'[low, high] pair, got {value!r}')

    def sub(self, key: str) -> '_Entry':
        return _Entry(self.get(key), self.path, self._name(key))

    def entries(self, key: str) -> List['_Entry']:
        value = self.get(key)
        if not isinstance(value, list) or not value:
            raise ResultsError(f"{self.path}: key '{self._name(key)}' must be a non-empty "
                               f'list, got {value!r}')
        return [_Entry(v, self.path, f'{self._name(key)}[{i}]') for i, v in enumerate(value)]


def load_results(results_dir: str, name: str) -> _Entry:
    """The top-level object of ``results_dir/name``; errors name the file."""
    path = osp.join(results_dir, name)
    try:
        with open(path, encoding='utf-8') as f:
            data = json.load(f)
    except FileNotFoundError:
        raise ResultsError(f'{path}: results file not found') from None
    except json.JSONDecodeError as e:
        raise ResultsError(f'{path}: not valid JSON ({e})') from None
    return _Entry(data, path, '')


def _checked(entry: _Entry, required: Sequence[str], command: bool = True) -> None:
    """Every entry must say what it measured and how (setting, seeds, command)."""
    for key in required:
        entry.get(key)
    entry.text('setting')
    if command:
        entry.text('command')


def _save(fig: 'plt.Figure', out_dir: str, name: str) -> str:
    """Write ``fig`` as ``out_dir/name`` atomically (``atomic_write``) and close it."""
    path = osp.join(out_dir, name)
    try:
        atomic_write(path, lambda f: fig.savefig(f, format='png', dpi=110, bbox_inches='tight'))
    finally:
        plt.close(fig)
    return path


def plot_gain_by_range(results_dir: str, out_dir: str) -> List[str]:
    """One bar chart per detector: the gain of AsyncDepth over its baseline in car AP
    0-30 m, car AP 30-50 m and pedestrian AP 0-50 m, for every setting measured."""
    top = load_results(results_dir, COMPARISONS)
    rows: Dict[str, List[tuple]] = {}
    for c in top.entries('comparisons'):
        _checked(c, ['id', 'detector', 'label', 'training_seeds'])
        base, ad = c.sub('baseline'), c.sub('asyncdepth')
        gains = [ad.num(k) - base.num(k) for k, _ in RANGE_METRICS]
        rows.setdefault(c.text('detector'), []).append((c.text('label'), gains))
    unknown = sorted(set(rows) - set(DETECTOR_FILES))
    if unknown:
        raise ResultsError(f"{top.path}: unknown detector(s) {unknown} in key "
                           f"'comparisons[].detector'; known: {sorted(DETECTOR_FILES)}")
    written = []
    for detector, name in DETECTOR_FILES.items():
        if detector not in rows:
            raise ResultsError(f"{top.path}: no entry of 'comparisons' has detector "
                               f"'{detector}'")
        labels = [r[0] for r in rows[detector]]
        fig, ax = plt.subplots(figsize=(max(4.5, 1.25 * len(labels) + 1.5), 4.2))
        width = 0.8 / len(RANGE_METRICS)
        for j, (_, title) in enumerate(RANGE_METRICS):
            xs = [i + (j - (len(RANGE_METRICS) - 1) / 2) * width for i in range(len(labels))]
            ax.bar(xs, [r[1][j] for r in rows[detector]], width, label=title)
        ax.axhline(0.0, color='black', linewidth=0.8)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, fontsize=7)
        ax.set_ylabel('AsyncDepth - baseline (AP points)')
        ax.set_title(f'{detector}: gain by range (one AsyncDepth training seed per setting)')
        ax.legend(fontsize=8)
        ax.grid(axis='y', alpha=0.3)
        written.append(_save(fig, out_dir, name))
    return written


def _curve_plot(top: _Entry, x_key: str, metrics: Sequence[tuple], xlabel: str,
                title: str, out_dir: str, name: str, ncols: int = 3,
                x_ticks: Optional[Callable[[List[float]], List[float]]] = None) -> str:
    """Lines of ``metrics`` against ``x_key`` for every curve of ``top``, one panel per
    metric, with each curve's baseline on the same frames dashed where it was measured."""
    curves = top.entries('curves')
    for c in curves:
        _checked(c, ['id', 'label', 'training_seed', 'baseline', 'points'])
    ncols = min(ncols, len(metrics))
    nrows = -(-len(metrics) // ncols)
    fig, grid = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.9 * nrows), squeeze=False)
    axes = [list(grid.flat)]
    for ax in axes[0][len(metrics):]:
        ax.set_visible(False)
    xs_all: List[float] = []
    for ci, c in enumerate(curves):
        color = f'C{ci % 10}'
        points = c.entries('points')
        base = c.sub('baseline')
        for ax, (key, metric_title) in zip(axes[0], metrics):
            pts = [(p.num(x_key), p.num(key)) for p in points if key == 'mAP' or p.has(key)]
            if not pts:
                continue
            pts.sort()
            xs_all += [p[0] for p in pts]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], 'o-', color=color,
                    label=c.text('label'))
            if base.has(key):
                ax.axhline(base.num(key), color=color, linestyle='--', linewidth=0.9)
            ax.set_title(metric_title)
    for ax in axes[0][:len(metrics)]:
        ax.set_xlabel(xlabel)
        ax.set_ylabel('AP (%)')
        ax.grid(alpha=0.3)
        if x_ticks is not None and xs_all:
            ax.set_xticks(x_ticks(xs_all))
    axes[0][0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, out_dir, name)


def plot_nmax(results_dir: str, out_dir: str) -> str:
    """AP against N_max, the number of past traversals at test time."""
    return _curve_plot(
        load_results(results_dir, NMAX), 'n_max',
        [('mAP', 'mAP 0-50 m'), ('car_0_30', 'car AP 0-30 m'),
         ('car_30_50', 'car AP 30-50 m'), ('pedestrian_0_50', 'pedestrian AP 0-50 m')],
        'N_max (past traversals at test time)',
        'N_max at test time (dashed: the baseline on the same frames)', out_dir, 'nmax.png',
        ncols=2, x_ticks=lambda xs: sorted(set(xs)))


def plot_localisation_noise(results_dir: str, out_dir: str) -> str:
    """mAP and car AP against the test-time translation noise of the past poses."""
    return _curve_plot(
        load_results(results_dir, NOISE), 'sigma_t',
        [('mAP', 'mAP 0-50 m'), ('car_0_30', 'car AP 0-30 m'),
         ('car_30_50', 'car AP 30-50 m')],
        'translation noise sigma_t (m)',
        'Localisation noise at test time (dashed: the baseline on the same frames)',
        out_dir, 'localisation_noise.png')


def plot_depth_branches(results_dir: str, out_dir: str) -> str:
    """mAP against latency of each depth branch: one panel per measured resolution of
    each group (forward-time overhead, %), or the training step time (s) for a group
    without a forward-time benchmark."""
    top = load_results(results_dir, BRANCHES)
    panels = []   # (group, resolution or None)
    for g in top.entries('groups'):
        _checked(g, ['id', 'label', 'training_seed', 'baseline', 'branches',
                     'latency_resolutions'], command=False)   # a command per branch
        resolutions = g.get('latency_resolutions')
        if not isinstance(resolutions, list):
            raise ResultsError(f"{top.path}: key '{g.where}.latency_resolutions' must be a "
                               f'list, got {resolutions!r}')
        panels += [(g, r) for r in resolutions] or [(g, None)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 4.0), squeeze=False)
    for ax, (g, res) in zip(axes[0], panels):
        base = g.sub('baseline')
        for bi, b in enumerate(g.entries('branches')):
            b.text('name')
            b.text('command')
            mAP = b.num('mAP')
            if res is None:
                lo = hi = b.num('step_s')
            else:
                lo, hi = b.sub('latency_overhead_pct').span(res)
            x = (lo + hi) / 2
            ax.errorbar([x], [mAP], xerr=[[x - lo], [hi - x]], fmt='o', color=f'C{bi}',
                        capsize=3)
            ax.annotate(b.text('name'), (x, mAP), textcoords='offset points',
                        xytext=(4, 4), fontsize=8)
        ax.axhline(base.num('mAP'), color='gray', linestyle='--', linewidth=0.9,
                   label=f'baseline {base.num("mAP"):.1f} mAP')
        if res is None:
            ax.plot([base.num('step_s')], [base.num('mAP')], 's', color='gray')
            ax.set_xlabel('training step (s)')
        else:
            ax.axvline(15.0, color='red', linestyle=':', linewidth=0.9,
                       label='+15 % latency target')
            ax.set_xlabel(f'latency overhead over the baseline at {res} (%)')
        ax.set_ylabel('mAP 0-50 m')
        ax.set_title(g.text('label'), fontsize=9)
        ax.margins(x=0.2, y=0.15)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc='best')
    fig.suptitle('Depth branches: accuracy against latency (one training seed each)',
                 fontsize=10)
    fig.tight_layout()
    return _save(fig, out_dir, 'depth_branches_latency.png')


def plot_history(results_dir: str, out_dir: str) -> str:
    """Per setting, the gain of AsyncDepth (mAP, car AP by range, pedestrian AP) under
    the two test histories: any drive (hatched) and earlier drives only (solid)."""
    top = load_results(results_dir, HISTORY)
    settings = top.entries('settings')
    fig, axes = plt.subplots(1, len(settings), figsize=(4.8 * len(settings), 4.2),
                             squeeze=False)
    width = 0.38
    for ax, st in zip(axes[0], settings):
        _checked(st, ['id', 'label', 'training_seeds'])
        for h, (history, style) in enumerate([('any', dict(hatch='//', alpha=0.55)),
                                              ('past', dict())]):
            res = st.sub(history)
            res.get('test_samples')
            base, ad = res.sub('baseline'), res.sub('asyncdepth')
            gains = [ad.num(k) - base.num(k) for k, _ in HISTORY_METRICS]
            xs = [i + (h - 0.5) * width for i in range(len(HISTORY_METRICS))]
            ax.bar(xs, gains, width, color=[f'C{i}' for i in range(len(gains))],
                   edgecolor='black', linewidth=0.5,
                   label=f'{history} ({res.num("test_samples"):.0f} test samples)', **style)
        ax.axhline(0.0, color='black', linewidth=0.8)
        ax.set_xticks(range(len(HISTORY_METRICS)))
        ax.set_xticklabels([t for _, t in HISTORY_METRICS], fontsize=7)
        ax.set_ylabel('AsyncDepth - baseline (AP points)')
        ax.set_title(st.text('label'), fontsize=9)
        ax.legend(fontsize=7, title='test history', title_fontsize=7)
        ax.grid(axis='y', alpha=0.3)
    fig.suptitle('Past-only history at test time: the same checkpoints, the gain under each '
                 'history', fontsize=10)
    fig.tight_layout()
    return _save(fig, out_dir, 'history.png')


def model_colours(labels_per_row: Sequence[Sequence[str]]) -> Dict[str, str]:
    """One matplotlib colour per model label, the same in every row of a figure, in the
    order the labels first appear (a row without a model does not shift the others)."""
    colours: Dict[str, str] = {}
    for labels in labels_per_row:
        for label in labels:
            colours.setdefault(label, f'C{len(colours)}')
    return colours


def plot_traversal_dropout(results_dir: str, out_dir: str) -> str:
    """Per setting (a row): mAP against N_max of every AsyncDepth model with the
    baseline dashed, and mAP per bucket of earlier drives under past-only history (the
    baseline's bars first, every model on the same samples)."""
    top = load_results(results_dir, DROPOUT)
    settings = top.entries('settings')
    fig, axes = plt.subplots(len(settings), 2, figsize=(10.5, 4.1 * len(settings)),
                             squeeze=False)
    colours = model_colours([[m.text('label') for m in st.entries('models')]
                             for st in settings])
    for (ax_n, ax_b), st in zip(axes, settings):
        _checked(st, ['id', 'label', 'training_seeds', 'baseline', 'models'])
        base = st.sub('baseline')
        models = st.entries('models')
        ax_n.axhline(base.num('mAP'), color='gray', linestyle='--', linewidth=1.0,
                     label=f'baseline {base.num("mAP"):.2f}')
        for m in models:
            pts = sorted((p.num('n_max'), p.num('mAP')) for p in m.entries('n_max'))
            ax_n.plot([x for x, _ in pts], [y for _, y in pts], 'o-',
                      color=colours[m.text('label')], label=m.text('label'))
        ax_n.set_xticks(sorted({p.num('n_max') for m in models for p in m.entries('n_max')}))
        ax_n.set_xlabel('N_max (past traversals at test time; 0: none)')
        ax_n.set_ylabel('mAP 0-50 m (%)')
        ax_n.set_title(f'{st.text("label")}: N_max at test time', fontsize=9)
        ax_n.grid(alpha=0.3)
        ax_n.legend(fontsize=7)
        buckets = base.entries('buckets')
        names = [b.text('bucket') for b in buckets]
        rows = [('baseline', [b.num('mAP') for b in buckets])]
        for m in models:
            got = {b.text('bucket'): b.num('mAP') for b in m.entries('buckets')}
            missing = [n for n in names if n not in got]
            if missing:
                raise ResultsError(f'{top.path}: {m.where}.buckets lacks the buckets '
                                   f'{missing} of the baseline')
            rows.append((m.text('label'), [got[n] for n in names]))
        width = 0.8 / len(rows)
        for ri, (label, values) in enumerate(rows):
            xs = [i + (ri - (len(rows) - 1) / 2) * width for i in range(len(names))]
            ax_b.bar(xs, values, width, label=label,
                     color='gray' if ri == 0 else colours[label], edgecolor='black',
                     linewidth=0.4)
        ax_b.set_xticks(range(len(names)))
        ax_b.set_xticklabels([f"{n}\n({b.num('num_frames'):.0f} frames)"
                              for n, b in zip(names, buckets)], fontsize=7)
        ax_b.set_xlabel('earlier drives of the test sample\'s place (past-only history)')
        ax_b.set_ylabel('mAP 0-50 m (%)')
        ax_b.set_title(f'{st.text("label")}: by available history', fontsize=9)
        ax_b.grid(axis='y', alpha=0.3)
        # headroom above the bars for the legend
        ax_b.set_ylim(0, 1.4 * max((v for _, vals in rows for v in vals if v is not None),
                                    default=1.0))
        ax_b.legend(fontsize=7, loc='upper left', ncol=2)
    fig.suptitle('Traversal dropout: AsyncDepth where the past is missing (the first '
                 'training seed of every model)', fontsize=10)
    fig.tight_layout()
    return _save(fig, out_dir, 'traversal_dropout.png')


def make_plots(results_dir: str, out_dir: str) -> List[str]:
    """Every plot of the report; returns the written paths."""
    return (plot_gain_by_range(results_dir, out_dir)
            + [plot_nmax(results_dir, out_dir), plot_localisation_noise(results_dir, out_dir),
               plot_depth_branches(results_dir, out_dir), plot_history(results_dir, out_dir),
               plot_traversal_dropout(results_dir, out_dir)])


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--results', required=True, help='folder of the results JSON files')
    parser.add_argument('--out', required=True, help='folder for the PNGs')
    args = parser.parse_args(argv)
    try:
        paths = make_plots(args.results, args.out)
    except ResultsError as e:
        print(f'report_plots: error: {e}', file=sys.stderr)
        return 2
    for p in paths:
        print(p)
    return 0


if __name__ == '__main__':
    sys.exit(main())

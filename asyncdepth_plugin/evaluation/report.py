"""The paper's tables (markdown), the full results (JSON) and precision-recall curves (PNG).

Table layout as in the paper: one row per method, the headline value over the main range,
then for each class the value in each range bucket (e.g. 0-30, 30-50, 0-50).
"""
import json
import os.path as osp
from typing import List, Optional, Sequence

import numpy as np

from ..utils import atomic_write

__all__ = ['format_tables', 'save_report', 'plot_pr_curves']


def _fmt(v, scale, digits):
    return 'nan' if v is None or not np.isfinite(v) else f'{v * scale:.{digits}f}'


def _table(title, headline, per_class, classes, ranges, scale, digits, method, num_gt):
    def cell(r, c):
        text = _fmt(per_class[r][c], scale, digits)
        return text + '*' if num_gt[r][c] == 0 else text

    head1 = f'| Method | {title} | ' + ' | '.join(
        f'{c} {r}' for c in classes for r in ranges) + ' |'
    sep = '| --- ' * (2 + len(classes) * len(ranges)) + '|'
    row = f'| {method} | {_fmt(headline, scale, digits)} | ' + ' | '.join(
        cell(r, c) for c in classes for r in ranges) + ' |'
    return '\n'.join([head1, sep, row])


def format_tables(res: dict, classes: Sequence[str], method: str = 'this run') -> str:
    """Markdown tables: mAP (in %, as the paper), ATE, ASE, AOE by class and range; DS.

    Args:
        res (dict): Output of :func:`evaluate_detections`.
        classes (Sequence[str]): Class names, in column order.
        method (str): The row label.

    Returns:
        str: Markdown text.
    """
    ranges = list(res['mAP'])
    main = res['main']['range']
    n = res['num_gt']
    parts = [f'Main range: {main} m. AP in %, errors in m / 1-IoU / rad. '
             '`*`: no ground truth of that class in that range (AP 0 and errors 1 by '
             'definition, as in the paper).', '',
             '**mAP**', '',
             _table('mAP', res['mAP'][main], res['mAP_class'], classes, ranges, 100, 1,
                    method, n)]
    for key in ('ATE', 'ASE', 'AOE'):
        per_class = {r: {c: res['TP'][r][c][key] for c in classes} for r in ranges}
        parts += ['', f'**{key}**', '',
                  _table(key, res['mTP'][main][key], per_class, classes, ranges, 1, 2, method,
                         n)]
    parts += ['', '**DS**', '', '| Method | DS |', '| --- | --- |',
              f'| {method} | {_fmt(res["DS"][main], 1, 3)} |', '']
    return '\n'.join(parts)


def _json_ready(obj):
    if isinstance(obj, dict):
        return {str(k): _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return None if not np.isfinite(obj) else float(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def plot_pr_curves(res: dict, classes: Sequence[str], out_dir: str,
                   range_name: Optional[str] = None) -> List[str]:
    """One PNG per class: precision against recall at every distance threshold.

    Returns:
        list[str]: The written files.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    range_name = range_name or res['main']['range']
    files = []
    for cls in classes:
        curves = res['curves'][range_name][cls]
        fig, ax = plt.subplots(figsize=(4.5, 4))
        for th, curve in curves.items():
            ap = res['AP'][range_name][cls][th]
            ax.plot(curve['recall'], curve['precision'],
                    label=f'{float(th):g} m (AP {_fmt(ap, 100, 1)})')
        ax.axvline(0.1, color='grey', lw=0.5, ls=':')
        ax.axhline(0.1, color='grey', lw=0.5, ls=':')
        ax.set(xlim=(0, 1), ylim=(0, 1.02), xlabel='Recall', ylabel='Precision',
               title=f'{cls}, {range_name} m (n_gt={res["num_gt"][range_name][cls]})')
        ax.legend(loc='upper right', fontsize=8)
        fig.tight_layout()
        path = osp.join(out_dir, f'pr_{cls}_{range_name}.png')
        atomic_write(path, lambda f: fig.savefig(f, format='png', dpi=100))
        plt.close(fig)
        files.append(path)
    return files


def save_report(res: dict, classes: Sequence[str], out_dir: str, method: str = 'this run',
                plot: bool = True) -> dict:
    """Write ``metrics.json``, ``metrics.md`` and (with ``plot``) the PR-curve PNGs.

    Every file is written to a temporary name and renamed: no half-written report.

    Returns:
        dict: ``json``, ``markdown`` paths and ``curves`` (list of PNG paths).
    """
    md = format_tables(res, classes, method)
    json_path, md_path = osp.join(out_dir, 'metrics.json'), osp.join(out_dir, 'metrics.md')
    text = json.dumps(_json_ready(res), indent=1)
    atomic_write(json_path, lambda f: f.write(text.encode()))
    atomic_write(md_path, lambda f: f.write(md.encode()))
    curves = plot_pr_curves(res, classes, out_dir) if plot and 'curves' in res else []
    return dict(json=json_path, markdown=md_path, curves=curves)

"""Several evaluated models (or test-time settings) side by side, in the paper's layout.

One row per entry: the leading label columns (e.g. the method, or N_max, or the noise),
then mAP over the main range, per class AP in each range bucket (Tables I-V), the mean TP
errors ATE / ASE / AOE and DS. Values come from ``metrics.json`` of
:class:`AsyncDepthDetMetric` (the dict :func:`evaluate_detections` returns).
"""
import json
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ['comparison_rows', 'format_comparison', 'load_metrics', 'gain_summary']


def load_metrics(path: str) -> dict:
    """The results dict of a ``metrics.json`` written by the metric."""
    with open(path) as f:
        return json.load(f)


def _num(v):
    return float('nan') if v is None else float(v)


def comparison_rows(entries: Sequence[Tuple[Sequence[str], dict]],
                    classes: Optional[Sequence[str]] = None) -> List[dict]:
    """Flat rows of numbers, one per entry.

    Args:
        entries: ``(labels, res)`` pairs; ``labels`` the row's label cells, ``res`` a
            results dict (``metrics.json``).
        classes: Class columns; default: the first entry's classes in file order.

    Returns:
        list[dict]: per row ``labels``, ``mAP`` (main range), ``mAP_<range>``,
        ``AP`` {class: {range: AP}}, ``ATE``, ``ASE``, ``AOE``, ``DS`` (main range).
    """
    rows = []
    for labels, res in entries:
        main = res['main']['range']
        cls = list(classes or res['mAP_class'][main])
        rows.append(dict(
            labels=list(labels), main_range=main, classes=cls,
            mAP=_num(res['mAP'][main]),
            **{f'mAP_{r}': _num(v) for r, v in res['mAP'].items()},
            AP={c: {r: _num(res['mAP_class'][r][c]) for r in res['mAP_class']} for c in cls},
            **{k: _num(res['mTP'][main][k]) for k in ('ATE', 'ASE', 'AOE')},
            DS=_num(res['DS'][main])))
    return rows


def _f(v, scale=100.0, digits=1):
    return 'nan' if not np.isfinite(v) else f'{v * scale:.{digits}f}'


def format_comparison(rows: Sequence[dict], label_names: Sequence[str]) -> str:
    """A markdown table of :func:`comparison_rows` output (AP and mAP in %)."""
    if not rows:
        return '(no rows)'
    classes = rows[0]['classes']
    ranges = list(rows[0]['AP'][classes[0]]) if classes else []
    head = list(label_names) + [f'mAP {rows[0]["main_range"]}'] + [
        f'{c} {r}' for c in classes for r in ranges] + ['ATE', 'ASE', 'AOE', 'DS']
    lines = ['| ' + ' | '.join(head) + ' |', '| ' + ' | '.join('---' for _ in head) + ' |']
    for row in rows:
        cells = list(row['labels']) + [_f(row['mAP'])] + [
            _f(row['AP'][c][r]) for c in classes for r in ranges] + [
            _f(row[k], 1, 3) for k in ('ATE', 'ASE', 'AOE')] + [_f(row['DS'], 1, 3)]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def gain_summary(base: dict, other: dict) -> Dict[str, float]:
    """Differences ``other - base`` of two :func:`comparison_rows` rows: mAP and each
    ``mAP_<range>`` (in AP points, i.e. x100), ``DS`` (x1)."""
    out = {k: 100.0 * (other[k] - base[k]) for k in other
           if k.startswith('mAP') and isinstance(other[k], float)}
    out['DS'] = other['DS'] - base['DS']
    return out

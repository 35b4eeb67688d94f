"""Cross-range score ranking of car predictions. Usage: LABEL=frames.pkl ...
Per model: car AP (mean over thresholds) 0-30 / 30-50 / 0-50; the 0-50 AP when the scores
of predictions at 30-50 m are multiplied by alpha (alpha=1: as evaluated); and, at the
2 m threshold in the 0-50 pool, the precision of near / far predictions among the top
scores."""
import pickle
import sys

import numpy as np
from nuscenes.eval.detection.algo import calc_ap

from asyncdepth_plugin.evaluation.accumulate import _greedy_match, accumulate_class
from asyncdepth_plugin.evaluation.detection_eval import _class_arrays

ALPHAS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0)
for arg in sys.argv[1:]:
    label, path = arg.split('=', 1)
    d = pickle.load(open(path, 'rb'))
    gts, preds, car = d['gts'], d['preds'], d['classes'].index('car')
    index = {g.token: i for i, g in enumerate(gts)}
    pbf = [None] * len(gts)
    for p in preds:
        pbf[index[p.token]] = p
    def ap(lo, hi, alpha=1.0):
        g = _class_arrays(gts, car, lo, hi, True)
        p = _class_arrays(pbf, car, lo, hi, False)
        far = np.linalg.norm(p['xy'], axis=1) >= 30
        p['score'] = np.where(far, p['score'] * alpha, p['score'])
        return np.mean([calc_ap(accumulate_class(g, p, th), 0.1, 0.1)
                        for th in (0.5, 1, 2, 4)]) * 100
    print(f'{label}: car AP 0-30 {ap(0, 30):.1f}, 30-50 {ap(30, 50):.1f}, 0-50 {ap(0, 50):.1f}')
    print('  0-50 with far scores x alpha: ' +
          ', '.join(f'{a}: {ap(0, 50, a):.1f}' for a in ALPHAS))
    g = _class_arrays(gts, car, 0, 50, True)
    p = _class_arrays(pbf, car, 0, 50, False)
    order = np.argsort(-p['score'], kind='stable')
    ngt = len(g['frame'])
    gs = np.zeros(int(max(g['frame'].max(), p['frame'].max())) + 2, np.int64)
    np.add.at(gs, g['frame'] + 1, 1); gs = np.cumsum(gs)
    m = _greedy_match(p['frame'][order], np.ascontiguousarray(p['xy'][order], float), gs,
                      np.ascontiguousarray(g['xy'], float), 2.0)
    tp = m >= 0
    far = np.linalg.norm(p['xy'][order], axis=1) >= 30
    gfar = np.linalg.norm(g['xy'], axis=1) >= 30
    print(f'  {ngt} cars ({gfar.sum()} far), {len(order)} predictions ({far.sum()} far)')
    for k in (ngt // 4, ngt // 2, ngt):
        s = slice(0, k)
        print(f'  top {k}: far share {far[s].mean():.2f}, precision near '
              f'{tp[s][~far[s]].mean():.2f} far {tp[s][far[s]].mean():.2f}, score at k '
              f'{p["score"][order][k - 1]:.3f}')
    for name, sel in (('near', ~far), ('far', far)):
        sc, t = p['score'][order][sel], tp[sel]
        q = np.quantile(sc, [0.5, 0.9, 0.99])
        print(f'  {name} preds: score median {q[0]:.3f} p90 {q[1]:.3f} p99 {q[2]:.3f}; '
              f'TP score median {np.median(sc[t]) if t.any() else float("nan"):.3f}, '
              f'FP score p90 {np.quantile(sc[~t], 0.9):.3f}')

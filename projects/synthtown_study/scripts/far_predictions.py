"""What the confident far car predictions lie on. Usage: LABEL=frames.pkl ...
Car predictions of score >= S at 30-50 m, by what lies within 4 m (the loosest matching
threshold), in this order: an evaluated car at 30-50 m; a car the evaluation leaves out
(no LiDAR point); a car of another range; an object of another class; nothing."""
import pickle
import sys

import numpy as np

S = 0.4
for arg in sys.argv[1:]:
    label, path = arg.split('=', 1)
    d = pickle.load(open(path, 'rb'))
    gts, car = d['gts'], d['classes'].index('car')
    by = {g.token: g for g in gts}
    n = dict(total=0, evaluated=0, zero_pts=0, other_range=0, other_class=0, nothing=0)
    zp_all = far_all = 0
    for g in gts:
        dist = g.ego_dist()
        m = (g.labels == car) & (dist >= 30) & (dist < 50)
        far_all += m.sum(); zp_all += (m & (g.num_pts == 0)).sum()
    for p in d['preds']:
        g = by[p.token]
        pxy = p.centers[:, :2] - p.ego_xy
        pd = np.linalg.norm(pxy, axis=1)
        sel = (p.labels == car) & (p.scores >= S) & (pd >= 30) & (pd < 50)
        gxy = g.centers[:, :2] - g.ego_xy
        gd = np.linalg.norm(gxy, axis=1)
        for xy in pxy[sel]:
            n['total'] += 1
            near = np.linalg.norm(gxy - xy, axis=1) < 4.0
            ev = near & (g.labels == car) & (gd >= 30) & (gd < 50) & (g.num_pts != 0)
            if ev.any():
                n['evaluated'] += 1
            elif (near & (g.labels == car) & (g.num_pts == 0)).any():
                n['zero_pts'] += 1
            elif (near & (g.labels == car)).any():
                n['other_range'] += 1
            elif near.any():
                n['other_class'] += 1
            else:
                n['nothing'] += 1
    t = n.pop('total')
    print(f'{label}: far car GT {far_all}, of which {zp_all} without a LiDAR point; '
          f'{t} far car predictions >= {S}: ' +
          ', '.join(f'{k} {v / t:.1%}' for k, v in n.items()))

"""Re-evaluate dumped frames with another min_gt_points. Usage: MIN LABEL=frames.pkl ..."""
import pickle
import sys

from asyncdepth_plugin.evaluation.detection_eval import evaluate_detections

mn = int(sys.argv[1])
for arg in sys.argv[2:]:
    label, path = arg.split('=', 1)
    d = pickle.load(open(path, 'rb'))
    r = evaluate_detections(d['gts'], d['preds'], d['classes'], min_gt_points=mn, with_curves=False)
    cells = [f"mAP {r['mAP']['0-50'] * 100:.1f}"]
    for c in d['classes']:
        cells += [f"{c} {rg} {r['mAP_class'][rg][c] * 100:.1f} (n={r['num_gt'][rg][c]})"
                  for rg in ('0-30', '30-50', '0-50')]
    m = r['main']
    cells += [f"ATE {m['ATE']:.3f} ASE {m['ASE']:.3f} AOE {m['AOE']:.3f} DS {m['DS']:.3f}"]
    print(f'min_gt_points={mn} {label}: ' + ', '.join(cells))

"""Info files, past-traversal index and traversal store from a raw Lyft / Ithaca365 tree.

    python tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
    python tools/create_data.py ithaca365 --root data/ithaca365-raw --out data/ithaca365
    python tools/create_data.py lyft --root data/synthtown-lyft --out data/synthtown-lyft-resplit
    python tools/create_data.py ithaca365 --root data/synthtown-ithaca365 \
        --out data/synthtown-ithaca365-prepared

The output is complete or absent: it is built in OUT.partial/ and renamed to OUT last; run
the same command again after an interruption and it resumes. A non-empty OUT is replaced
only with --overwrite. SynthTown (its tree carries synthtown.json) and real data are kept
apart: OUT records its source, and a folder of prepared data of the other kind, or a raw
dataset, is refused even with --overwrite.
"""
import argparse
import json
import sys

from asyncdepth_plugin.datasets.converters import create_ithaca365, create_lyft


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('dataset', choices=['lyft', 'ithaca365'])
    parser.add_argument('--root', required=True, help='raw dataset root')
    parser.add_argument('--out', required=True, help='where infos and the store go')
    parser.add_argument('--offsets', type=float, nargs='+',
                        help='along-road offsets in m (Lyft: 0 -20 20; Ithaca365: 0 20 40, '
                        'the authors\' configs; SynthTown\'s Ithaca365 layout: 0 10 20, the '
                        'paper\'s text)')
    parser.add_argument('--split', choices=['geographic', 'date', 'none'],
                        help="Lyft: 'geographic' (default, the re-split); Ithaca365: 'date' "
                        "(default); 'none': one info file (*_infos_all.pkl) with every frame")
    parser.add_argument('--min-traversals', type=int, default=2,
                        help='samples with fewer are dropped (0: keep all, traversals masked)')
    parser.add_argument('--max-candidates', type=int)
    parser.add_argument('--workers', type=int, default=1)
    parser.add_argument('--step', type=float, default=0.01, help='store quantisation (m)')
    parser.add_argument('--on-truncated', choices=['pad', 'trim', 'error'], default='pad',
                        help='what to do with a .bin whose size is not a multiple of a point')
    parser.add_argument('--cut-y', type=float, default=1000.0, help='Lyft: region cut (m)')
    parser.add_argument('--keep-1920', action='store_true',
                        help='Lyft: keep the scenes of the 1920-wide-camera cars')
    parser.add_argument('--test-dates', nargs='+', help='Ithaca365: test scene dates')
    parser.add_argument('--train-dates', nargs='+', help='Ithaca365: train scene dates')
    parser.add_argument('--ignored-history-dates', nargs='*', default=None,
                        help='Ithaca365 dates never used as history (default: the devkit\'s '
                        'five low-reflectance dates; give none to use every date)')
    parser.add_argument('--history', choices=['any', 'past'], default='any',
                        help="'any' (the paper's protocol): a traversal may be a drive "
                        "recorded after the sample; 'past': only frames recorded before it")
    parser.add_argument('--overwrite', action='store_true',
                        help='replace a non-empty --out (once the new output is complete; '
                        'never prepared data of the other kind, SynthTown / real)')
    parser.add_argument('--no-progress', action='store_true')
    a = parser.parse_args(argv)
    common = dict(min_traversals=a.min_traversals, workers=a.workers, step=a.step,
                  on_truncated=a.on_truncated, progress=not a.no_progress,
                  overwrite=a.overwrite, history=a.history)
    if a.offsets:
        common['offsets'] = tuple(a.offsets)
    if a.split is not None:
        if a.split == {'lyft': 'date', 'ithaca365': 'geographic'}[a.dataset]:
            parser.error(f'--split {a.split} is not a split of {a.dataset}')
        common['split'] = a.split
    if a.max_candidates:
        common['max_candidates'] = a.max_candidates
    try:
        if a.dataset == 'lyft':
            summary = create_lyft(a.root, a.out, cut_y=a.cut_y, exclude_1920=not a.keep_1920,
                                  **common)
        else:
            summary = create_ithaca365(a.root, a.out, test_dates=a.test_dates,
                                       train_dates=a.train_dates,
                                       ignored_history_dates=a.ignored_history_dates,
                                       **common)
    except (OSError, ValueError) as e:   # missing input, a bad --out, bad settings
        print(f'create_data: error: {e}', file=sys.stderr)
        return 2
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())

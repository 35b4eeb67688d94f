"""Generate a SynthTown dataset in the Lyft or Ithaca365 layout.

    python tools/make_synthetic.py --preset tiny --format lyft --seed 0 --out data/synthtown-lyft
        [--drives N]
"""
import argparse
import json
import sys

from asyncdepth_plugin.synthetic import PRESETS, generate_dataset, get_preset


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--preset', choices=sorted(PRESETS), default='tiny')
    parser.add_argument('--format', choices=['lyft', 'ithaca365'], default='lyft')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--drives', type=int,
                        help="drives of every route (the preset's `traversals`; the "
                             'Ithaca365 layout holds out the latest quarter of them)')
    parser.add_argument('--out', required=True, help='output folder (must be new or empty)')
    parser.add_argument('--overwrite', action='store_true', help='replace a non-empty --out')
    parser.add_argument('--workers', type=int, default=1, help='parallel processes')
    parser.add_argument('--region-cut-y', type=float, default=1000.0,
                        help='global y of the line between the two Lyft regions')
    parser.add_argument('--preview', action='store_true', help='also write PNGs in OUT/preview')
    parser.add_argument('--no-progress', action='store_true')
    args = parser.parse_args(argv)
    if args.seed < 0:
        parser.error(f'--seed must be >= 0, got {args.seed}')
    if args.drives is not None and args.drives < 2:
        parser.error(f'--drives must be >= 2 (a place needs a past drive), got {args.drives}')
    try:
        overrides = {} if args.drives is None else dict(traversals=args.drives)
        summary = generate_dataset(args.out, preset=get_preset(args.preset, **overrides),
                                   fmt=args.format, seed=args.seed, overwrite=args.overwrite,
                                   workers=args.workers, region_cut_y=args.region_cut_y,
                                   progress=not args.no_progress, preview=args.preview)
    except (FileExistsError, PermissionError, ValueError, KeyError) as e:
        print(f'make_synthetic: error: {e}', file=sys.stderr)
        return 2
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())

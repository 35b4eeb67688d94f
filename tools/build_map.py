"""Build (or extend) a traversal map from a raw Lyft-layout tree.

    python tools/build_map.py --root data/synthtown-lyft --out data/map-test \
        [--infos data/lyft-resplit/lyft_infos_test.pkl]

With --infos, only the drives of that split (its ``metainfo['scenes']``) are mapped.
Drives already in the map are skipped; new ones are appended.
"""
import argparse
import json
import sys

import mmengine

from asyncdepth_plugin.datasets.traversals import build_lyft_map


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--root', required=True)
    p.add_argument('--out', required=True)
    p.add_argument('--infos', help='info file whose split\'s drives are mapped')
    a = p.parse_args(argv)
    try:
        scenes = None
        if a.infos:
            meta = mmengine.load(a.infos)['metainfo']
            if 'scenes' not in meta:
                raise ValueError(f'{a.infos} lists no scenes: make it again with '
                                 'tools/create_data.py')
            scenes = meta['scenes']
        print(json.dumps(build_lyft_map(a.root, a.out, scenes=scenes)))
    except (OSError, ValueError) as e:
        print(f'build_map: error: {e}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

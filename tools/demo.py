"""The README's main job on the embedded default: FCOS3D + AsyncDepth on SynthTown.

1. Generates SynthTown (preset tiny, Lyft layout, seed 0) with preview pictures, in
   ``WORK/data/synthtown-lyft``;
2. prepares it (``tools/create_data.py lyft``): info files, past-traversal index and
   traversal store in ``WORK/data/lyft-resplit``;
3. trains ``configs/asyncdepth/fcos3d-asyncdepth_r18_..._synthtown-lyft-mono3d.py`` for 40
   iterations with the real Runner and evaluates it with the paper's metric (tables, JSON
   and precision-recall curves under ``WORK/<timestamp>/asyncdepth_eval``).

    python tools/demo.py [--work-dir WORK] [extra tools/train.py flags]
"""
import json
import os.path as osp
import sys

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.apis import train_main
from asyncdepth_plugin.datasets.converters import create_lyft
from asyncdepth_plugin.synthetic import generate_dataset

CONFIG = osp.join(osp.dirname(osp.abspath(__file__)), '..', 'configs', 'asyncdepth',
                  'fcos3d-asyncdepth_r18_fpn_head-gn_1xb2-40it_synthtown-lyft-mono3d.py')

if __name__ == '__main__':
    argv = sys.argv[1:]
    if '--work-dir' not in argv:
        argv += ['--work-dir', 'work_dirs/demo']
    work_dir = argv[argv.index('--work-dir') + 1]
    data = osp.join(work_dir, 'data')
    world = osp.join(data, 'synthtown-lyft')
    summary = generate_dataset(world, preset='tiny', fmt='lyft', seed=0, overwrite=True,
                               preview=True)
    print('SynthTown:', json.dumps(summary))
    print(f'SynthTown previews: {osp.join(world, "preview")}/*.png')
    prep = create_lyft(world, osp.join(data, 'lyft-resplit'))
    print('create_data:', json.dumps(dict(splits=prep['splits'], storage=prep['storage'])))
    test_infos = osp.join(data, 'lyft-resplit', 'lyft_infos_test.pkl')
    train_main([osp.normpath(CONFIG)] + argv + [
        '--cfg-options', f'train_dataloader.dataset.data_root={data}/',
        f'val_dataloader.dataset.data_root={data}/', f'test_dataloader.dataset.data_root={data}/',
        f'val_evaluator.ann_file={test_infos}', f'test_evaluator.ann_file={test_infos}'])

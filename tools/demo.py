"""The README's main job on the embedded default.

1. Generates SynthTown (preset tiny, Lyft layout, seed 0) with preview pictures, in
   ``work_dirs/demo/synthtown-lyft`` (about 20 s).
2. Trains the stock mmdet3d FCOS3D for 20 iterations on generated single-camera scenes
   (``RandomMono3DDataset``) with the real Runner and evaluates it with the paper's metric,
   writing logs, checkpoints and the metric report under ``work_dirs/demo``.

Step 2 becomes FCOS3D + AsyncDepth on SynthTown once the dataset classes and the
AsyncDepth components land.

    python tools/demo.py [--work-dir DIR] [extra tools/train.py flags]
"""
import json
import os.path as osp
import sys

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.apis import train_main
from asyncdepth_plugin.synthetic import generate_dataset

CONFIG = osp.join(osp.dirname(osp.abspath(__file__)), '..', 'configs', 'smoke',
                  'fcos3d_r101-caffe-dcn_fpn_head-gn_1xb2-20it_random-mono3d.py')

if __name__ == '__main__':
    argv = sys.argv[1:]
    if '--work-dir' not in argv:
        argv += ['--work-dir', 'work_dirs/demo']
    work_dir = argv[argv.index('--work-dir') + 1]
    world = osp.join(work_dir, 'synthtown-lyft')
    summary = generate_dataset(world, preset='tiny', fmt='lyft', seed=0, overwrite=True,
                               preview=True)
    print('SynthTown:', json.dumps(summary))
    print(f'SynthTown previews: {osp.join(world, "preview")}/*.png')
    train_main([osp.normpath(CONFIG)] + argv)

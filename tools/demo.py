"""The README's main job on the embedded default.

Until the synthetic world lands, this trains the stock mmdet3d FCOS3D for 20 iterations on
generated single-camera scenes (``RandomMono3DDataset``) with the real Runner, and writes
logs and checkpoints under ``work_dirs/demo``.

    python tools/demo.py [--work-dir DIR] [extra tools/train.py flags]
"""
import os.path as osp
import sys

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.apis import train_main

CONFIG = osp.join(osp.dirname(osp.abspath(__file__)), '..', 'configs', 'smoke',
                  'fcos3d_r101-caffe-dcn_fpn_head-gn_1xb2-20it_random-mono3d.py')

if __name__ == '__main__':
    argv = sys.argv[1:]
    if '--work-dir' not in argv:
        argv += ['--work-dir', 'work_dirs/demo']
    train_main([osp.normpath(CONFIG)] + argv)

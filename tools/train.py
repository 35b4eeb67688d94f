"""Train a detector with an mmengine Runner; same flags as mmdet3d's tools/train.py.

    python tools/train.py CONFIG [--work-dir DIR] [--resume [CKPT]] [--cfg-options k=v ...]
"""
import asyncdepth_plugin  # noqa: F401  (registers components, applies compat shims)
from asyncdepth_plugin.engine import train_main

if __name__ == '__main__':
    train_main()

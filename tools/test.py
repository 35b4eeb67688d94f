"""Test a checkpoint with an mmengine Runner; same flags as mmdet3d's tools/test.py.

    python tools/test.py CONFIG CHECKPOINT [--work-dir DIR] [--cfg-options k=v ...]
"""
import asyncdepth_plugin  # noqa: F401  (registers components, applies compat shims)
from asyncdepth_plugin.engine import test_main

if __name__ == '__main__':
    test_main()

"""Puts the repository root on ``sys.path``, so that the tools find ``projects/`` (the
study built on the library; like mmdet3d's projects, it is not installed)."""
import os.path as osp
import sys

REPO = osp.dirname(osp.dirname(osp.abspath(__file__)))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

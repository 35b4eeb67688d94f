"""Boxes of one frame as plain arrays: the input of the evaluation functions.

Shapes: N boxes. Frame: any frame with z up in which the ego position is ``ego_xy`` (the
metric uses the ego frame, so ``ego_xy = 0``). Sizes are ``(l, w, h)``; yaw is about z.
"""
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ['FrameBoxes']


@dataclass
class FrameBoxes:
    """Ground truth or predictions of one frame.

    Args:
        token (str): Frame identifier, shared by its ground truth and predictions.
        centers (np.ndarray): (N, 3) box centres in metres.
        sizes (np.ndarray): (N, 3) ``(l, w, h)`` in metres, all > 0.
        yaws (np.ndarray): (N,) heading about z in radians.
        labels (np.ndarray): (N,) class indices.
        scores (np.ndarray, optional): (N,) confidences; predictions only.
        num_pts (np.ndarray, optional): (N,) LiDAR points inside each box; ground truth
            only. Boxes with 0 points are not evaluated.
        ego_xy (np.ndarray): (2,) ego position in the same frame. Defaults to the origin.
    """
    token: str
    centers: np.ndarray
    sizes: np.ndarray
    yaws: np.ndarray
    labels: np.ndarray
    scores: Optional[np.ndarray] = None
    num_pts: Optional[np.ndarray] = None
    ego_xy: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self):
        self.centers = np.asarray(self.centers, dtype=np.float64).reshape(-1, 3)
        n = len(self.centers)
        self.sizes = np.asarray(self.sizes, dtype=np.float64).reshape(-1, 3)
        self.yaws = np.asarray(self.yaws, dtype=np.float64).reshape(-1)
        self.labels = np.asarray(self.labels, dtype=np.int64).reshape(-1)
        self.ego_xy = np.asarray(self.ego_xy, dtype=np.float64).reshape(2)
        arrays = dict(sizes=self.sizes, yaws=self.yaws, labels=self.labels)
        if self.scores is not None:
            self.scores = np.asarray(self.scores, dtype=np.float64).reshape(-1)
            arrays['scores'] = self.scores
        if self.num_pts is not None:
            self.num_pts = np.asarray(self.num_pts, dtype=np.int64).reshape(-1)
            arrays['num_pts'] = self.num_pts
        for name, arr in arrays.items():
            if len(arr) != n:
                raise ValueError(f'frame {self.token!r}: {name} has {len(arr)} entries, '
                                 f'centers has {n}')
        for name in ('centers', 'sizes', 'yaws', 'scores'):
            arr = getattr(self, name)
            if arr is not None and not np.isfinite(arr).all():
                raise ValueError(f'frame {self.token!r}: {name} has non-finite values')
        if (self.sizes <= 0).any():
            raise ValueError(f'frame {self.token!r}: box sizes must be > 0')

    def __len__(self):
        return len(self.centers)

    def ego_dist(self) -> np.ndarray:
        """(N,) xy distance of each centre from the ego."""
        return np.linalg.norm(self.centers[:, :2] - self.ego_xy, axis=1)

    def select(self, mask: np.ndarray) -> 'FrameBoxes':
        """A new FrameBoxes with the boxes where ``mask`` (N,) is True."""
        mask = np.asarray(mask, dtype=bool)
        return FrameBoxes(
            token=self.token, centers=self.centers[mask], sizes=self.sizes[mask],
            yaws=self.yaws[mask], labels=self.labels[mask],
            scores=None if self.scores is None else self.scores[mask],
            num_pts=None if self.num_pts is None else self.num_pts[mask], ego_xy=self.ego_xy)

"""Helpers shared by the Lyft and Ithaca365 table writers."""
import hashlib
import io

import numpy as np
from PIL import Image
from pyquaternion import Quaternion

__all__ = ['make_token', 'quat_wxyz', 'yaw_quat_wxyz', 'encode_jpeg', 'chain', 'visibility_of']


def make_token(seed, *parts):
    """Deterministic 32-hex-digit token of (seed, parts)."""
    return hashlib.sha1('|'.join(map(str, (seed, ) + parts)).encode()).hexdigest()[:32]


def quat_wxyz(rot):
    """(w, x, y, z) list of a 3x3 rotation."""
    q = Quaternion(matrix=np.asarray(rot, dtype=np.float64), atol=1e-6)
    return [float(v) for v in q.elements]


def yaw_quat_wxyz(yaw):
    return [float(v) for v in Quaternion(axis=[0.0, 0.0, 1.0], angle=float(yaw)).elements]


def encode_jpeg(img, quality=90):
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format='JPEG', quality=quality)
    return buf.getvalue()


def chain(rows):
    """Fill ``prev``/``next`` of consecutive rows (in place) and return them."""
    for i, row in enumerate(rows):
        row['prev'] = rows[i - 1]['token'] if i > 0 else ''
        row['next'] = rows[i + 1]['token'] if i + 1 < len(rows) else ''
    return rows


def visibility_of(num_pts):
    """nuScenes-style visibility token '1'..'4' from the number of LiDAR points."""
    return '4' if num_pts >= 20 else '3' if num_pts >= 8 else '2' if num_pts >= 2 else '1'

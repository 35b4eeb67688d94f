"""Helpers shared by the Lyft and Ithaca365 table writers."""
import hashlib
import io
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
from PIL import Image
from pyquaternion import Quaternion

if TYPE_CHECKING:
    from .sensors import Rig
    from .simulate import FrameData

__all__ = ['make_token', 'quat_wxyz', 'encode_jpeg', 'chain', 'visibility_of',
           'calibration_rows', 'sensor_rows']


def make_token(seed: int, *parts) -> str:
    """Deterministic 32-hex-digit token of (seed, parts)."""
    return hashlib.sha1('|'.join(map(str, (seed, ) + parts)).encode()).hexdigest()[:32]


def quat_wxyz(rot: np.ndarray) -> List[float]:
    """(w, x, y, z) list of a 3x3 rotation."""
    q = Quaternion(matrix=np.asarray(rot, dtype=np.float64), atol=1e-6)
    return [float(v) for v in q.elements]


def encode_jpeg(img: np.ndarray, quality: int = 90) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format='JPEG', quality=quality)
    return buf.getvalue()


def chain(rows: List[dict]) -> List[dict]:
    """Fill ``prev``/``next`` of consecutive rows (in place) and return them."""
    for i, row in enumerate(rows):
        row['prev'] = rows[i - 1]['token'] if i > 0 else ''
        row['next'] = rows[i + 1]['token'] if i + 1 < len(rows) else ''
    return rows


def visibility_of(num_pts: int) -> str:
    """nuScenes-style visibility token '1'..'4' from the number of LiDAR points."""
    return '4' if num_pts >= 20 else '3' if num_pts >= 8 else '2' if num_pts >= 2 else '1'


def calibration_rows(rig: 'Rig', tok: Callable[..., str], drive: int
                     ) -> Tuple[List[dict], Dict[str, str]]:
    """calibrated_sensor rows of one drive's rig, and channel -> calibration token."""
    rows, calib = [], {}
    for spec in [rig.lidar] + rig.cameras:
        m = spec.lidar2ego if spec is rig.lidar else spec.cam2ego
        calib[spec.name] = tok('calib', drive, spec.name)
        rows.append(dict(token=calib[spec.name], sensor_token=tok('sensor', spec.name),
                         translation=[float(v) for v in m[:3, 3]], rotation=quat_wxyz(m[:3, :3]),
                         camera_intrinsic=[] if spec is rig.lidar else spec.K.tolist()))
    return rows, calib


def sensor_rows(fr: 'FrameData', rig: 'Rig', tok: Callable[..., str], drive: int,
                ts: Union[float, int], sample_tok: str, calib: Dict[str, str],
                filename: Callable[[Any], str], image_format: str,
                write_file: Callable[[str, bytes], int], ego_pose_rows: list,
                per_sensor: Dict[str, list], extra: Optional[dict] = None) -> int:
    """Write one keyframe's sensor files; append its ego_pose and sample_data rows.

    Args:
        fr (FrameData): The keyframe.
        rig (Rig): Sensors.
        tok (Callable): Token maker.
        drive (int): Drive index.
        ts (float | int): Timestamp in microseconds.
        sample_tok (str): The sample's token.
        calib (dict[str, str]): Channel -> calibrated_sensor token.
        filename (Callable[[spec], str]): File name of a channel's data, relative to the
            tables' data root.
        image_format (str): 'jpeg' or 'jpg' (the fileformat field).
        write_file (Callable[[str, bytes], int]): Writes a file, returns its size.
        ego_pose_rows (list): Receives one ego_pose row per channel.
        per_sensor (dict[str, list]): Receives one sample_data row per channel.
        extra (dict, optional): Fields added to every sample_data row.

    Returns:
        int: Bytes written.
    """
    pose = dict(translation=[float(v) for v in fr.ego2global[:3, 3]],
                rotation=quat_wxyz(fr.ego2global[:3, :3]), timestamp=ts)
    nbytes = 0
    for spec in [rig.lidar] + rig.cameras:
        pose_tok = tok('pose', drive, fr.k, spec.name)
        ego_pose_rows.append(dict(token=pose_tok, **pose))
        fname = filename(spec)
        if spec is rig.lidar:
            nbytes += write_file(fname, fr.points.tobytes())
            fields = dict(fileformat='bin', width=0, height=0)
        else:
            nbytes += write_file(fname, encode_jpeg(fr.images[spec.name]))
            fields = dict(fileformat=image_format, width=spec.hw[1], height=spec.hw[0])
        per_sensor[spec.name].append(dict(
            token=tok('sd', drive, fr.k, spec.name), sample_token=sample_tok,
            ego_pose_token=pose_tok, calibrated_sensor_token=calib[spec.name], filename=fname,
            timestamp=ts, is_key_frame=True, **fields, **(extra or {})))
    return nbytes

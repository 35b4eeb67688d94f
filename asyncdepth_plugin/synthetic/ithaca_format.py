"""Writing drives in the Ithaca365 layout (``ROOT/v1.1/*.json`` + data files).

The 13 nuScenes tables plus ``locations.json``, ``object_ann.json`` ([]) and
``weather.json`` ([]). A scene is one drive of the whole route, named by its date. Every
frame is a keyframe and its sample token is the LIDAR_TOP sample_data token. Keyframes are
taken at fixed places along the route (every ``preset.place_spacing`` metres), so every
sample_data carries the ``location_token`` of its place, shared by all drives, one frame
per drive per place; and ``bestpos`` (``field.pos_type.type`` >= 56: accurate; a few
frames are not). LiDAR: 4-column float32. One annotation per instance (no tracks);
``attribute_tokens`` is a single token string, as in the released data.
"""
import datetime
from typing import TYPE_CHECKING, Callable, Iterable

import numpy as np

from ..structures import box_to_annotation
from .tables_common import (
    calibration_rows,
    chain,
    make_token,
    quat_wxyz,
    sensor_rows,
    visibility_of,
)

if TYPE_CHECKING:
    from .simulate import FrameData
    from .world import SynthTown, Traversal

__all__ = ['ITHACA_VERSION', 'ithaca_scene_rows', 'ithaca_global_tables', 'ITHACA_CLASSES']

ITHACA_VERSION = 'v1.1'
ITHACA_CLASSES = {'car': 'car', 'truck': 'truck', 'bus': 'bus', 'pedestrian': 'pedestrian',
                  'bicycle': 'bicyclist'}
ITHACA_CATEGORIES = ('car', 'truck', 'bus', 'pedestrian', 'motorcyclist', 'bicyclist')
ITHACA_ATTRIBUTES = {'object_action_parked': 'vehicle.parked',
                     'object_action_driving_straight_forward': 'vehicle.moving',
                     'object_action_standing': 'pedestrian.standing',
                     'object_action_walking': 'pedestrian.moving'}
ACCURATE, INACCURATE = 56, 16   # NovAtel INS_RTKFIXED / SINGLE


def _date(epoch):
    # the real scene names: MM-DD-YYYY (the devkit's utils/splits.py)
    return datetime.datetime.fromtimestamp(epoch, datetime.timezone.utc).strftime('%m-%d-%Y')


def ithaca_scene_rows(world: 'SynthTown', trav: 'Traversal', frames: Iterable['FrameData'],
                      arclengths: np.ndarray, write_file: Callable[[str, bytes], int]
                      ) -> dict:
    """Table rows of one drive (one scene), writing its sensor files.

    Args:
        world (SynthTown): The world (``ithaca365`` layout).
        trav (Traversal): The drive.
        frames (Iterable[FrameData]): Its keyframes, in order.
        arclengths (np.ndarray): (K,) ego arclength of each keyframe: multiples of the
            preset's place spacing.
        write_file (Callable[[str, bytes], int]): Writes data relative to ROOT.

    Returns:
        dict[str, list[dict]]: rows per table name, and ``_bytes`` (int).
    """
    seed, rig = world.seed, world.rig
    tok = lambda *p: make_token(seed, 'ithaca', *p)  # noqa: E731
    date = _date(trav.start_time)
    scene_tok, log_tok = tok('scene', trav.index), tok('log', trav.index)
    rng = np.random.default_rng([trav.seed, 99])
    rows = dict(calibrated_sensor=[], ego_pose=[], sample=[], sample_data=[],
                sample_annotation=[], instance=[], scene=[], log=[])
    rows['calibrated_sensor'], calib = calibration_rows(rig, tok, trav.index)
    places = np.round(np.asarray(arclengths) / world.preset.place_spacing).astype(int)
    if len(np.unique(places)) != len(places):
        raise RuntimeError(f'drive {trav.index}: two frames share a place')
    per_sensor = {spec.name: [] for spec in [rig.lidar] + rig.cameras}
    nbytes = 0
    for fr, place in zip(frames, places):
        ts = int(round((trav.start_time + fr.t) * 1e6))
        lidar_sd = tok('sd', trav.index, fr.k, rig.lidar.name)
        accurate = rng.random() >= 0.05
        # flat keys, as the devkit reads the NovAtel record
        bestpos = {'field.pos_type.type': ACCURATE if accurate else INACCURATE,
                   'field.hgt_stdev': float(rng.uniform(0.01, 0.04) if accurate
                                            else rng.uniform(0.5, 2.0))}
        rows['sample'].append(dict(token=lidar_sd, timestamp=ts, scene_token=scene_tok))

        def filename(spec, k=fr.k):
            ext = 'bin' if spec is rig.lidar else 'jpg'
            return f'data/{spec.name}/{date}/{k:05d}.{ext}'
        nbytes += sensor_rows(fr, rig, tok, trav.index, ts, lidar_sd, calib, filename, 'jpg',
                              write_file, rows['ego_pose'], per_sensor,
                              extra=dict(location_token=tok('location', place),
                                         bestpos=bestpos))
        for b in fr.boxes:
            ann_tok = tok('ann', trav.index, fr.k, b['uid'])
            inst_tok = tok('instance', trav.index, fr.k, b['uid'])
            centre, size_wlh = box_to_annotation(b['bottom'], b['size'], b['rotation'])
            attr = ITHACA_ATTRIBUTES.get(b['attribute'], '')
            if b['cls'] == 'bicycle':
                attr = 'cycle.with_rider'
            rows['sample_annotation'].append(dict(
                token=ann_tok, sample_token=lidar_sd, instance_token=inst_tok,
                attribute_tokens=tok('attribute', attr) if attr else '',
                visibility_token=visibility_of(b['num_pts']),
                translation=centre, size=size_wlh,
                rotation=quat_wxyz(b['rotation']), num_lidar_pts=int(b['num_pts']),
                num_radar_pts=0, prev='', next=''))
            rows['instance'].append(dict(
                token=inst_tok, category_token=tok('category', ITHACA_CLASSES[b['cls']]),
                nbr_annotations=1, first_annotation_token=ann_tok,
                last_annotation_token=ann_tok))
    chain(rows['sample'])
    for sd in per_sensor.values():
        rows['sample_data'] += chain(sd)
    rows['scene'].append(dict(
        token=scene_tok, name=date, description=f'SynthTown commute on {date}',
        log_token=log_tok, nbr_samples=len(rows['sample']),
        first_sample_token=rows['sample'][0]['token'],
        last_sample_token=rows['sample'][-1]['token']))
    rows['log'].append(dict(token=log_tok, logfile=date, vehicle='synthtown-ithaca',
                            date_captured=date, location='synthtown-ithaca'))
    rows['_bytes'] = nbytes
    return rows


def ithaca_global_tables(world: 'SynthTown', num_places: int) -> dict:
    """category, attribute, visibility, sensor, map, locations, object_ann, weather."""
    seed, rig = world.seed, world.rig
    tok = lambda *p: make_token(seed, 'ithaca', *p)  # noqa: E731
    attrs = sorted(set(ITHACA_ATTRIBUTES.values()) | {'cycle.with_rider'})
    return dict(
        category=[dict(token=tok('category', c), name=c, description=c)
                  for c in ITHACA_CATEGORIES],
        attribute=[dict(token=tok('attribute', a), name=a, description=a) for a in attrs],
        visibility=[dict(token=str(i), level=lvl, description=f'visibility {lvl}')
                    for i, lvl in enumerate(['v0-40', 'v40-60', 'v60-80', 'v80-100'], 1)],
        sensor=[dict(token=tok('sensor', s.name), channel=s.name,
                     modality='lidar' if s is rig.lidar else 'camera')
                for s in [rig.lidar] + rig.cameras],
        map=[],
        locations=[dict(token=tok('location', p),
                        description=f'{p * world.preset.place_spacing:g} m along the route')
                   for p in range(num_places)],
        object_ann=[], weather=[])

"""Writing drives in the Lyft Level 5 layout (``ROOT/v1.01-train/...``).

What ``lyft_dataset_sdk.LyftDataset`` and nuscenes-devkit's ``NuScenes`` need: the 13 JSON
tables with consistent token chains, 5-column float32 ``lidar/*.bin``, ``images/*.jpeg`` at
a width other than 1920, a map PNG whose ``log_tokens`` cover every log. Annotations are
global-frame box centres, size (w, l, h) and rotation (w, x, y, z).
"""
import os.path as osp
from typing import TYPE_CHECKING, Callable, Iterable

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

__all__ = ['LYFT_VERSION', 'lyft_scene_rows', 'lyft_global_tables', 'LYFT_CATEGORIES']

LYFT_VERSION = 'v1.01-train'
LYFT_CATEGORIES = ('car', 'pedestrian', 'animal', 'other_vehicle', 'bus', 'motorcycle',
                   'truck', 'emergency_vehicle', 'bicycle')
LYFT_ATTRIBUTES = ('object_action_parked', 'object_action_driving_straight_forward',
                   'object_action_standing', 'object_action_walking', 'is_stationary')


def lyft_scene_rows(world: 'SynthTown', trav: 'Traversal', frames: Iterable['FrameData'],
                    write_file: Callable[[str, bytes], int]) -> dict:
    """Table rows of one drive (one scene), writing its sensor files.

    Args:
        world (SynthTown): The world.
        trav (Traversal): The drive.
        frames (Iterable[FrameData]): Its keyframes, in order.
        write_file (Callable[[str, bytes], int]): Writes data at a path relative to
            ``ROOT/v1.01-train``; returns the number of bytes.

    Returns:
        dict[str, list[dict]]: rows per table name, and ``_bytes`` (int).
    """
    seed, route = world.seed, world.routes[trav.route]
    tok = lambda *p: make_token(seed, 'lyft', *p)  # noqa: E731
    name = f'{route.name}-drive{trav.k:02d}'
    scene_tok, log_tok = tok('scene', trav.index), tok('log', trav.index)
    vehicle = f'host-a{100 + trav.index % 20:03d}'
    rig = world.rig
    rows = dict(calibrated_sensor=[], ego_pose=[], sample=[], sample_data=[],
                sample_annotation=[], instance=[], scene=[], log=[])
    rows['calibrated_sensor'], calib = calibration_rows(rig, tok, trav.index)
    cam_index = {c.name: i for i, c in enumerate(rig.cameras)}
    per_sensor = {spec.name: [] for spec in [rig.lidar] + rig.cameras}
    tracks, nbytes = {}, 0
    for fr in frames:
        ts = float(round((trav.start_time + fr.t) * 1e6))
        sample_tok = tok('sample', trav.index, fr.k)
        rows['sample'].append(dict(token=sample_tok, timestamp=ts, scene_token=scene_tok))

        def filename(spec, ts=ts):
            if spec is rig.lidar:
                return f'lidar/{vehicle}_lidar1_{int(ts)}.bin'
            return f'images/{vehicle}_cam{cam_index[spec.name]}_{int(ts)}.jpeg'
        nbytes += sensor_rows(fr, rig, tok, trav.index, ts, sample_tok, calib, filename,
                              'jpeg', write_file, rows['ego_pose'], per_sensor)
        for b in fr.boxes:
            ann_tok = tok('ann', trav.index, fr.k, b['uid'])
            centre, size_wlh = box_to_annotation(b['bottom'], b['size'], b['rotation'])
            ann = dict(token=ann_tok, sample_token=sample_tok,
                       instance_token=tok('instance', trav.index, b['uid']),
                       attribute_tokens=[tok('attribute', b['attribute'])] if b['attribute']
                       else [], visibility_token=visibility_of(b['num_pts']),
                       translation=centre, size=size_wlh,
                       rotation=quat_wxyz(b['rotation']),
                       num_lidar_pts=-1,   # as the real Lyft tables: unknown
                       num_radar_pts=0, category_name=b['cls'])
            tracks.setdefault(b['uid'], []).append(ann)
    chain(rows['sample'])
    for sd in per_sensor.values():
        rows['sample_data'] += chain(sd)
    for uid, anns in tracks.items():
        chain(anns)
        rows['instance'].append(dict(
            token=anns[0]['instance_token'],
            category_token=tok('category', anns[0]['category_name']),
            nbr_annotations=len(anns), first_annotation_token=anns[0]['token'],
            last_annotation_token=anns[-1]['token']))
        for a in anns:
            a.pop('category_name')
        rows['sample_annotation'] += anns
    rows['scene'].append(dict(
        token=scene_tok, name=name, description=f'SynthTown {route.region} {route.name}',
        log_token=log_tok, nbr_samples=len(rows['sample']),
        first_sample_token=rows['sample'][0]['token'],
        last_sample_token=rows['sample'][-1]['token']))
    rows['log'].append(dict(token=log_tok, logfile=f'{vehicle}-{name}', vehicle=vehicle,
                            date_captured=_date(trav.start_time),
                            location=f'synthtown-{route.region}'))
    rows['_bytes'] = nbytes
    return rows


def _date(epoch):
    import datetime
    return datetime.datetime.fromtimestamp(epoch, datetime.timezone.utc).strftime('%Y-%m-%d')


def lyft_global_tables(world: 'SynthTown', log_tokens: Iterable[str]) -> dict:
    """category, attribute, visibility, sensor and map tables, and the map PNG name."""
    seed, rig = world.seed, world.rig
    tok = lambda *p: make_token(seed, 'lyft', *p)  # noqa: E731
    return dict(
        category=[dict(token=tok('category', c), name=c, description=c)
                  for c in LYFT_CATEGORIES],
        attribute=[dict(token=tok('attribute', a), name=a, description=a)
                   for a in LYFT_ATTRIBUTES],
        visibility=[dict(token=str(i), level=lvl, description=f'visibility {lvl}')
                    for i, lvl in enumerate(['v0-40', 'v40-60', 'v60-80', 'v80-100'], 1)],
        sensor=[dict(token=tok('sensor', s.name), channel=s.name,
                     modality='lidar' if s is rig.lidar else 'camera')
                for s in [rig.lidar] + rig.cameras],
        map=[dict(token=tok('map'), log_tokens=sorted(log_tokens), category='semantic_prior',
                  filename=osp.join('maps', 'map_raster_synthtown.png'))])

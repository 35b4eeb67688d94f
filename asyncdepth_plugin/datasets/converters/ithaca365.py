"""Ithaca365 with a date-based split: raw tables -> info files, index and store
(``tools/create_data.py ithaca365``; the output is :mod:`.output`'s).

Accurate-localisation frames only; candidates by location token ranked by height stdev
(at most 20), the devkit's five low-reflectance dates never used as history; train
history from train scenes only, test history from any. Frame offsets: the authors' code's
{0, 20, 40} m (their frames [0, 4, 8] of the devkit's 5 m steps) on the real dataset; the
paper's text says {0, 10, 20} m, SynthTown's default (its short routes lose samples at
40 m: 93 -> 81 training samples of the tiny world).
"""
import re
from typing import Optional, Sequence, Tuple

from ..ithaca365_tables import (
    IGNORED_HISTORY_DATES,
    ITHACA_HISTORY_SPLITS,
    ITHACA_OFFSETS,
    ITHACA_POINT_COLUMNS,
    PAPER_ITHACA_OFFSETS,
    Ithaca365Tables,
    default_offsets,
)
from ..nuscenes_tables import scene_samples, sensor_poses
from ..traversals.index import TraversalFrame
from .output import begin_output, check_output, write_output

__all__ = ['create_ithaca365', 'default_offsets', 'scene_date_key', 'ITHACA_CLASSES',
           'ITHACA_CAMERAS', 'ITHACA_OFFSETS', 'PAPER_ITHACA_OFFSETS']

ITHACA_CLASSES = ('car', 'pedestrian')
ITHACA_CAMERAS = ('cam0', 'cam2')
def scene_date_key(name: str) -> Tuple[int, str, str, str, str]:
    """Sort key of an Ithaca365 scene name in time order: the real names are dates
    ``MM-DD-YYYY`` with an optional suffix (``12-19-2021b``, the devkit's splits);
    ``YYYY-MM-DD`` is accepted too. Other names sort after the dates, as text."""
    m = re.fullmatch(r'(\d{2})-(\d{2})-(\d{4})(.*)', name)
    if m:
        return (0, m[3], m[1], m[2], m[4])
    m = re.fullmatch(r'(\d{4})-(\d{2})-(\d{2})(.*)', name)
    if m:
        return (0, m[1], m[2], m[3], m[4])
    return (1, name, '', '', '')


def create_ithaca365(root: str, out_dir: str, test_dates: Optional[Sequence[str]] = None,
                     train_dates: Optional[Sequence[str]] = None,
                     offsets: Optional[Sequence[float]] = None, min_traversals: int = 2,
                     max_candidates: Optional[int] = 20, max_dist: float = 3.0,
                     offset_tolerance: float = 3.0,
                     ignored_history_dates: Optional[Sequence[str]] = None, workers: int = 1,
                     step: float = 0.01, on_truncated: str = 'pad', progress: bool = True,
                     overwrite: bool = False, split: str = 'date',
                     history: str = 'any') -> dict:
    """Ithaca365 (``root/v1.1``) with a date-based split.

    Args:
        test_dates (Sequence[str], optional): Scene names (dates) of the test split;
            default: the latest quarter of the dates, in time order (:func:`scene_date_key`).
        train_dates (Sequence[str], optional): Train dates; default: all the others.
        offsets (Sequence[float], optional): Frame offsets along the road (m); default
            :func:`default_offsets` of the tree's source: {0, 20, 40} (the authors' code)
            on the real dataset, {0, 10, 20} (the paper's text) on SynthTown.
        ignored_history_dates (Sequence[str], optional): Scenes (dates) never used as
            history; default the devkit's five low-reflectance dates
            (:data:`~..ithaca365_tables.IGNORED_HISTORY_DATES`); ``()``: none.
        overwrite (bool): Replace a non-empty ``out_dir``; see
            :func:`~.lyft.create_lyft`.
        split (str): 'date' (``ithaca365_infos_{train,test}.pkl``) or 'none': every scene
            in one ``ithaca365_infos_all.pkl``, history from any scene (no dates given).
        history (str): 'any' (default) or 'past'; see :func:`~.lyft.create_lyft`.

    Returns:
        dict: The summary (also written to ``out_dir/summary.json``).
    """
    if split not in ('date', 'none'):
        raise ValueError(f"Ithaca365 split must be 'date' or 'none', got {split!r}")
    if split == 'none' and (test_dates or train_dates):
        raise ValueError('Ithaca365: --test-dates / --train-dates need the date split, not '
                         '--split none')
    _, source = check_output(root, out_dir, overwrite)   # before the tables are read
    offsets = tuple(default_offsets(source) if offsets is None else offsets)
    ignored_history_dates = tuple(IGNORED_HISTORY_DATES if ignored_history_dates is None
                                  else ignored_history_dates)
    db = Ithaca365Tables(root)
    out_dir, work = begin_output('ithaca365', root, db.table_dir, out_dir, overwrite, dict(
        split=split, test_dates=test_dates, train_dates=train_dates, offsets=offsets,
        min_traversals=min_traversals, max_candidates=max_candidates, max_dist=max_dist,
        offset_tolerance=offset_tolerance, ignored_history_dates=ignored_history_dates,
        step=step, on_truncated=on_truncated, history=history))
    dates = sorted((s['name'] for s in db.scene), key=scene_date_key)
    if split == 'none':
        split_of, test_dates, train_dates = {d: 'all' for d in dates}, [], []
    else:
        if test_dates is None:
            test_dates = dates[len(dates) - max(1, len(dates) // 4):]
        train_dates = [d for d in dates if d not in set(test_dates)] if train_dates is None \
            else list(train_dates)
        for what, chosen in (('test', test_dates), ('train', train_dates)):
            missing = sorted(set(chosen) - set(dates))
            if missing:
                raise ValueError(f'Ithaca365 {root}: {what} dates {missing} are not scenes')
            if not chosen:
                raise ValueError(f'Ithaca365 {root}: the {what} split is empty')
        split_of = {d: 'train' for d in train_dates}
        split_of.update({d: 'test' for d in test_dates})
    samples_of, frames = {}, []
    for scene in db.scene:
        if scene['name'] not in split_of:
            continue
        part = split_of[scene['name']]
        samples = scene_samples(db, scene)
        samples_of[scene['name']] = samples
        for k, s in enumerate(samples):
            sd = db.lidar_of(s)
            accurate = db.is_accurate(sd)
            _, e2g, _, _ = sensor_poses(db, sd['token'])
            frames.append(TraversalFrame(token=sd['token'], scene=scene['name'], order=k,
                                         xy=e2g[:2, 3].copy(), split=part,
                                         location=sd.get('location_token'),
                                         hgt_stdev=db.hgt_stdev(sd), accurate=accurate,
                                         timestamp=s['timestamp'] / 1e6))
    return write_output(
        db, 'ithaca365', root, out_dir, work, ITHACA_CLASSES, ITHACA_CAMERAS,
        ITHACA_POINT_COLUMNS, frames, samples_of, split_of,
        dict(offsets=tuple(offsets), max_dist=max_dist, offset_tolerance=offset_tolerance,
             max_candidates=max_candidates, min_traversals=min_traversals, rank_by='hgt_stdev',
             location_based=True, history=history, history_splits=ITHACA_HISTORY_SPLITS,
             excluded_history_scenes=tuple(ignored_history_dates)),
        {}, dict(test_dates=list(test_dates), train_dates=train_dates, split_rule=split),
        ('all', ) if split == 'none' else ('test', 'train'), workers=workers, step=step,
        on_truncated=on_truncated, progress=progress, source=source)

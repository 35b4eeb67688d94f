"""``tools/create_data.py``: raw Lyft / Ithaca365 tables -> info files, index and store.

Output in ``OUT``, complete or absent (built in ``OUT.partial/``, renamed last; a re-run
of the same command resumes there, see :mod:`...utils.output_dir`; a non-empty ``OUT`` is
replaced only with ``overwrite``): ``<dataset>_infos_{train,test}.pkl`` (mmdet3d v2: ``metainfo`` +
``data_list``; every frame has ``past_traversals``: per traversal the LIDAR_TOP
sample_data tokens of its frames at the configured offsets), ``traversal_store/`` (each
referenced past frame once, see :mod:`..traversals.store`) and ``summary.json``.

``summary.json``: the fields that describe the output (the same after a resumed build as
after an uninterrupted one): ``dataset``, ``splits``, ``offsets``, ``scene_drops``,
``index_drops``, ``store.frames``, ``store.total_bytes`` (every file under
``traversal_store/``), ``storage``, ``fallbacks`` (``on_truncated`` and the truncated LiDAR
files the output refers to, read with that fallback). The fields that describe the run
that wrote it: ``store.written``, ``store.skipped`` (verified frames of an interrupted run
kept), ``store.bytes`` and ``store.points_dropped`` (of the frames this run wrote).

Images are not decoded here (only their presence is checked); a training or test sample
whose image does not decode raises an error naming the file
(:meth:`..past_traversal_dataset.PastTraversalDataset.prepare_data`).

Lyft re-split (the authors' ``lyft_data_split.py``, facts in docs/data_preparation.md):
scenes whose CAM_FRONT is 1920 px wide dropped (optional); a scene is train if every
keyframe's ego y >= cut, test if every y < cut, dropped otherwise; history from the same
split; offsets {0, -20, +20} m. Ithaca365: date-based split, accurate-localisation frames
only, candidates by location token ranked by height stdev (at most 20), train history
from train scenes only, test history from any; offsets {0, 10, 20} m (paper).
"""
import glob
import os
import os.path as osp
import re
from collections import Counter
from typing import Optional, Sequence, Tuple

import numpy as np
from tqdm import tqdm

from ...utils import dump_atomic
from ...utils.output_dir import begin_partial, check_out_dir, publish_partial
from ..traversals import TraversalFrame, build_traversal_index, later_than_sample
from ..traversals.build_store import build_store
from ..traversals.store import frame_path, store_size
from .frames import frame_info, sensor_poses

__all__ = ['create_lyft', 'create_ithaca365', 'LYFT_CLASSES', 'ITHACA_CLASSES',
           'LYFT_CAMERAS', 'ITHACA_CAMERAS']

LYFT_CLASSES = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')
ITHACA_CLASSES = ('car', 'pedestrian')
LYFT_CAMERAS = ('CAM_FRONT', 'CAM_FRONT_RIGHT', 'CAM_BACK_RIGHT', 'CAM_BACK', 'CAM_BACK_LEFT',
                'CAM_FRONT_LEFT')
ITHACA_CAMERAS = ('cam0', 'cam2')
PAPER_BYTES_PER_SAMPLE = 17.16e6            # 5 traversals of one scene (paper)
PAPER_BYTES_PER_KM_TRAVERSAL = 13.49e9 / (15 * 1.609344) / 5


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


def _scene_samples(db, scene):
    out, tok = [], scene['first_sample_token']
    while tok:
        try:
            out.append(db.get('sample', tok))
        except KeyError:
            via = ('its first_sample_token' if not out else
                   f'the next of sample {out[-1]["token"]}')
            raise ValueError(f'scene {scene.get("name")} ({scene.get("token")}): sample {tok} '
                             f'({via}) is not in the sample table') from None
        tok = out[-1]['next']
    return out


def _begin(name, root, table_dir, out_dir, overwrite, options):
    """Check ``out_dir`` before any work; the build folder for this exact command."""
    out_dir = check_out_dir(out_dir, overwrite)
    tables = sorted((osp.basename(f), osp.getsize(f), os.stat(f).st_mtime_ns)
                    for f in glob.glob(osp.join(table_dir, '*.json')))
    return out_dir, begin_partial(out_dir, dict(dataset=name, root=osp.abspath(root),
                                                options=options, tables=tables, version=2))


def _remove_orphans(store_dir, tokens):
    """Delete store files that no info file references (from an interrupted build), dot
    files included (the temporaries of writes a kill interrupted)."""
    keep = {osp.abspath(frame_path(store_dir, t)) for t in tokens}
    for d, _, files in os.walk(store_dir):
        for name in files:
            path = osp.abspath(osp.join(d, name))
            if path not in keep:
                os.remove(path)


def _truncated_lidar_files(paths, num_cols):
    """The raw .bin files whose size is not a whole number of points (read under
    ``on_truncated``): the fallbacks of this output, whichever run read them."""
    return sorted({p for p in paths if osp.getsize(p) % (4 * num_cols)})


def _finish(db, name, data_root, out_dir, classes, cams, num_cols, frames, scene_samples,
            split_of, index_kwargs, scene_drops, workers, step, on_truncated, progress,
            extra_meta, work, split_names=('test', 'train')):
    for split in split_names:
        if split not in set(split_of.values()):
            drops = f'; scenes dropped before the split: {dict(scene_drops)}' if scene_drops \
                else ''
            raise ValueError(f'{name}: the {split!r} split is empty (no scene assigned to '
                             f'it; check the split settings {extra_meta}){drops}')
    index, dropped = build_traversal_index(frames, **index_kwargs)
    history = _history_effect(frames, index, index_kwargs, split_names)
    # frames of scenes dropped before any split (crossing the cut, 1920-px cameras)
    summary = dict(dataset=name, splits={}, offsets=list(index_kwargs['offsets']),
                   scene_drops=dict(scene_drops))
    by_token = {f.token: f for f in frames}
    store_dir = osp.join(work, 'traversal_store')
    jobs, seen = [], set()
    bar = tqdm(total=len(index), unit='sample', disable=not progress, desc=f'{name} infos')
    for split in split_names:
        data_list, kept = [], 0
        reasons = Counter()
        for scene_name, samples in scene_samples.items():
            if split_of.get(scene_name) != split:
                continue
            for sample in samples:
                lidar_tok = sample['data']['LIDAR_TOP']
                if lidar_tok not in by_token:
                    continue          # dropped earlier (e.g. inaccurate localisation)
                if lidar_tok not in index:
                    continue
                info = frame_info(db, sample, cams, data_root, classes, num_cols,
                                  on_truncated)
                info.update(sample_idx=len(data_list), scene=scene_name,
                            accurate_localization=by_token[lidar_tok].accurate,
                            past_traversals=[dict(scene=t['scene'], frames=t['frames'],
                                                  timestamps=t['timestamps'],
                                                  distance=t['distance'])
                                             for t in index[lidar_tok]])
                data_list.append(info)
                kept += 1
                bar.update(1)
                for t in index[lidar_tok]:
                    for tok in t['frames']:
                        if tok not in seen:
                            seen.add(tok)
                            l2e, e2g, sd, _ = sensor_poses(db, tok)
                            jobs.append((tok, osp.join(data_root, sd['filename']), e2g @ l2e))
        for f in frames:
            if f.split == split and f.token not in index:
                reasons['inaccurate localisation' if not f.accurate else
                        f'fewer than {index_kwargs["min_traversals"]} traversals'] += 1
        if not data_list:
            raise ValueError(f'{name}: split {split!r} has no sample with at least '
                             f'{index_kwargs["min_traversals"]} past traversals; drops: '
                             f'{dict(reasons)}')
        meta = dict(classes=list(classes), dataset=name, split=split, cameras=list(cams),
                    offsets=list(index_kwargs['offsets']), store_dir='traversal_store',
                    store_step=step, num_pts_feats=num_cols, info_version='asyncdepth-1',
                    history=index_kwargs.get('history', 'any'),
                    scenes=sorted(n for n, p in split_of.items() if p == split),
                    **extra_meta)
        dump_atomic(dict(metainfo=meta, data_list=data_list),
                    osp.join(work, f'{name}_infos_{split}.pkl'))
        summary['splits'][split] = dict(kept=kept, dropped=dict(reasons))
    bar.close()
    summary['index_drops'] = dict(dropped)
    summary['history'] = history
    summary['store'] = build_store(jobs, store_dir, num_cols, step=step, workers=workers,
                                   on_truncated=on_truncated, progress=progress)
    _remove_orphans(store_dir, [t for t, _, _ in jobs])
    summary['store']['frames'] = len(jobs)
    summary['store']['total_bytes'] = store_size(store_dir)
    summary['storage'] = _storage_figures(jobs, store_dir, index, frames, num_cols)
    # the LiDAR files read with the on_truncated fallback (keyframes and store frames)
    keyframe_bins = [osp.join(data_root, db.get('sample_data', tok)['filename'])
                     for tok in by_token if tok in index]
    truncated = _truncated_lidar_files([p for _, p, _ in jobs] + keyframe_bins, num_cols)
    summary['fallbacks'] = dict(on_truncated=on_truncated,
                                truncated_lidar_files=len(truncated),
                                truncated_lidar_file_names=truncated)
    dump_atomic(summary, osp.join(work, 'summary.json'))
    publish_partial(work, out_dir)
    return summary


def _history_effect(frames, index, index_kwargs, split_names):
    """Per split: indexed samples, those whose traversals include a frame recorded after
    them under 'any', and those that lose traversals (or are dropped) under 'past'."""
    other = 'past' if index_kwargs.get('history', 'any') == 'any' else 'any'
    second, _ = build_traversal_index(frames, **dict(index_kwargs, history=other))
    idx_any, idx_past = (index, second) if other == 'past' else (second, index)
    out = dict(built_with=index_kwargs.get('history', 'any'))
    for split in split_names:
        fs = [f for f in frames if f.split == split and f.token in idx_any]
        later = sum(later_than_sample(idx_any[f.token], f.timestamp) for f in fs)
        lose = [f for f in fs if len(idx_past.get(f.token, ())) < len(idx_any[f.token])]
        out[split] = dict(samples_under_any=len(fs), with_later_drive_under_any=later,
                          share_with_later_drive_under_any=later / len(fs) if fs else 0.0,
                          lose_traversals_under_past=len(lose),
                          dropped_under_past=sum(f.token not in idx_past for f in lose),
                          samples_under_past=sum(f.split == split for f in frames
                                                 if f.token in idx_past))
    return out


def _storage_figures(jobs, store_dir, index, frames, num_cols):
    """Bytes per sample for 5 traversals and per km per traversal, against the paper."""
    from ..traversals.store import frame_path
    size = {t: osp.getsize(frame_path(store_dir, t)) for t, _, _ in jobs}
    raw = {t: osp.getsize(p) for t, p, _ in jobs}
    first = next((t for travs in index.values() for t in travs), None)
    frames_per_sample = 5 * len(first['frames']) if first else 0
    mean_frame = float(np.mean(list(size.values()))) if size else 0.0
    mean_raw = float(np.mean(list(raw.values()))) if raw else 0.0
    out = dict(frames_per_sample_5_traversals=frames_per_sample,
               mean_bytes_per_stored_frame=mean_frame, mean_raw_bytes_per_frame=mean_raw)
    if mean_frame:
        # 5 traversals x len(offsets) frames, each as stored here and as raw float32
        out.update(bytes_per_sample_5_traversals=frames_per_sample * mean_frame,
                   raw_bytes_per_sample_5_traversals=frames_per_sample * mean_raw,
                   paper_bytes_per_sample=PAPER_BYTES_PER_SAMPLE,
                   x_smaller_than_raw=mean_raw / mean_frame)
    # what the store costs per km of one drive: its stored frames over its length
    by_scene = {}
    for f in frames:
        by_scene.setdefault(f.scene, []).append(f)
    per_km = []
    for fs in by_scene.values():
        fs = sorted(fs, key=lambda f: f.order)
        km = sum(np.linalg.norm(a.xy - b.xy) for a, b in zip(fs, fs[1:])) / 1000
        stored = [size[f.token] for f in fs if f.token in size]
        if km > 0 and stored:
            per_km.append(sum(stored) / km)
    if per_km:
        out.update(bytes_per_km_per_traversal=float(np.mean(per_km)),
                   paper_bytes_per_km_per_traversal=PAPER_BYTES_PER_KM_TRAVERSAL)
    return out


def create_lyft(root: str, out_dir: str, cut_y: float = 1000.0, exclude_1920: bool = True,
                offsets: Sequence[float] = (0.0, -20.0, 20.0), min_traversals: int = 2,
                max_candidates: Optional[int] = None, max_dist: float = 3.0,
                offset_tolerance: float = 3.0, workers: int = 1, step: float = 0.01,
                on_truncated: str = 'pad', progress: bool = True, overwrite: bool = False,
                split: str = 'geographic', history: str = 'any') -> dict:
    """Lyft L5 (``root/v1.01-train``) with the geographic re-split.

    Args:
        split (str): 'geographic' (the re-split: ``lyft_infos_{train,test}.pkl``) or
            'none': every kept scene in one ``lyft_infos_all.pkl``, history from any
            scene (a drive of your own, an excerpt).
        overwrite (bool): Replace a non-empty ``out_dir`` (once the new output is
            complete). Without it a non-empty ``out_dir`` is refused before any work.
        history (str): 'any' (the paper's protocol, default) or 'past' (only frames
            recorded before the sample; see :mod:`..traversals.index`).

    Returns:
        dict: The summary (also written to ``out_dir/summary.json``).
    """
    from lyft_dataset_sdk.lyftdataset import LyftDataset
    data_root = osp.join(root, 'v1.01-train')
    table_dir = osp.join(data_root, 'v1.01-train')
    if not osp.isdir(table_dir):
        raise FileNotFoundError(f'Lyft tables {table_dir!r} not found (expected '
                                'ROOT/v1.01-train/v1.01-train/*.json)')
    if split not in ('geographic', 'none'):
        raise ValueError(f"Lyft split must be 'geographic' or 'none', got {split!r}")
    out_dir, work = _begin('lyft', root, table_dir, out_dir, overwrite, dict(
        split=split, cut_y=cut_y, exclude_1920=exclude_1920, offsets=offsets,
        min_traversals=min_traversals, max_candidates=max_candidates, max_dist=max_dist,
        offset_tolerance=offset_tolerance, step=step, on_truncated=on_truncated,
        history=history))
    db = LyftDataset(data_path=data_root, json_path=table_dir, verbose=False)
    split_of, scene_samples, frames = {}, {}, []
    scene_drops = Counter()
    for scene in db.scene:
        samples = _scene_samples(db, scene)
        front = db.get('sample_data', samples[0]['data']['CAM_FRONT'])
        if exclude_1920 and int(front['width']) == 1920:
            scene_drops['1920-wide cameras'] += len(samples)
            continue
        xys = [sensor_poses(db, s['data']['LIDAR_TOP'])[1][:2, 3].copy() for s in samples]
        ys = [xy[1] for xy in xys]
        if split == 'none':
            part = 'all'
        elif min(ys) >= cut_y:
            part = 'train'
        elif max(ys) < cut_y:
            part = 'test'
        else:
            scene_drops['scene crosses the cut'] += len(samples)
            continue
        split_of[scene['name']] = part
        scene_samples[scene['name']] = samples
        for k, (s, xy) in enumerate(zip(samples, xys)):
            frames.append(TraversalFrame(token=s['data']['LIDAR_TOP'], scene=scene['name'],
                                         order=k, xy=xy, split=part,
                                         timestamp=s['timestamp'] / 1e6))
    if not frames:
        hint = {'1920-wide cameras': '--keep-1920 keeps them',
                'scene crosses the cut': '--cut-y moves the cut, --split none keeps all'}
        raise ValueError(f'Lyft {root}: no scene left after the filters; frames dropped: '
                         + ', '.join(f'{n} by "{r}" ({hint[r]})' for r, n in scene_drops.items())
                         if scene_drops else f'Lyft {root}: the scene table is empty')
    return _finish(db, 'lyft', data_root, out_dir, LYFT_CLASSES, LYFT_CAMERAS, 5, frames,
                   scene_samples, split_of,
                   dict(offsets=tuple(offsets), max_dist=max_dist,
                        offset_tolerance=offset_tolerance, max_candidates=max_candidates,
                        min_traversals=min_traversals, rank_by='distance', history=history),
                   scene_drops, workers, step, on_truncated, progress,
                   dict(cut_y=cut_y, exclude_1920=exclude_1920, split_rule=split), work,
                   ('all', ) if split == 'none' else ('test', 'train'))


def create_ithaca365(root: str, out_dir: str, test_dates: Optional[Sequence[str]] = None,
                     train_dates: Optional[Sequence[str]] = None,
                     offsets: Sequence[float] = (0.0, 10.0, 20.0), min_traversals: int = 2,
                     max_candidates: Optional[int] = 20, max_dist: float = 3.0,
                     offset_tolerance: float = 3.0,
                     ignored_history_dates: Sequence[str] = (), workers: int = 1,
                     step: float = 0.01, on_truncated: str = 'pad', progress: bool = True,
                     overwrite: bool = False, split: str = 'date',
                     history: str = 'any') -> dict:
    """Ithaca365 (``root/v1.1``) with a date-based split.

    Args:
        test_dates (Sequence[str], optional): Scene names (dates) of the test split;
            default: the latest quarter of the dates, in time order (:func:`scene_date_key`).
        train_dates (Sequence[str], optional): Train dates; default: all the others.
        overwrite (bool): Replace a non-empty ``out_dir``; see :func:`create_lyft`.
        split (str): 'date' (``ithaca365_infos_{train,test}.pkl``) or 'none': every scene
            in one ``ithaca365_infos_all.pkl``, history from any scene (no dates given).
        history (str): 'any' (default) or 'past'; see :func:`create_lyft`.

    Returns:
        dict: The summary (also written to ``out_dir/summary.json``).
    """
    from ..ithaca365_tables import Ithaca365Tables
    if split not in ('date', 'none'):
        raise ValueError(f"Ithaca365 split must be 'date' or 'none', got {split!r}")
    if split == 'none' and (test_dates or train_dates):
        raise ValueError('Ithaca365: --test-dates / --train-dates need the date split, not '
                         '--split none')
    check_out_dir(out_dir, overwrite)               # before the tables are read
    db = Ithaca365Tables(root)
    out_dir, work = _begin('ithaca365', root, db.table_dir, out_dir, overwrite, dict(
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
    scene_samples, frames = {}, []
    for scene in db.scene:
        if scene['name'] not in split_of:
            continue
        part = split_of[scene['name']]
        samples = _scene_samples(db, scene)
        scene_samples[scene['name']] = samples
        for k, s in enumerate(samples):
            sd = db.lidar_of(s)
            accurate = db.is_accurate(sd)
            _, e2g, _, _ = sensor_poses(db, sd['token'])
            frames.append(TraversalFrame(token=sd['token'], scene=scene['name'], order=k,
                                         xy=e2g[:2, 3].copy(), split=part,
                                         location=sd.get('location_token'),
                                         hgt_stdev=db.hgt_stdev(sd), accurate=accurate,
                                         timestamp=s['timestamp'] / 1e6))
    summary = _finish(db, 'ithaca365', root, out_dir, ITHACA_CLASSES, ITHACA_CAMERAS, 4,
                      frames, scene_samples, split_of,
                      dict(offsets=tuple(offsets), max_dist=max_dist,
                           offset_tolerance=offset_tolerance, max_candidates=max_candidates,
                           min_traversals=min_traversals, rank_by='hgt_stdev',
                           location_based=True, history=history,
                           history_splits={'train': ['train'], 'test': ['train', 'test'],
                                           'all': ['all']},
                           excluded_history_scenes=tuple(ignored_history_dates)),
                      {}, workers, step, on_truncated,
                      progress, dict(test_dates=list(test_dates), train_dates=train_dates,
                                     split_rule=split),
                      work, ('all', ) if split == 'none' else ('test', 'train'))
    return summary

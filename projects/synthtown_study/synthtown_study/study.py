"""The SynthTown study in one call: world -> data -> baseline and AsyncDepth -> tables.

Stages (each resumable; a finished stage is skipped, a killed training resumes from its
last checkpoint):

1. ``world``: SynthTown (``make_synthetic``) in ``OUT/data/synthtown-<format>``;
2. ``data``: ``create_data`` into ``OUT/data/synthtown-lyft-resplit`` (Lyft layout) or
   ``OUT/data/synthtown-ithaca365-prepared`` (Ithaca365);
   (and, per extra test history, ``OUT/data/<prepared>-<history>``: the same world
   indexed with ``history='past'``, whose test samples have earlier drives only);
3. ``train/<run>``: every run (the baseline, AsyncDepth, and each named train-time
   variant of AsyncDepth) with the same schedule and seed, in ``OUT/train/<run>``, and
   the baseline again with each extra training seed (``<detector>-seed<S>``), and
   AsyncDepth again with each of its extra seeds (``<detector>-asyncdepth-seed<S>``);
4. ``eval/<run>``: the paper's metric on the held-out split (``OUT/eval/<run>``; on an
   extra test history ``OUT/eval/<run>@<history>``, the same checkpoints);
5. ``ablate``: the test-time ablations of the AsyncDepth checkpoint (``OUT/ablate``);
6. ``figures``: Figure 1 / S1 pictures of a few test samples (``OUT/figures``);
7. ``bootstrap/<run>``: the gain of every AsyncDepth run over its baseline with a 95 %
   paired bootstrap interval over the test scenes (from the evaluations' frame dumps);
8. ``OUT/results.md`` / ``results.json``: the paper-layout tables.

A stage is done when its ``.done.json`` marker exists; markers are written last and
atomically, so a kill never leaves a stage that looks finished.
"""
import copy
import json
import os
import os.path as osp
from typing import Dict, Optional, Sequence, Tuple

from mmengine.logging import print_log

from asyncdepth_plugin.datasets.converters import create_ithaca365, create_lyft
from asyncdepth_plugin.engine import (
    build_runner,
    find_resumable_checkpoint,
    load_config,
    load_model,
)
from asyncdepth_plugin.evaluation.bootstrap import paired_bootstrap_gain
from asyncdepth_plugin.evaluation.frame_dump import load_frame_dump
from asyncdepth_plugin.synthetic import generate_dataset, get_preset
from asyncdepth_plugin.utils import dump_atomic

from .ablate import run_ablation
from .comparison import comparison_rows, gain_summary, load_metrics
from .console import TrainProgressHook, quiet_runner, say
from .evaluate import evaluate_model
from .figures import study_figures
from .results import write_results

__all__ = ['DETECTOR_CONFIGS', 'LIBRARY_CONFIGS', 'STUDY_CONFIGS', 'run_study', 'study_paths',
           'resolve_pairs']

# the repository's configs/ (the project lives in the repository, beside the library)
LIBRARY_CONFIGS = osp.join(osp.dirname(osp.dirname(osp.dirname(osp.dirname(
    osp.abspath(__file__))))), 'configs')

_FCOS_CPU = 'fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-{fmt}-mono3d.py'

# detector -> (baseline config, AsyncDepth config), relative to configs/, per format
_LSS_CPU = 'lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-{fmt}.py'
DETECTOR_CONFIGS = {
    'fcos3d': ('fcos3d/' + _FCOS_CPU,
               'asyncdepth/' + _FCOS_CPU.replace('fcos3d_', 'fcos3d-asyncdepth_')),
    'lss': ('lss/' + _LSS_CPU, 'asyncdepth/' + _LSS_CPU.replace('lss_', 'lss-asyncdepth_')),
}
# detectors whose samples the Figure 1 / S1 pictures can draw (monocular samples)
FIGURE_DETECTORS = ('fcos3d', )

# the study's configs: every run of the report is one of them (projects/synthtown_study/configs)
STUDY_CONFIGS = osp.join(osp.dirname(LIBRARY_CONFIGS), 'projects', 'synthtown_study', 'configs')

_PREPARED = dict(lyft='synthtown-lyft-resplit', ithaca365='synthtown-ithaca365-prepared')
# the test info file of each layout, relative to its prepared folder
_TEST_INFOS = dict(lyft='lyft_infos_test.pkl', ithaca365='ithaca365_infos_test.pkl')
TEST_HISTORIES = ('any', 'past')
# the 'past' test data keeps every test sample, with no or one earlier drive too
PAST_MIN_TRAVERSALS = 0
# buckets of earlier drives the 'past' evaluation reports: 0, 1, 2, 3 or more
HISTORY_BUCKETS = (0, 1, 2, 3)
# the paired bootstrap of every gain over the test scenes
BOOTSTRAP = dict(num_resamples=1000, seed=0, level=0.95)


def resolve_pairs(pairs: Optional[Dict[str, Tuple[str, str]]], detectors: Sequence[str],
                  configs_dir: str, fmt: str = 'lyft') -> Dict[str, Tuple[str, str]]:
    """The (baseline, AsyncDepth) config paths of each detector: ``pairs`` as given, or
    the library's CPU pairs of ``detectors`` (:data:`DETECTOR_CONFIGS`) in ``configs_dir``."""
    if pairs:
        return {det: (str(b), str(a)) for det, (b, a) in pairs.items()}
    unknown = [d for d in detectors if d not in DETECTOR_CONFIGS]
    if unknown:
        raise KeyError(f'unknown detectors {unknown}; known: {sorted(DETECTOR_CONFIGS)}')
    return {det: tuple(osp.join(configs_dir, c.format(fmt=fmt)) for c in DETECTOR_CONFIGS[det])
            for det in detectors}


def study_paths(out: str, fmt: str) -> Dict[str, str]:
    """Where the study puts things."""
    data = osp.join(out, 'data')
    return dict(data=data, world=osp.join(data, f'synthtown-{fmt}'),
                prepared=osp.join(data, _PREPARED[fmt]), train=osp.join(out, 'train'),
                eval=osp.join(out, 'eval'), ablate=osp.join(out, 'ablate'),
                figures=osp.join(out, 'figures'), markers=osp.join(out, '.done'))


class _Stages:
    """Completion markers: ``OUT/.done/<stage>.json``."""

    def __init__(self, root):
        self.root = root
        os.makedirs(root, exist_ok=True)

    def _path(self, name):
        return osp.join(self.root, name.replace('/', '__') + '.json')

    def get(self, name):
        path = self._path(name)
        if not osp.isfile(path):
            return None
        with open(path) as f:
            return json.load(f)

    def done(self, name, info):
        dump_atomic(info, self._path(name))
        return info


def _at(name, history, sep='@'):
    """``name`` for the paper's history ('any'), ``name<sep><history>`` for another: the
    stage, run, table and folder names of a test history."""
    return name if history == 'any' else f'{name}{sep}{history}'


def _run_cfg(config, paths, iters, overrides, seed):
    options = dict(overrides, data_root=paths['data'] + '/')
    if iters is not None:
        options['max_iters'] = int(iters)
    cfg = load_config(config, options)
    cfg.randomness = dict(seed=seed)
    return cfg


def _train(name, cfg, paths, stages, settings, quiet=False):
    info = stages.get(f'train/{name}')
    if info is not None and info.get('settings') != settings:
        raise ValueError(f'{paths["train"]}/{name} was trained with {info.get("settings")}, '
                         f'not {settings}; use another --out')
    if info is not None and osp.isfile(info['checkpoint']):
        return info['checkpoint']
    work = osp.join(paths['train'], name)
    cfg = copy.deepcopy(cfg)
    cfg.work_dir = work
    cfg.val_dataloader = cfg.val_cfg = cfg.val_evaluator = None
    # the newest complete checkpoint (incomplete ones skipped with a warning)
    cfg.load_from = find_resumable_checkpoint(work) if osp.isdir(work) else None
    cfg.resume = cfg.load_from is not None
    if quiet:
        runner, log_file = quiet_runner(lambda: build_runner(cfg))
        say(f'training {name} ({"resuming" if cfg.resume else "from scratch"}); full log: '
            f'{log_file}')
        runner.register_hook(TrainProgressHook(f'train {name}'))
    else:
        print_log(f'study: training {name} ({"resuming" if cfg.resume else "from scratch"}) '
                  f'in {work}', logger='current')
        runner = build_runner(cfg)
    runner.train()
    ckpt = osp.join(work, f'iter_{runner.iter}.pth')
    if not osp.isfile(ckpt):
        runner.save_checkpoint(work, f'iter_{runner.iter}.pth')
    stages.done(f'train/{name}', dict(checkpoint=ckpt, iters=runner.iter, settings=settings))
    return ckpt


def _eval_dir(paths, name):
    return osp.join(paths['eval'], name.replace('@', '_at_'))


def _evaluate(name, cfg, ckpt, paths, stages, max_samples, frame_stride, progress,
              data_tag=None, buckets=None):
    """Evaluate a checkpoint (once): ``metrics.json`` and the frame dump ``frames.npz``
    of the paired comparisons in ``OUT/eval/<name>``; ``buckets``: also by history."""
    info = stages.get(f'eval/{name}')
    out = _eval_dir(paths, name)
    subset = dict(max_samples=max_samples, frame_stride=frame_stride)
    want = dict(checkpoint=ckpt, subset=subset, data=data_tag or {},
                buckets=list(buckets) if buckets else None)
    if info is not None and all(info.get(k) == v for k, v in want.items()) and \
            osp.isfile(osp.join(out, 'frames.npz')):
        return load_metrics(osp.join(out, 'metrics.json'))
    if progress:
        say(f'evaluating {name} ({out})')
    cfg = copy.deepcopy(cfg)
    cfg.test_evaluator.update(save_frames=True, history_buckets=want['buckets'])
    res = evaluate_model(load_model(cfg, ckpt), cfg, out, method=name,
                         max_samples=max_samples, frame_stride=frame_stride,
                         progress=progress)
    stages.done(f'eval/{name}', want)
    return res


def _spread(rows):
    """The seed spread of rows of one config: the largest minus the smallest mAP."""
    return max(r['mAP'] for r in rows) - min(r['mAP'] for r in rows)


def _bootstrap(key, det, run, dumps, paths, stages, progress):
    """The mAP gain of ``run`` over the baseline ``det`` on the same test frames, with its
    paired bootstrap interval over test scenes (:data:`BOOTSTRAP`); cached in a stage
    keyed by the two evaluations."""
    stage = f'bootstrap/{_at(run, key.partition("@")[2] or "any")}'
    base, other = dumps[det], dumps[run]
    sig = dict(BOOTSTRAP, files=[[p, os.stat(p).st_mtime_ns] for p in (base, other)])
    info = stages.get(stage)
    if info is not None and info.get('signature') == sig:
        return info['interval']
    a, b = load_frame_dump(base), load_frame_dump(other)
    if [g.token for g in a['gts']] != [g.token for g in b['gts']]:
        raise ValueError(f'{base} and {other} hold different test frames: the bootstrap '
                         'pairs both runs on the same frames')
    num_scenes = len(set(a['scenes']))
    if num_scenes < 2:          # a subset of one scene (tests): no interval to give
        interval = dict(gain=None, low=None, high=None, num_groups=num_scenes,
                        **BOOTSTRAP)
        stages.done(stage, dict(signature=sig, interval=interval))
        return interval
    if progress:
        say(f'bootstrapping the gain of {run} over {det} ({BOOTSTRAP["num_resamples"]} '
            f'resamples of {num_scenes} test scenes)')
    interval = paired_bootstrap_gain(a['gts'], a['preds'], b['preds'], a['classes'],
                                     a['scenes'], **BOOTSTRAP)
    stages.done(stage, dict(signature=sig, interval=interval))
    return interval


def run_study(out: str, preset: str = 'demo', fmt: str = 'lyft', seed: int = 0,
              detectors: Sequence[str] = ('fcos3d', ), iters: Optional[int] = None,
              variants: Optional[Dict[str, Dict[str, str]]] = None, train_seed: int = 0,
              max_eval_samples: Optional[int] = None, eval_frame_stride: int = 1,
              ablation_cells=None, options: Optional[dict] = None,
              figures: int = 3, workers: int = 2, progress: bool = True,
              drives: Optional[int] = None, configs_dir: str = LIBRARY_CONFIGS,
              baseline_seeds: Sequence[int] = (),
              asyncdepth_seeds: Sequence[int] = (),
              test_histories: Sequence[str] = ('any', ),
              pairs: Optional[Dict[str, Tuple[str, str]]] = None) -> dict:
    """Run (or continue) the study; returns what it wrote.

    Args:
        out: Output folder.
        preset: SynthTown preset ('tiny', 'demo', 'study', 'bench').
        fmt: 'lyft' (held-out region) or 'ithaca365' (held-out dates).
        seed: World seed.
        detectors: Keys of :data:`DETECTOR_CONFIGS` (the library's CPU config pairs,
            found in ``configs_dir``); ignored when ``pairs`` is given.
        iters: Training iterations (the shorthand ``max_iters``); default the configs'.
        variants: Per detector, ``{name: config path}``: more AsyncDepth configs trained and
            evaluated as extra rows ``<detector>-asyncdepth-<name>``.
        train_seed: Seed of every training run (the same for all).
        max_eval_samples: Evaluate and ablate on the first samples only (tests).
        eval_frame_stride: Evaluate and ablate on every n-th test frame (all cameras).
        ablation_cells: Cells for :func:`run_ablation` (default: the paper's grid; an
            empty list skips the ablations).
        options: Knobs / overrides merged into every run's config (as ``--cfg-options``),
            e.g. ``dict(classes=['car', 'pedestrian'])``; AsyncDepth shorthands act on the
            AsyncDepth runs only.
        figures: Number of test samples drawn as Figure 1 / S1 (0: none; monocular
            detectors only, ``FIGURE_DETECTORS``).
        workers: Worker processes of the world generation.
        progress: Progress bars.
        drives: Drives of every route, in place of the preset's ``traversals``. The
            Ithaca365 layout holds out the latest quarter of them, so a training sample
            has (drives - held out - 1) past traversals: 3 with the study preset's 5,
            which caps what ``num_traversals=5`` and the N_max ablation can show.
        configs_dir: The folder that holds the configs of :data:`DETECTOR_CONFIGS`
            (default: the repository's ``configs/``, :data:`LIBRARY_CONFIGS`).
        baseline_seeds: Extra training seeds of the baseline (``<detector>-seed<S>``
            rows, for the seed spread: the largest minus the smallest baseline mAP).
        asyncdepth_seeds: Extra training seeds of the AsyncDepth config
            (``<detector>-asyncdepth-seed<S>`` rows): its seed spread, and the gain per
            training seed over the baseline of the same seed (a seed in
            ``baseline_seeds``; otherwise over the baseline of ``train_seed``), with its
            own bootstrap interval, and their mean.
        test_histories: Histories of the test samples' traversals (:data:`TEST_HISTORIES`;
            ``'any'``: the paper's protocol, the study's data). ``'past'`` prepares the
            world again with only drives recorded before each sample and evaluates every
            checkpoint on it too (one table per history). The checkpoints are the same:
            training is offline, so a drive recorded after a training sample is data a
            deployed model may have learnt from; only the test samples' history must be
            the past. Under ``'past'`` every test sample is kept, also those with no or
            one earlier drive (:data:`PAST_MIN_TRAVERSALS`), and the tables add the mAP
            per bucket of earlier drives (:data:`HISTORY_BUCKETS`), the baseline on the
            same samples.
        pairs: ``{detector: (baseline config, AsyncDepth config)}``: config paths, e.g. the
            study's configs (:data:`STUDY_CONFIGS`); in place of ``detectors``.

    Returns:
        dict: ``results`` (markdown path), ``json``, ``rows``, ``ablation``, ``figures``,
            ``checkpoints`` and ``configs`` (per run name).
    """
    if configs_dir is None or not osp.isdir(configs_dir):
        raise FileNotFoundError(f'configs_dir {configs_dir!r} is not a folder: pass the '
                                "repository's configs/")
    if fmt not in _PREPARED:
        raise ValueError(f"format must be 'lyft' or 'ithaca365', got {fmt!r}")
    pairs = resolve_pairs(pairs, detectors, configs_dir, fmt)
    variants = dict(variants or {})
    unknown = sorted(set(variants) - set(pairs))
    if unknown:
        raise KeyError(f'variants of detectors {unknown}, which are not among the pairs '
                       f'{sorted(pairs)}')
    for path in [p for pair in pairs.values() for p in pair] + [
            p for v in variants.values() for p in v.values()]:
        if not osp.isfile(path):
            raise FileNotFoundError(f'config file {path!r} not found')
    unknown = [h for h in test_histories if h not in TEST_HISTORIES]
    if unknown or not test_histories:
        raise ValueError(f'test_histories must be among {TEST_HISTORIES}, got '
                         f'{list(test_histories)}')
    if len(set(baseline_seeds)) != len(baseline_seeds) or train_seed in baseline_seeds:
        raise ValueError(f'baseline_seeds {list(baseline_seeds)} must differ from each other '
                         f'and from train_seed {train_seed}')
    if len(set(asyncdepth_seeds)) != len(asyncdepth_seeds) or train_seed in asyncdepth_seeds:
        raise ValueError(f'asyncdepth_seeds {list(asyncdepth_seeds)} must differ from each '
                         f'other and from train_seed {train_seed}')
    if drives is not None and (int(drives) != drives or drives < 2):
        raise ValueError(f'drives must be an integer >= 2 (a place needs a past drive), '
                         f'got {drives!r}')
    paths = study_paths(out, fmt)
    stages = _Stages(paths['markers'])
    options = dict(options or {})
    world = dict(preset=preset, format=fmt, seed=seed)
    overrides = {}
    if drives is not None:          # only when given: older studies' markers still match
        world['drives'] = overrides['traversals'] = int(drives)
    if stages.get('world') != world:
        if stages.get('world') is not None:
            raise ValueError(f'{out} holds a study of {stages.get("world")}, not {world}; '
                             'use another --out')
        # the generator resumes from WORLD.partial and renames it last: a WORLD folder is
        # complete
        if not (osp.isdir(paths['world']) and os.listdir(paths['world'])):
            if progress:
                say(f'generating SynthTown ({preset}, {fmt} layout, seed {seed}) in '
                    f'{paths["world"]}')
            generate_dataset(paths['world'], preset=get_preset(preset, **overrides),
                             fmt=fmt, seed=seed, workers=workers, progress=progress,
                             preview=True)
        stages.done('world', world)
    create = create_lyft if fmt == 'lyft' else create_ithaca365
    data_tags = {}
    for history in dict.fromkeys(('any', *test_histories)):     # training reads 'any'
        stage, prepared = _at('data', history), _at(paths['prepared'], history, '-')
        extra = dict(min_traversals=PAST_MIN_TRAVERSALS) if history == 'past' else {}
        data_tags[history] = extra
        info = stages.get(stage)
        if info is None or {k: info.get(k) for k in extra} != extra:
            # its own folder, unmarked (or prepared with other rules): an output there is
            # from a run stopped before the marker, or is replaced
            if progress:
                say(f'preparing it like real {fmt} data ({history} history) in {prepared}')
            create(paths['world'], prepared, progress=progress, overwrite=True,
                   history=history, **extra)
            stages.done(stage, dict(prepared=prepared, **extra))

    rows_by_detector, ablations, figure_files, gains = {}, {}, [], {}
    all_ckpts, all_cfgs, spreads, intervals, buckets = {}, {}, {}, {}, {}
    seed_gains, bucket_baselines = {}, {}
    for det, (base_cfg, ad_cfg) in pairs.items():
        runs = [(f'{det}', base_cfg, {}, train_seed),
                (f'{det}-asyncdepth', ad_cfg, {}, train_seed)]
        runs += [(f'{det}-asyncdepth-{v}', path, {}, train_seed)
                 for v, path in variants.get(det, {}).items()]
        runs += [(f'{det}-seed{s}', base_cfg, {}, s) for s in baseline_seeds]
        runs += [(f'{det}-asyncdepth-seed{s}', ad_cfg, {}, s) for s in asyncdepth_seeds]
        # the baseline each AsyncDepth run is compared with: the one of its training seed
        base_of = {f'{det}-asyncdepth-seed{s}': f'{det}-seed{s}' if s in baseline_seeds
                   else det for s in asyncdepth_seeds}
        entries, ckpts, cfgs, frame_dumps = {h: [] for h in test_histories}, {}, {}, {}
        for name, config, overrides, seed in runs:
            cfg = _run_cfg(config, paths, iters, {**options, **overrides}, seed)
            cfgs[name] = cfg
            settings = dict(config=osp.basename(config), iters=iters, seed=seed,
                            options={**options, **overrides})
            ckpts[name] = _train(name, cfg, paths, stages, json.loads(json.dumps(settings)),
                                 quiet=progress)
            for history in test_histories:
                run = _at(name, history)
                test_cfg = cfg if history == 'any' else _run_cfg(
                    config, paths, iters, {**options, **overrides, 'test_ann_file':
                                           f'{_at(_PREPARED[fmt], history, "-")}/'
                                           f'{_TEST_INFOS[fmt]}'}, seed)
                res = _evaluate(run, test_cfg, ckpts[name], paths, stages, max_eval_samples,
                                eval_frame_stride, progress, data_tags[history],
                                buckets=HISTORY_BUCKETS if history == 'past' else None)
                entries[history].append(([run], res))
                frame_dumps.setdefault(history, {})[name] = osp.join(_eval_dir(paths, run),
                                                                     'frames.npz')
        all_ckpts.update(ckpts)
        all_cfgs.update(cfgs)
        for history in test_histories:
            key = _at(det, history)
            rows = comparison_rows(entries[history])
            rows_by_detector[key] = rows
            gains[key] = gain_summary(rows[0], rows[1])
            intervals[key] = {
                run: _bootstrap(key, base_of.get(run, det), run, frame_dumps[history], paths,
                                stages, progress)
                for run, _, _, _ in runs[1:] if not run.startswith(f'{det}-seed')}
            by_history = {r['labels'][0]: res.get('by_history') for (_, res), r in
                          zip(entries[history], rows)}
            if any(v for v in by_history.values()):
                buckets[key] = by_history
                bucket_baselines[key] = {_at(r, history): _at(b, history)
                                         for r, b in base_of.items() if b != det}
            by_run = {run: row for (run, _, _, _), row in zip(runs, rows)}
            if baseline_seeds:
                spreads[key] = _spread([by_run[det]] + [by_run[f'{det}-seed{s}']
                                                        for s in baseline_seeds])
            if asyncdepth_seeds:
                per_seed = [intervals[key][f'{det}-asyncdepth']['gain']] + [
                    intervals[key][f'{det}-asyncdepth-seed{s}']['gain']
                    for s in asyncdepth_seeds]
                seed_gains[key] = dict(
                    seeds=[train_seed] + list(asyncdepth_seeds),
                    gains=per_seed,
                    mean_gain=(None if None in per_seed else sum(per_seed) / len(per_seed)),
                    asyncdepth_spread=100 * _spread(
                        [by_run[f'{det}-asyncdepth']] + [by_run[f'{det}-asyncdepth-seed{s}']
                                                         for s in asyncdepth_seeds]))
        if ablation_cells is None or len(ablation_cells):
            ablations[det] = run_ablation(
                ad_cfg, ckpts[f'{det}-asyncdepth'], osp.join(paths['ablate'], det),
                cfg_options=dict(options, data_root=paths['data'] + '/'), cells=ablation_cells,
                max_samples=max_eval_samples, frame_stride=eval_frame_stride,
                progress=progress)
        if figures and det in FIGURE_DETECTORS:
            figure_files += study_figures(
                base_cfg=cfgs[det], ad_cfg=cfgs[f'{det}-asyncdepth'],
                base_ckpt=ckpts[det], ad_ckpt=ckpts[f'{det}-asyncdepth'],
                out_dir=osp.join(paths['figures'], det), num=figures)
    res = write_results(out, world, iters, train_seed, options, rows_by_detector, gains,
                         ablations, figure_files, spreads, intervals=intervals,
                         buckets=buckets, seed_gains=seed_gains,
                         bucket_baselines=bucket_baselines)
    res.update(checkpoints=all_ckpts, configs=all_cfgs)
    return res

"""Test-time ablations of one AsyncDepth checkpoint: the paper's Tables III and IV.

Cells: N_max in {0, 1, 2, 5} (``test_num_traversals``; 0 masks every slot) and the
localisation-noise grid sigma_t in {0, 0.1, 0.2} m x sigma_r in {0, 0.1, 1} degrees
(``past_noise``, seeded: every model sees the same draw for a sample). Each cell is one
evaluation; its result is written to ``OUT/cells/<cell>.json`` as soon as it is done
(atomically), so a killed grid continues where it stopped. Cells with the same effective
setting (noise 0 / 0 at the default N_max) are evaluated once.

Outputs: ``OUT/ablation.md`` (two tables) and ``OUT/ablation.json`` (the rows).
"""
import hashlib
import os
import os.path as osp
from dataclasses import asdict, dataclass
from typing import List, Optional, Sequence

from tqdm import tqdm

from asyncdepth_plugin.engine import apply_shorthands, find_transforms, load_config, load_model
from asyncdepth_plugin.utils import atomic_write, dump_atomic

from .comparison import comparison_rows, format_comparison, load_metrics
from .evaluate import evaluate_model

__all__ = ['AblationCell', 'default_cells', 'run_ablation']


@dataclass(frozen=True)
class AblationCell:
    """One test-time setting.

    Args:
        table (str): 'traversals' (Table III) or 'noise' (Table IV).
        num_traversals (int, optional): N_max; None: the config's test value.
        sigma_t (float): Translation noise std in metres.
        sigma_r (float): Yaw noise std in degrees.
    """
    table: str
    num_traversals: Optional[int] = None
    sigma_t: float = 0.0
    sigma_r: float = 0.0

    def key(self, default_n: int) -> str:
        n = default_n if self.num_traversals is None else self.num_traversals
        return f'n{n}_t{self.sigma_t:g}_r{self.sigma_r:g}'

    def labels(self, default_n: int) -> List[str]:
        if self.table == 'traversals':
            n = self.num_traversals
            return ['N_max = 0' if n == 0 else f'N_max <= {n}']
        return [f'{self.sigma_t:g} m', f'{self.sigma_r:g} deg']


def default_cells(traversals: Sequence[int] = (0, 1, 2, 5),
                  sigma_t: Sequence[float] = (0.0, 0.1, 0.2),
                  sigma_r: Sequence[float] = (0.0, 0.1, 1.0)) -> List[AblationCell]:
    """The paper's grid (Tables III and IV)."""
    cells = [AblationCell('traversals', num_traversals=int(n)) for n in traversals]
    cells += [AblationCell('noise', sigma_t=float(t), sigma_r=float(r))
              for t in sigma_t for r in sigma_r]
    return cells


def _signature(checkpoint, cfg, max_samples, frame_stride):
    st = os.stat(checkpoint)
    text = f'{osp.abspath(checkpoint)}|{st.st_size}|{int(st.st_mtime)}|{max_samples}|' \
           f'{frame_stride}|' \
           f'{cfg.get("test_ann_file")}|{cfg.get("data_root")}'
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _default_n(cfg):
    """The number of past traversals the config's test pipeline loads."""
    steps = find_transforms(cfg, 'LoadPastTraversals', 'test')
    if not steps:
        raise KeyError('the test pipeline has no LoadPastTraversals step; the ablations '
                       'need an AsyncDepth config')
    return int(steps[0]['num_traversals'])


def _cell_cfg(cfg, cell, seed):
    short = dict(past_noise=dict(sigma_t=float(cell.sigma_t), sigma_r=float(cell.sigma_r),
                                 seed=seed))
    if cell.num_traversals is not None:
        short['test_num_traversals'] = int(cell.num_traversals)
    return apply_shorthands(cfg, short)


def run_ablation(config: str, checkpoint: str, out_dir: str,
                 cfg_options: Optional[dict] = None,
                 cells: Optional[Sequence[AblationCell]] = None, seed: int = 0,
                 max_samples: Optional[int] = None, frame_stride: int = 1,
                 device: Optional[str] = None, progress: bool = True) -> dict:
    """Evaluate ``checkpoint`` under every cell and write the tables.

    Args:
        config: An AsyncDepth config (the shorthands ``test_num_traversals`` and
            ``past_noise`` are set per cell).
        checkpoint: The trained weights.
        out_dir: Output folder (created; cells already in it are reused when they were
            made from the same checkpoint and data).
        cfg_options: Overrides merged into the config first (as ``--cfg-options``,
            shorthands included).
        cells: Default :func:`default_cells`.
        seed: Seed of the noise draws (the same for every model).
        max_samples: Evaluate the first samples only.
        frame_stride: Evaluate every n-th frame (all its cameras).
        device: Default: CUDA when available.
        progress: Progress bars.

    Returns:
        dict: ``rows`` (:func:`comparison_rows` per cell, with ``cell`` and ``table``),
        ``markdown`` and ``json`` (the written files).
    """
    if not osp.isfile(config):
        raise FileNotFoundError(f'config {config!r} not found')
    cfg = load_config(config, cfg_options)
    if not any(t.get('type') == 'PastTraversalNoise'
               for t in (cfg.test_dataloader.dataset.get('pipeline') or [])):
        raise KeyError(f'{config}: the test pipeline has no PastTraversalNoise step; '
                       'the ablations need an AsyncDepth config')
    cells = list(default_cells() if cells is None else cells)
    base = cfg
    default_n = _default_n(base)
    sig = _signature(checkpoint, base, max_samples, frame_stride)
    cell_dir = osp.join(out_dir, 'cells')
    os.makedirs(cell_dir, exist_ok=True)
    model, results = None, {}
    keys = list(dict.fromkeys(cell.key(default_n) for cell in cells))
    todo = {cell.key(default_n): cell for cell in cells}
    for key in tqdm(keys, desc='ablation cells', unit='cell', disable=not progress):
        path = osp.join(cell_dir, f'{key}.json')
        if osp.isfile(path):
            saved = load_metrics(path)
            if saved.get('signature') == sig:
                results[key] = saved['result']
                continue
        if model is None:
            model = load_model(base, checkpoint, device)
        res = evaluate_model(model, _cell_cfg(cfg, todo[key], seed),
                             osp.join(out_dir, 'eval', key), method=key,
                             max_samples=max_samples, frame_stride=frame_stride,
                             progress=progress)
        res.pop('curves', None)
        dump_atomic(dict(signature=sig, cell=asdict(todo[key]), result=res), path)
        results[key] = res
    rows = []
    for cell in cells:
        row = comparison_rows([(cell.labels(default_n), results[cell.key(default_n)])])[0]
        rows.append(dict(row, table=cell.table, cell=asdict(cell)))
    md = [f'# Test-time ablations of `{checkpoint}`', '',
          f'Config `{config}`; noise seed {seed}; '
          f'{"all" if max_samples is None else f"the first {max_samples}"} test samples, '
          f'frame stride {frame_stride}.', '']
    for table, names, title in (('traversals', ['# traversals'], 'Table III: N_max'),
                                ('noise', ['Trans.', 'Rot.'],
                                 'Table IV: localisation error (test time)')):
        sel = [r for r in rows if r['table'] == table]
        if sel:
            md += [f'## {title}', '', format_comparison(sel, names), '']
    md_path, json_path = osp.join(out_dir, 'ablation.md'), osp.join(out_dir, 'ablation.json')
    dump_atomic(dict(config=config, checkpoint=checkpoint, seed=seed, rows=rows), json_path)
    text = '\n'.join(md)
    atomic_write(md_path, lambda f: f.write(text.encode()))
    return dict(rows=rows, markdown=md_path, json=json_path)

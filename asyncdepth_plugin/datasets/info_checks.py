"""Checks of an info file against the dataset config that reads it.

``tools/create_data.py`` records in every info file's ``metainfo`` what it holds:
``dataset`` (``'lyft'`` or ``'ithaca365'``: the raw layout the file names and tables
follow, SynthTown's included), ``source`` (``'synthtown'`` or ``'real'``), ``cameras``
(the camera set of its frames), ``history`` and the split. The AsyncDepth datasets
(:mod:`.past_traversal_dataset`) call these checks when they load the file:

- :func:`check_info_dataset`: an info file of another dataset than the config's dataset
  class reads (Ithaca365 infos under ``LyftResplitDataset``) is refused, naming both;
- :func:`check_traversal_count`: a ``LoadPastTraversals`` step asking for more traversals
  than any sample holds is logged with the file's maximum (the extra slots are always
  masked);
- :func:`traversal_counts` / :func:`log_traversal_counts`: samples without any
  traversal (``--history past --min-traversals 0``) are counted and logged when the
  dataset is built, and :func:`traversal_summary` is the line ``tools/train.py`` /
  ``tools/test.py`` log at the end of the run;
- :func:`image_problems` / :func:`image_error`: an image of a sample that the pipeline
  could not load is told apart: missing (a wrong ``data_root`` / ``raw_prefix``, or the
  infos of another dataset) or present but not decodable (truncated, corrupt).
"""
import logging
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from mmengine.logging import print_log

__all__ = ['check_info_dataset', 'check_traversal_count', 'traversal_counts',
           'log_traversal_counts', 'traversal_summary', 'image_problems', 'image_error']

#: the transforms whose ``num_traversals`` is a count of traversals per sample
_TRAVERSAL_LOADERS = ('LoadPastTraversals', 'MapPastTraversals')


def check_info_dataset(expected: Optional[str], metainfo: dict, ann_file: str,
                       dataset_type: str) -> None:
    """Refuse an info file of another dataset than ``expected``.

    Args:
        expected (str, optional): The ``metainfo.dataset`` the dataset class reads (None:
            any).
        metainfo (dict): The info file's metainfo.
        ann_file (str): The info file (for the message).
        dataset_type (str): The dataset class's name (for the message).

    Raises:
        ValueError: naming the file, what it holds and what the config's dataset reads.
    """
    got = metainfo.get('dataset')
    if expected is None or got is None or got == expected:
        return
    cams = metainfo.get('cameras')
    held = f'{got} data (metainfo dataset={got!r}' + (f', cameras {list(cams)}' if cams
                                                       else '') + \
        (f', source {metainfo["source"]!r}' if metainfo.get('source') else '') + ')'
    raise ValueError(f'info file {ann_file} holds {held}, but the config\'s dataset '
                     f'{dataset_type} reads {expected} info files: give the {expected} '
                     f'info files (ann_file / data_root), or a config of the {got} dataset')


def check_traversal_count(pipeline: Optional[Sequence], counts: Dict[str, int],
                          ann_file: str) -> List[int]:
    """Log each traversal loader of ``pipeline`` whose ``num_traversals`` is above what
    the samples hold at most (``counts['most']``, :func:`traversal_counts`); returns
    those counts."""
    most, over = counts['most'], []
    for t in pipeline or []:
        if not isinstance(t, dict) or t.get('type') not in _TRAVERSAL_LOADERS:
            continue
        n = t.get('num_traversals')
        if isinstance(n, int) and n > most:
            over.append(n)
            print_log(f'{t["type"]} num_traversals={n} (shorthands num_traversals / '
                      f'test_num_traversals) is above the {most} past traversals the '
                      f'samples of {ann_file} hold at most: the slots beyond {most} are '
                      f'always empty (masked); give num_traversals={most} or less, or '
                      'make the infos with more traversals per sample (tools/create_data.py '
                      '--max-candidates, --offsets)', logger='current',
                      level=logging.WARNING)
    return over


def traversal_counts(data_list: Iterable[dict]) -> Dict[str, int]:
    """``samples``, ``without_traversals`` (samples whose ``past_traversals`` is empty)
    and ``most`` (the largest number of traversals of a sample)."""
    lens = [len(d.get('past_traversals') or []) for d in data_list]
    return dict(samples=len(lens), without_traversals=sum(n == 0 for n in lens),
                most=max(lens, default=0))


def log_traversal_counts(counts: Dict[str, int], metainfo: dict, ann_file: str,
                         test_mode: bool) -> None:
    """Log how many samples have no past traversal (when any has none)."""
    none = counts['without_traversals']
    if not none:
        return
    how = 'evaluated' if test_mode else 'trained on'
    print_log(f'{none} of {counts["samples"]} samples of {ann_file} have no past traversal '
              f'(history {metainfo.get("history", "any")!r}; tools/create_data.py '
              f'--min-traversals 0 keeps them): they are {how} with an empty, masked '
              'depth input', logger='current', level=logging.WARNING)


def image_problems(paths: Iterable[str]) -> List[Tuple[str, str]]:
    """``(path, 'missing' | 'corrupt')`` for each image file that is absent or does not
    decode."""
    import mmcv
    out = []
    for path in paths:
        try:
            with open(path, 'rb') as f:
                data = f.read()
        except FileNotFoundError:
            out.append((path, 'missing'))
            continue
        except OSError:
            out.append((path, 'corrupt'))
            continue
        try:
            ok = mmcv.imfrombytes(data) is not None
        except Exception:                   # noqa: BLE001 - any decoder failure
            ok = False
        if not ok:
            out.append((path, 'corrupt'))
    return out


def image_error(problems: List[Tuple[str, str]], idx: int, ann_file: str, metainfo: dict,
                data_prefix: Optional[dict], error: Exception) -> ValueError:
    """The error for the first of ``problems`` (:func:`image_problems`) of sample
    ``idx``."""
    path, why = problems[0]
    cause = f'{type(error).__name__}: {error}'
    if why == 'missing':
        img = (data_prefix or {}).get('img')
        return ValueError(
            f'image {path} not found (sample {int(idx)} of {ann_file}, an info file of '
            f'{metainfo.get("dataset", "unknown")} data; {len(problems)} image(s) of the '
            f'sample missing): the images are read below data_root + data_prefix.img '
            f'({img!r}); check data_root / raw_prefix, and that the info files are those '
            f'of this raw dataset ({cause})')
    return ValueError(f'image {path} cannot be decoded (a truncated or corrupt file; '
                      f'sample {int(idx)} of {ann_file}): replace the file, or make the '
                      f'dataset again ({cause})')


def traversal_summary(dataset, what: str) -> Optional[str]:
    """The summary line of a run's dataset (``what``: 'trained on', 'evaluated'): how
    many of its samples had no past traversal; None for a dataset without the counts
    (wrappers such as RepeatDataset are looked through)."""
    while dataset is not None and not hasattr(dataset, 'traversal_counts'):
        dataset = getattr(dataset, 'dataset', None)
    if dataset is None:
        return None
    c = dataset.traversal_counts
    return (f'{c["without_traversals"]} of {c["samples"]} samples {what} had no past '
            f'traversal ({dataset.ann_file}; at most {c["most"]} per sample)')

"""A reader of Ithaca365's nuScenes-style tables (``ROOT/v1.1/*.json``).

The official devkit is not on PyPI and its newest commit fails at construction, so the
project reads the tables itself. Only what the converters and the map builder need: the
tables, a token index, ``sample['data']`` (channel -> sample_data token) and
``sample['anns']``, poses and calibrations, and the Ithaca365 extras: ``location_token``
and ``bestpos`` on every sample_data, ``locations.json``.
"""
import json
import os.path as osp
from collections import defaultdict
from typing import List, Tuple

__all__ = ['Ithaca365Tables', 'ACCURATE_POS_TYPE', 'ITHACA_VERSION', 'ITHACA_POINT_COLUMNS',
           'ITHACA_HISTORY_SPLITS', 'IGNORED_HISTORY_DATES', 'ITHACA_OFFSETS',
           'PAPER_ITHACA_OFFSETS', 'default_offsets']

ACCURATE_POS_TYPE = 56  # bestpos.field.pos_type.type >= 56: accurate localisation
ITHACA_VERSION = 'v1.1'
ITHACA_POINT_COLUMNS = 4     # x, y, z, intensity
# the protocol: the splits a sample's past traversals may come from, per the sample's split
# (train history from train dates only, test history from any; 'all': split none)
ITHACA_HISTORY_SPLITS = {'train': ['train'], 'test': ['train', 'test'], 'all': ['all']}
# the devkit's ``ignored_history`` (Ithaca365 constructor, HEAD 7dbb151): drives never used
# as history "due to low lidar reflectance" (its list names 02-03-2022 twice)
IGNORED_HISTORY_DATES = ('02-03-2022', '11-29-2021', '12-02-2021', '12-03-2021', '12-19-2021b')
# the frame offsets of a traversal: the authors' configs (select_traversal_frames [0, 4, 8]
# of the devkit's 5 m steps) and the paper's text, SynthTown's default
ITHACA_OFFSETS = (0.0, 20.0, 40.0)
PAPER_ITHACA_OFFSETS = (0.0, 10.0, 20.0)
TABLES = ('attribute', 'calibrated_sensor', 'category', 'ego_pose', 'instance', 'log', 'map',
          'sample', 'sample_annotation', 'sample_data', 'scene', 'sensor', 'visibility',
          'locations')
OPTIONAL = ('object_ann', 'weather')


def default_offsets(source: str) -> Tuple[float, ...]:
    """The frame offsets a tree of ``source`` ('real' / 'synthtown') gets without
    ``offsets``: the authors' on the real dataset, the paper's on SynthTown (the index and
    the traversal map alike)."""
    return ITHACA_OFFSETS if source == 'real' else PAPER_ITHACA_OFFSETS


class Ithaca365Tables:
    """The tables of one Ithaca365 release folder.

    Args:
        dataroot (str): Dataset root; tables in ``dataroot/version``, file names of
            sample_data relative to ``dataroot``.
        version (str): Table folder name. Defaults to 'v1.1'.

    Raises:
        FileNotFoundError: naming a missing table file.
        ValueError: naming a table file that is not valid JSON.
    """

    def __init__(self, dataroot: str, version: str = ITHACA_VERSION) -> None:
        self.dataroot, self.version = dataroot, version
        self.table_dir = table_dir = osp.join(dataroot, version)
        if not osp.isdir(table_dir):
            raise FileNotFoundError(f'Ithaca365 table folder {table_dir!r} not found')
        self.tables = {}
        for name in TABLES + OPTIONAL:
            path = osp.join(table_dir, f'{name}.json')
            if not osp.isfile(path):
                if name in OPTIONAL:
                    self.tables[name] = []
                    continue
                raise FileNotFoundError(f'Ithaca365 table {path!r} not found')
            try:
                with open(path) as f:
                    self.tables[name] = json.load(f)
            except ValueError as e:
                raise ValueError(f'Ithaca365 table {path!r} is not valid JSON: {e}') from e
        self._index = {name: {row['token']: row for row in rows}
                       for name, rows in self.tables.items() if rows and 'token' in rows[0]}
        sensor_channel = {s['token']: s['channel'] for s in self.tables['sensor']}
        calib_channel = {c['token']: sensor_channel[c['sensor_token']]
                         for c in self.tables['calibrated_sensor']}
        for s in self.tables['sample']:
            s['data'], s['anns'] = {}, []
        for sd in self.tables['sample_data']:
            sd['channel'] = calib_channel[sd['calibrated_sensor_token']]
            if sd.get('is_key_frame', True):
                self.get('sample', sd['sample_token'])['data'][sd['channel']] = sd['token']
        for ann in self.tables['sample_annotation']:
            self.get('sample', ann['sample_token'])['anns'].append(ann['token'])
        cat = {c['token']: c['name'] for c in self.tables['category']}
        for ann in self.tables['sample_annotation']:
            ann['category_name'] = cat[self.get('instance', ann['instance_token'])
                                       ['category_token']]
        self._by_location = defaultdict(list)
        for sd in self.tables['sample_data']:
            if sd['channel'] == 'LIDAR_TOP' and sd.get('location_token'):
                self._by_location[sd['location_token']].append(sd['token'])

    def __getattr__(self, name):
        tables = self.__dict__.get('tables', {})
        if name in tables:
            return tables[name]
        raise AttributeError(name)

    def get(self, table: str, token: str) -> dict:
        """The row of ``table`` with ``token``; KeyError naming both if absent."""
        try:
            return self._index[table][token]
        except KeyError:
            raise KeyError(f'no {table} row with token {token!r} in '
                           f'{osp.join(self.dataroot, self.version)}') from None

    def lidar_of(self, sample: dict) -> dict:
        """The LIDAR_TOP sample_data row of a sample (sample tokens are not sd tokens)."""
        return self.get('sample_data', sample['data']['LIDAR_TOP'])

    @staticmethod
    def _bestpos(sample_data, key):
        """A field of the NovAtel ``bestpos`` record: flat keys, as the devkit reads them
        (``sd['bestpos']['field.pos_type.type']``)."""
        try:
            return sample_data['bestpos'][key]
        except (KeyError, TypeError):
            raise KeyError(f'sample_data {sample_data.get("token")}: no bestpos field {key!r} '
                           f'(has: {sorted(sample_data.get("bestpos") or {})})') from None

    @classmethod
    def is_accurate(cls, sample_data: dict) -> bool:
        """Whether the frame's localisation is accurate (bestpos pos_type >= 56)."""
        return cls._bestpos(sample_data, 'field.pos_type.type') >= ACCURATE_POS_TYPE

    @classmethod
    def hgt_stdev(cls, sample_data: dict) -> float:
        return float(cls._bestpos(sample_data, 'field.hgt_stdev'))

    def lidar_frames_at(self, location_token: str) -> List[str]:
        """LIDAR_TOP sample_data tokens of every drive's frame at a location."""
        return list(self._by_location.get(location_token, []))

"""Ithaca365Tables: the devkit's flat bestpos keys, and missing or broken tables named."""
import os
import os.path as osp

import pytest

from asyncdepth_plugin.datasets import Ithaca365Tables


def test_ithaca_bestpos_is_read_with_the_devkit_flat_keys():
    sd = {'token': 'sd1', 'bestpos': {'field.pos_type.type': 56, 'field.hgt_stdev': 0.02}}
    assert Ithaca365Tables.is_accurate(sd) and Ithaca365Tables.hgt_stdev(sd) == 0.02
    assert not Ithaca365Tables.is_accurate(dict(sd, bestpos={'field.pos_type.type': 16}))
    nested = {'token': 'sd2', 'bestpos': {'field': {'pos_type': {'type': 56}}}}
    with pytest.raises(KeyError, match="sample_data sd2: no bestpos field 'field.pos_type"):
        Ithaca365Tables.is_accurate(nested)


def test_ithaca_reader_names_missing_or_broken_tables(tmp_path, synthtown_ithaca):
    with pytest.raises(FileNotFoundError, match='v1.1'):
        Ithaca365Tables(str(tmp_path))
    os.makedirs(tmp_path / 'v1.1')
    with pytest.raises(FileNotFoundError, match='attribute.json'):
        Ithaca365Tables(str(tmp_path))
    src = osp.join(synthtown_ithaca[0], 'v1.1')
    for f in os.listdir(src):
        (tmp_path / 'v1.1' / f).write_bytes(open(osp.join(src, f), 'rb').read())
    (tmp_path / 'v1.1' / 'scene.json').write_text('{not json')
    with pytest.raises(ValueError, match='scene.json'):
        Ithaca365Tables(str(tmp_path))

"""load_lidar_bin: truncated files are padded, trimmed or refused, the file and the flag
named."""
import numpy as np
import pytest

from asyncdepth_plugin.datasets import load_lidar_bin
from asyncdepth_plugin.datasets.lidar_io import TruncatedLidarFileWarning


def test_a_truncated_file_error_names_the_flag_and_the_keyword(tmp_path):
    path = tmp_path / 'x.bin'
    np.arange(7, dtype=np.float32).tofile(path)
    with pytest.raises(ValueError, match=r"x\.bin.*--on-truncated pad.*on_truncated='pad'"):
        load_lidar_bin(str(path), 5, on_truncated='error')


def test_truncated_bin_warns_or_errors_with_the_file_named(tmp_path):
    path = tmp_path / 'host-a011_lidar1.bin'
    np.arange(5 * 3 + 2, dtype=np.float32).tofile(path)
    with pytest.warns(TruncatedLidarFileWarning, match='host-a011_lidar1.bin.*zero-padding'):
        pts = load_lidar_bin(str(path), 5)
    assert pts.shape == (4, 5) and pts[-1, 2:].tolist() == [0, 0, 0]
    with pytest.warns(TruncatedLidarFileWarning, match='dropping'):
        assert load_lidar_bin(str(path), 5, 'trim').shape == (3, 5)
    with pytest.raises(ValueError, match='host-a011_lidar1.bin'):
        load_lidar_bin(str(path), 5, 'error')

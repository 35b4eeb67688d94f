"""Building a traversal map: the temporaries a killed build left are deleted when the next
build starts, and a second build of the same map stops at once naming the first."""
import os
import os.path as osp
import shutil
import subprocess
import sys
import textwrap

import mmengine
import pytest
from conftest import REPO


def test_a_rebuild_deletes_the_temporaries_of_a_killed_build(lyft_map, prepared_lyft_past,
                                                             tmp_path):
    from asyncdepth_plugin.datasets.traversals import build_lyft_map
    raw, out, _ = prepared_lyft_past
    map_dir = str(tmp_path / 'map')
    shutil.copytree(lyft_map, map_dir)
    before = sorted(os.listdir(map_dir))
    orphans = [osp.join(map_dir, '.manifest.json.k2j4x9.tmp')]
    sub = [d for d in os.listdir(map_dir) if osp.isdir(osp.join(map_dir, d))]
    if sub:
        orphans.append(osp.join(map_dir, sub[0], '.tile.npz.zp8t5y.tmp'))
    for path in orphans:
        with open(path, 'wb') as f:
            f.write(b'\0' * 4096)                   # what a kill mid-write leaves
    scenes = mmengine.load(osp.join(out, 'lyft_infos_test.pkl'))['metainfo']['scenes']
    stats = build_lyft_map(raw, map_dir, scenes=scenes, progress=False)
    assert stats['appended'] == 0 and stats['skipped'] == len(scenes)
    assert not [p for p in orphans if osp.exists(p)]
    assert sorted(os.listdir(map_dir)) == before
    assert not osp.exists(map_dir + '.lock')


def test_a_second_build_of_the_same_map_stops_naming_the_first(prepared_lyft_past, tmp_path):
    from asyncdepth_plugin.datasets.traversals import build_lyft_map
    from asyncdepth_plugin.utils.output_claim import OutputBusyError
    raw = prepared_lyft_past[0]
    map_dir = str(tmp_path / 'map')
    holder = subprocess.Popen(
        [sys.executable, '-c', textwrap.dedent('''
            import sys, time
            from asyncdepth_plugin.utils.output_claim import claim_output
            claim_output(sys.argv[1], folders=[sys.argv[1]])
            print('held', flush=True)
            time.sleep(120)
        '''), map_dir], cwd=REPO, env=dict(os.environ, PYTHONPATH=REPO),
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        with pytest.raises(OutputBusyError, match=rf'pid {holder.pid} on '):
            build_lyft_map(raw, map_dir, progress=False)
        assert not osp.exists(map_dir)              # nothing written
    finally:
        holder.kill()
        holder.wait()


def test_a_new_ithaca365_map_takes_the_index_s_rules_of_its_source(tmp_path):
    """The authors' offsets on a real tree, the paper's on SynthTown (as create_data);
    the dates never used as history are not mapped from an info file's metainfo."""
    from asyncdepth_plugin.datasets.converters.ithaca365 import ITHACA_OFFSETS, PAPER_ITHACA_OFFSETS
    from asyncdepth_plugin.datasets.source_kind import write_synthtown_marker
    from asyncdepth_plugin.datasets.traversals import history_scenes
    from asyncdepth_plugin.datasets.traversals.build_map import _default_rules
    real, synth = tmp_path / 'real', tmp_path / 'synth'
    real.mkdir()
    synth.mkdir()
    write_synthtown_marker(str(synth), format='ithaca365')
    assert tuple(_default_rules('ithaca365', str(real))['offsets']) == ITHACA_OFFSETS
    assert tuple(_default_rules('ithaca365', str(synth))['offsets']) == PAPER_ITHACA_OFFSETS
    meta = dict(dataset='ithaca365', split='test', scenes=['d3'], train_dates=['d0', 'd1'],
                test_dates=['d3'], excluded_history_scenes=['d1'])
    kept = set(history_scenes(meta, 'infos.pkl'))
    assert 'd1' not in kept and 'd0' in kept
    assert set(history_scenes(dict(meta, excluded_history_scenes=[]), 'infos.pkl')) == \
        kept | {'d1'}

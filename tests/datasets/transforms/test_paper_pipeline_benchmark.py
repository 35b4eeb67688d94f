"""The paper-size pipeline benchmark's arithmetic and report (the figures themselves are
printed by tools/benchmark.py, not tested)."""
import pytest

from asyncdepth_plugin.benchmarks.paper_pipeline import (
    PAPER_SETUPS,
    estimated_step_ms,
    paper_pipeline_report,
    workers_needed,
)


def test_workers_hide_the_loading_of_a_batch_behind_one_step():
    assert workers_needed(100.0, 2, 400.0) == 1          # 200 ms of loading per 400 ms step
    assert workers_needed(300.0, 2, 400.0) == 2          # 600 ms: two workers in turn
    assert workers_needed(1000.0, 4, 850.0) == 5
    assert workers_needed(0.0, 2, 400.0) == 1            # a loader needs one worker anyway
    with pytest.raises(ValueError, match='step_ms'):
        workers_needed(10.0, 2, 0.0)
    assert estimated_step_ms('lss') == pytest.approx(3 * 70.78 * 2)
    assert PAPER_SETUPS['fcos3d']['samples_per_gpu'] == 4


def _variant(ms):
    return dict(ms=ms, ms_min=ms - 5, idle_mb=600.0, peak_mb=700.0, packed_mb=20.0,
                images=(6, 3, 384, 800), depth=(6, 5, 384, 800), samples=8)


def test_the_report_gives_the_workers_per_gpu_at_each_step_time():
    results = dict(lss=dict(jpeg_kb=240.0, decode=_variant(900.0), cached=_variant(400.0)))
    lines = paper_pipeline_report(results, step_ms=[425.0, 1800.0])
    text = '\n'.join(lines)
    assert '900.0 ms per sample' in text and '400.0 ms per sample' in text
    assert '+100 MB' in text and '80 MB of shared memory' in text    # 2 x 2 x 20 MB
    assert 'step 425 ms (2 samples per GPU): 5 worker(s) per GPU' in text   # 1800 / 425
    assert 'step 1800 ms (2 samples per GPU): 1 worker(s) per GPU' in text
    assert '= 20 CPU cores' in text                                   # 5 x 4 GPUs
    default = '\n'.join(paper_pipeline_report(results))
    assert f'step {estimated_step_ms("lss"):.0f} ms' in default

"""The report's plots: drawn from the committed results, complete PNGs, and errors that
name the results file and the key when a figure is missing or malformed."""
import json
import os
import os.path as osp
import shutil

import matplotlib.figure
import pytest
from conftest import REPO
from PIL import Image

from projects.synthtown_study.synthtown_study import report_plots
from projects.synthtown_study.synthtown_study.report_plots import ResultsError, main, make_plots

RESULTS = osp.join(REPO, 'projects', 'synthtown_study', 'results')
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
PLOTS = {'gain_by_range_fcos3d.png', 'gain_by_range_lift-splat.png', 'nmax.png',
         'localisation_noise.png', 'depth_branches_latency.png', 'history.png',
         'traversal_dropout.png'}


def _results_copy(tmp_path, name=None, edit=None):
    """A copy of the committed results, with ``edit(data)`` applied to file ``name``."""
    out = tmp_path / 'results'
    shutil.copytree(RESULTS, out)
    if name is not None:
        path = out / name
        data = json.loads(path.read_text())
        edit(data)
        path.write_text(json.dumps(data))
    return str(out)


def test_plots_from_committed_results_are_valid_pngs(tmp_path):
    out = tmp_path / 'figures'
    written = make_plots(RESULTS, str(out))
    assert {osp.basename(p) for p in written} == PLOTS
    assert set(os.listdir(out)) == PLOTS            # no temporary file left behind
    for name in PLOTS:
        path = out / name
        assert path.read_bytes()[:8] == PNG_SIGNATURE
        with Image.open(path) as im:
            im.verify()
        with Image.open(path) as im:
            assert im.format == 'PNG'
            assert im.size[0] > 300 and im.size[1] > 200


def test_the_report_embeds_every_committed_plot():
    """The report embeds every plot the tool makes, and the PNGs are committed."""
    figures = osp.join(REPO, 'projects', 'synthtown_study', 'figures')
    report = open(osp.join(REPO, 'projects', 'synthtown_study', 'report.md')).read()
    for name in PLOTS:
        assert osp.isfile(osp.join(figures, name)), name
        assert f'](figures/{name})' in report, name


def _drop(path):
    def edit(data):
        node = data
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]
    return edit


@pytest.mark.parametrize('name, path, key', [
    ('detector_comparisons.json', ['comparisons', 1, 'asyncdepth', 'car_30_50'],
     'comparisons[1].asyncdepth.car_30_50'),
    ('detector_comparisons.json', ['comparisons', 0, 'command'], 'comparisons[0].command'),
    ('nmax.json', ['curves', 2, 'points', 1, 'n_max'], 'curves[2].points[1].n_max'),
    ('localisation_noise.json', ['curves', 0, 'setting'], 'curves[0].setting'),
    ('depth_branches.json', ['groups', 0, 'branches', 3, 'latency_overhead_pct', '384x800'],
     'groups[0].branches[3].latency_overhead_pct.384x800'),
    ('depth_branches.json', ['groups'], 'groups'),
    ('history.json', ['settings', 0, 'past', 'asyncdepth', 'car_30_50'],
     'settings[0].past.asyncdepth.car_30_50'),
    ('traversal_dropout.json', ['settings', 0, 'models', 0, 'n_max', 0, 'mAP'],
     'settings[0].models[0].n_max[0].mAP'),
])
def test_a_missing_key_names_the_file_and_the_key(tmp_path, name, path, key):
    results = _results_copy(tmp_path, name, _drop(path))
    with pytest.raises(ResultsError) as e:
        make_plots(results, str(tmp_path / 'figures'))
    msg = str(e.value)
    assert osp.join(results, name) in msg
    assert f"missing key '{key}'" in msg


def test_a_malformed_value_names_the_file_and_the_key(tmp_path):
    def edit(data):
        data['curves'][1]['points'][0]['mAP'] = '7.3'     # a string, not a number
    results = _results_copy(tmp_path, 'localisation_noise.json', edit)
    with pytest.raises(ResultsError, match=r"localisation_noise\.json: key "
                       r"'curves\[1\]\.points\[0\]\.mAP' must be a number, got '7\.3'"):
        report_plots.plot_localisation_noise(results, str(tmp_path / 'figures'))


def test_a_model_without_a_baseline_bucket_is_named(tmp_path):
    """Every model's bars stand beside the baseline's on the same buckets."""
    def edit(data):
        data['settings'][0]['models'][-1]['buckets'].pop(0)
    results = _results_copy(tmp_path, 'traversal_dropout.json', edit)
    with pytest.raises(ResultsError, match=r"traversal_dropout\.json: settings\[0\]\.models"
                       r"\[\d\]\.buckets lacks the buckets \['0'\] of the baseline"):
        report_plots.plot_traversal_dropout(results, str(tmp_path / 'figures'))


def test_main_reports_a_missing_file_and_exits_2(tmp_path, capsys):
    results = _results_copy(tmp_path)
    os.remove(osp.join(results, 'nmax.json'))
    assert main(['--results', results, '--out', str(tmp_path / 'figures')]) == 2
    err = capsys.readouterr().err
    assert osp.join(results, 'nmax.json') in err and 'not found' in err


def test_a_failed_write_keeps_the_previous_png(tmp_path, monkeypatch):
    out = tmp_path / 'figures'
    make_plots(RESULTS, str(out))
    before = (out / 'nmax.png').read_bytes()

    def broken_savefig(self, fname, **kwargs):
        fname.write(b'\x89PNG partial')
        raise OSError('disk full')
    monkeypatch.setattr(matplotlib.figure.Figure, 'savefig', broken_savefig)
    with pytest.raises(OSError, match='disk full'):
        report_plots.plot_nmax(RESULTS, str(out))
    assert (out / 'nmax.png').read_bytes() == before
    assert set(os.listdir(out)) == PLOTS


def test_a_model_keeps_its_colour_in_every_setting_row(tmp_path, monkeypatch):
    """The dropout 0.15 model is third in one setting and second in the other: its line
    and its bars have one colour in both rows, and no two models share one."""
    import matplotlib.axes
    seen = {}
    real_plot, real_bar = matplotlib.axes.Axes.plot, matplotlib.axes.Axes.bar

    def record(kind, real):
        def wrapped(self, *args, **kwargs):
            if kwargs.get('label') and kwargs['label'] != 'baseline':
                seen.setdefault((kind, kwargs['label']), set()).add(kwargs['color'])
            return real(self, *args, **kwargs)
        return wrapped

    monkeypatch.setattr(matplotlib.axes.Axes, 'plot', record('line', real_plot))
    monkeypatch.setattr(matplotlib.axes.Axes, 'bar', record('bar', real_bar))

    def edit(data):
        first = data['settings'][0]
        second = json.loads(json.dumps(first))
        second['id'], second['label'] = 'other', 'another setting'
        second['models'] = [m for m in second['models']
                            if m['traversal_dropout'] in (0.0, 0.15)]
        data['settings'] = [first, second]
    results = _results_copy(tmp_path, 'traversal_dropout.json', edit)
    report_plots.plot_traversal_dropout(results, str(tmp_path / 'figures'))
    labels = {label for _, label in seen}
    assert 'AsyncDepth, traversal dropout 0.15' in labels and len(labels) >= 3
    colour = {}
    for (kind, label), colours in seen.items():
        assert len(colours) == 1, (kind, label, colours)
        colour.setdefault(label, set()).update(colours)
    assert all(len(c) == 1 for c in colour.values())
    assert len({next(iter(c)) for c in colour.values()}) == len(colour)
    assert report_plots.model_colours([['a', 'b', 'c'], ['a', 'c']]) == {
        'a': 'C0', 'b': 'C1', 'c': 'C2'}

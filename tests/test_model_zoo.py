"""The model zoo, as mmdet3d has it: a README.md and a metafile.yml in every config
folder, and model-index.yml importing the library's metafiles (``mim search
asyncdepth_plugin`` and mmengine's ``asyncdepth_plugin::`` lookups read it).

Without openmim (the usual case here) the files are parsed with yaml: every imported
metafile exists, every ``Config:`` exists, every config of a folder (``_base_/`` aside)
is in its folder's metafile exactly once, every ``In Collection`` names a collection,
every README named exists; the entries have the fields that ``mim search`` reads.
"""
import collections
import glob
import numbers
import os.path as osp
import re

import pytest
import yaml
from conftest import REPO

# configs/<folder>/ holds configs of one kind; a project's configs/ is one folder with
# subfolders (fcos3d/, asyncdepth/, lss/) and one metafile
LIBRARY_FOLDERS = sorted(
    osp.relpath(d, REPO) for d in glob.glob(osp.join(REPO, 'configs', '*'))
    if osp.isdir(d) and osp.basename(d) != '_base_' and glob.glob(osp.join(d, '*.py')))
PROJECT_FOLDERS = sorted(osp.relpath(d, REPO)
                         for d in glob.glob(osp.join(REPO, 'projects', '*', 'configs'))
                         if osp.isdir(d))
FOLDERS = LIBRARY_FOLDERS + PROJECT_FOLDERS
TASK = '3D Object Detection'
ARXIV = re.compile(r'^https://arxiv\.org/abs/\d{4}\.\d{4,5}$')
LINK = re.compile(r'\]\(([^)\s#]+)(?:#[^)\s]*)?\)')


def load(path):
    with open(osp.join(REPO, path)) as f:
        return yaml.safe_load(f)


def configs_in(folder):
    """The config files of a folder and its subfolders, ``_base_/`` left out."""
    return sorted(osp.relpath(p, REPO)
                  for p in glob.glob(osp.join(REPO, folder, '**', '*.py'), recursive=True)
                  if '_base_' not in osp.relpath(p, REPO).split(osp.sep))


def metafile(folder):
    return osp.join(folder, 'metafile.yml')


def imports():
    return load('model-index.yml')['Import']


def all_metafiles():
    return [metafile(f) for f in FOLDERS]


def models(meta):
    return load(meta).get('Models') or []


def test_the_config_folders_are_found():
    assert {'configs/fcos3d', 'configs/lss', 'configs/asyncdepth', 'configs/smoke',
            'configs/pgd'} <= set(LIBRARY_FOLDERS)
    assert 'projects/synthtown_study/configs' in PROJECT_FOLDERS


@pytest.mark.parametrize('folder', FOLDERS)
def test_every_config_folder_has_a_readme_and_a_metafile(folder):
    for name in ('README.md', 'metafile.yml'):
        assert osp.isfile(osp.join(REPO, folder, name)), osp.join(folder, name)


def test_model_index_imports_every_library_metafile_and_they_exist():
    imported = imports()
    assert len(imported) == len(set(imported)), imported
    for path in imported:
        assert osp.isfile(osp.join(REPO, path)), path
    assert sorted(imported) == sorted(metafile(f) for f in LIBRARY_FOLDERS)


def test_imports_resolve_inside_the_shipped_mim_folder():
    """mmengine and mim read each import relative to <package>/.mim/, which ships
    configs/ only (setup.py): a project's metafile there would fail every
    ``asyncdepth_plugin::`` lookup, so projects stay out, as in mmdet3d."""
    for path in imports():
        assert path.startswith('configs/'), path
    for folder in PROJECT_FOLDERS:
        assert metafile(folder) not in imports()
    mim = osp.join(REPO, 'asyncdepth_plugin', '.mim')
    if not osp.isdir(mim):
        pytest.skip('no .mim/ (the package is not installed from this checkout)')
    assert osp.isfile(osp.join(mim, 'model-index.yml'))
    assert load(osp.join(mim, 'model-index.yml')) == load('model-index.yml')
    for path in imports():
        assert osp.isfile(osp.join(mim, path)), path


@pytest.mark.parametrize('folder', FOLDERS)
def test_a_folder_s_metafile_lists_each_of_its_configs_once(folder):
    listed = [m.get('Config') for m in models(metafile(folder))]
    assert None not in listed, f'a model of {metafile(folder)} has no Config'
    for config in listed:
        assert osp.isfile(osp.join(REPO, config)), config
    counts = collections.Counter(listed)
    assert sorted(c for c, n in counts.items() if n > 1) == [], 'listed twice'
    assert sorted(counts) == configs_in(folder)


@pytest.mark.parametrize('meta', all_metafiles())
def test_in_collection_names_a_collection_defined_there(meta):
    data = load(meta)
    names = [c['Name'] for c in data.get('Collections') or []]
    assert names and len(names) == len(set(names)), names
    for model in models(meta):
        assert model.get('In Collection') in names, (model.get('Name'), names)


@pytest.mark.parametrize('meta', all_metafiles())
def test_collections_name_the_paper_the_readme_and_the_code(meta):
    for col in load(meta)['Collections']:
        md = col['Metadata']
        for key in ('Training Data', 'Training Techniques', 'Architecture'):
            assert md.get(key), (col['Name'], key)
        assert ARXIV.match(col['Paper']['URL']), col['Paper']
        assert col['Paper']['Title'] == 'Better Monocular 3D Detectors with LiDAR from the Past'
        assert col['README'] == osp.join(osp.dirname(meta), 'README.md')
        code = col['Code']['URL']
        assert code.startswith('https://') or osp.isfile(osp.join(REPO, code)), code


@pytest.mark.parametrize('meta', all_metafiles())
def test_every_readme_named_exists(meta):
    data = load(meta)
    named = [c.get('README') for c in data['Collections']] + [
        m.get('README') for m in models(meta)]
    for readme in filter(None, named):
        assert osp.isfile(osp.join(REPO, readme)), readme


@pytest.mark.parametrize('meta', all_metafiles())
def test_models_have_the_fields_mim_search_reads(meta):
    """Name (the config's file name), Results as a list (``mim search`` iterates it; empty
    where nothing was measured), each result a task, a dataset and numeric metrics; no
    ``Weights``: the checkpoints are not released."""
    for model in models(meta):
        name = model['Name']
        assert name == osp.splitext(osp.basename(model['Config']))[0], name
        assert isinstance(model.get('Metadata'), dict), name
        assert 'Weights' not in model, f'{name}: checkpoints are not released'
        assert isinstance(model.get('Results'), list), name
        for result in model['Results']:
            assert result['Task'] == TASK, name
            assert isinstance(result['Dataset'], str) and result['Dataset'], name
            metrics = result['Metrics']
            assert isinstance(metrics, dict) and 'mAP' in metrics, name
            for key, value in metrics.items():
                assert isinstance(value, numbers.Real) and not isinstance(value, bool), \
                    (name, key, value)


def test_model_names_are_unique():
    names = [m['Name'] for meta in all_metafiles() for m in models(meta)]
    assert sorted(n for n, c in collections.Counter(names).items() if c > 1) == []


@pytest.mark.parametrize('meta', [m for m in all_metafiles() if not m.startswith('projects/')])
def test_paper_figures_are_marked_as_the_paper_s(meta):
    """Real-data figures in the library's metafiles are the paper's, never measured here;
    SynthTown figures are in the project's metafile."""
    for model in models(meta):
        for result in model['Results']:
            assert 'SynthTown' not in result['Dataset'], model['Name']
            assert model['Metadata']['Results Source'].startswith('paper'), model['Name']


@pytest.mark.parametrize('folder', FOLDERS)
def test_a_readme_s_relative_links_exist(folder):
    readme = osp.join(REPO, folder, 'README.md')
    with open(readme) as f:
        text = f.read()
    assert 'not released' in text
    for target in LINK.findall(text):
        if '://' in target:
            continue
        assert osp.exists(osp.normpath(osp.join(osp.dirname(readme), target))), target


def test_mim_search_finds_the_models():
    pytest.importorskip('mim')
    from mim.commands.search import get_model_info

    found = get_model_info('asyncdepth_plugin', to_dict=True)
    expected = {m['Name'] for meta in imports() for m in models(meta)}
    assert expected <= set(found), sorted(expected - set(found))

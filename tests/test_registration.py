"""Importing the plugin, directly or through custom_imports, registers its components."""
import json
import os.path as osp
import textwrap

from conftest import run_python


def test_custom_imports_make_plugin_names_resolvable(tmp_path):
    cfg = tmp_path / 'cfg.py'
    cfg.write_text("custom_imports = dict(imports=['asyncdepth_plugin'], "
                   "allow_failed_imports=False)\n")
    script = textwrap.dedent(f"""
        import json, sys
        from mmdet3d.registry import DATASETS
        from mmengine.registry import MODEL_WRAPPERS
        before = [DATASETS.get('RandomMono3DDataset') is not None,
                  MODEL_WRAPPERS.get('AnyDeviceDistributedDataParallel') is not None]
        assert 'asyncdepth_plugin' not in sys.modules
        from mmengine.config import Config
        Config.fromfile({str(cfg)!r})
        import asyncdepth_plugin
        names = asyncdepth_plugin.registered_components()
        resolved = {{reg: [n for n in ns if asyncdepth_plugin.registry_utils._registries()[reg]
                         .get(n) is not None] for reg, ns in names.items()}}
        print(json.dumps(dict(before=before, names=names, resolved=resolved)))
    """)
    out = json.loads(run_python(['-c', script], timeout=120).stdout.strip().splitlines()[-1])
    assert out['before'] == [False, False]
    assert 'RandomMono3DDataset' in out['names']['DATASETS']
    assert 'AnyDeviceDistributedDataParallel' in out['names']['MODEL_WRAPPERS']
    assert out['resolved'] == out['names']


def test_list_components_tool(repo_root):
    out = run_python(['tools/list_components.py', '--json'], timeout=120).stdout
    names = json.loads(out)
    assert 'RandomMono3DDataset' in names['DATASETS']


def test_configs_inherit_through_the_package_scope(tmp_path):
    """``asyncdepth_plugin::`` bases resolve to the shipped .mim/configs (editable or not)."""
    from mmengine.config import Config

    import asyncdepth_plugin  # noqa: F401
    cfg = tmp_path / 'child.py'
    cfg.write_text("_base_ = ['asyncdepth_plugin::smoke/"
                   "fcos3d_r18_fpn_head-gn_1xb2-20it_random-mono3d.py']\n"
                   "model = dict(bbox_head=dict(num_classes=5))\n")
    loaded = Config.fromfile(str(cfg))
    assert loaded.model.backbone.depth == 18
    assert loaded.model.bbox_head.num_classes == 5
    assert loaded.train_dataloader.dataset.type == 'RandomMono3DDataset'
    # mmengine tags the inherited type dicts with the package's scope: they must build
    assert loaded.train_dataloader.dataset._scope_ == 'asyncdepth_plugin'
    from mmdet3d.registry import DATASETS, MODELS
    from mmengine.registry import init_default_scope
    init_default_scope('mmdet3d')
    model = MODELS.build(loaded.model)
    assert type(model).__name__ == 'FCOSMono3D' and model.bbox_head.num_classes == 5
    dataset = DATASETS.build(loaded.train_dataloader.dataset)
    assert type(dataset).__name__ == 'RandomMono3DDataset' and len(dataset) > 0
    assert dataset[0]['inputs']['img'].shape[0] == 3      # its pipeline built and ran


def test_a_child_config_trains_with_our_train_py_and_mmdet3d_s(tmp_path, repo_root):
    """One iteration from a child config: ``asyncdepth_plugin::`` bases with the plugin's
    tools/train.py, path bases with mmdet3d's own (which reads the config before any
    plugin is imported, so mmengine cannot resolve ``asyncdepth_plugin::`` there)."""
    import mmdet3d
    smoke = 'smoke/fcos3d_r18_fpn_head-gn_1xb2-20it_random-mono3d.py'
    mmdet3d_train = osp.join(osp.dirname(mmdet3d.__file__), '.mim', 'tools', 'train.py')
    for name, base, train in (
            ('scope', f'asyncdepth_plugin::{smoke}', 'tools/train.py'),
            ('path', osp.join(repo_root, 'configs', smoke), mmdet3d_train)):
        cfg = tmp_path / f'{name}.py'
        cfg.write_text(f"_base_ = [{base!r}]\ntrain_cfg = dict(max_iters=1, val_interval=10)\n")
        run_python([train, str(cfg), '--work-dir', str(tmp_path / name)], timeout=300)
        assert (tmp_path / name / 'iter_1.pth').is_file()

"""PackAsyncDepthInputs packs the frame token that the metric matches predictions by."""
import os.path as osp

import mmengine
from mmdet3d.registry import DATASETS
from mmengine.registry import init_default_scope

import asyncdepth_plugin  # noqa: F401


def test_the_frame_token_is_packed_for_the_metric(prepared_lyft):
    raw, out, _ = prepared_lyft
    init_default_scope('mmdet3d')
    ds = DATASETS.build(dict(type='LyftResplitDataset', data_root=osp.join(raw, 'v1.01-train'),
                             ann_file=osp.join(out, 'lyft_infos_test.pkl'),
                             load_type='mv_image_based', test_mode=True,
                             pipeline=[dict(type='LoadImageFromFileMono3D'),
                                       dict(type='PackAsyncDepthInputs', keys=['img'])]))
    frame = mmengine.load(ds.ann_file)['data_list'][0]
    assert ds[0]['data_samples'].metainfo['token'] == frame['token']

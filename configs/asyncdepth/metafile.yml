# AsyncDepth: each config is its baseline (configs/fcos3d/, configs/lss/, configs/smoke/,
# configs/pgd/, the same file name with -asyncdepth) + the depth branch on the past
# traversals' depth maps, and the stock mmdet3d SMOKE (KITTI) with the branch. Checkpoints are not released: no model has
# `Weights`. Results marked `Results Source: paper` are the paper's figures, not measured
# with this code; the SynthTown configs were measured through the study configs that
# inherit them (projects/synthtown_study/configs/metafile.yml). `Results: []`: not
# trained here.
Collections:
  - Name: AsyncDepth
    Metadata:
      Training Data:
        - Lyft L5 (geographic re-split)
        - Ithaca365
        - SynthTown
      Training Techniques:
        - SGD
        - AdamW
      Architecture:
        - AsyncDepthFCOSMono3D
        - AsyncDepthLSSDetector
        - AsyncDepthSMOKEMono3D
        - PGDHead
        - DepthFeaturizer
        - FusionConcat
        - ResNet
        - FPN
    Paper:
      URL: https://arxiv.org/abs/2404.05139
      Title: 'Better Monocular 3D Detectors with LiDAR from the Past'
    README: configs/asyncdepth/README.md
    Code:
      URL: asyncdepth_plugin/models/detectors.py
      Version: v0.1.0

Models:
  - Name: fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d.py
    Metadata:
      Training Data: Lyft L5 (geographic re-split)
      Training Resources: 4 GPUs x 4 images
      Epochs: 20
      Baseline: configs/fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d.py
      Stage: 1 of 2 (depth weight 0.2); the paper reports the fine-tuned stage 2
    Results: []

  - Name: fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d_finetune
    In Collection: AsyncDepth
    Config: configs/asyncdepth/fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d_finetune.py
    Metadata:
      Training Data: Lyft L5 (geographic re-split)
      Training Resources: 4 GPUs x 4 images
      Epochs: 20
      Baseline: configs/fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d_finetune.py
      Stage: 2 of 2 (every code weight 1, lr 0.001, from stage 1)
      Results Source: paper, Table I (mAP, AP) and its Lyft DS table; not measured with this code
    Results:
      - Task: 3D Object Detection
        Dataset: Lyft L5 (geographic re-split)
        Metrics:
          mAP: 16.0
          Car AP 0-30 m: 48.3
          Car AP 30-50 m: 24.5
          Car AP 0-50 m: 38.8
          Pedestrian AP 0-50 m: 15.8
          DS: 0.272

  - Name: fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d.py
    Metadata:
      Training Data: Ithaca365
      Training Resources: 4 GPUs x 4 images
      Epochs: 20
      Baseline: configs/fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d.py
      Stage: 1 of 2 (depth weight 0.2); the paper reports the fine-tuned stage 2
    Results: []

  - Name: fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d_finetune
    In Collection: AsyncDepth
    Config: configs/asyncdepth/fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d_finetune.py
    Metadata:
      Training Data: Ithaca365
      Training Resources: 4 GPUs x 4 images
      Epochs: 20
      Baseline: configs/fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d_finetune.py
      Stage: 2 of 2 (every code weight 1, lr 0.001, from stage 1)
      Results Source: paper, Table II (mAP, AP) and its Ithaca365 DS table; not measured with this code
    Results:
      - Task: 3D Object Detection
        Dataset: Ithaca365
        Metrics:
          mAP: 29.2
          Car AP 0-30 m: 51.7
          Car AP 30-50 m: 29.6
          Car AP 0-50 m: 42.2
          Pedestrian AP 0-50 m: 16.2
          DS: 0.377

  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Training Resources: 1 process x 4 images (CPU-sized)
      Iterations: 3000
      Baseline: configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py
      Results Source: measured through the SynthTown study's configs that inherit it
    Results: []

  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-ithaca365-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-ithaca365-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Training Resources: 1 process x 4 images (CPU-sized)
      Iterations: 3000
      Baseline: configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-ithaca365-mono3d.py
      Results Source: measured through the SynthTown study's configs that inherit it
    Results: []

  - Name: lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit
    In Collection: AsyncDepth
    Config: configs/asyncdepth/lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit.py
    Metadata:
      Training Data: Lyft L5 (geographic re-split)
      Training Resources: 4 GPUs x 2 samples (6 cameras each)
      Epochs: 20
      Baseline: configs/lss/lss_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit.py
      Results Source: paper, Table I (mAP, AP) and its Lyft DS table; not measured with this code
    Results:
      - Task: 3D Object Detection
        Dataset: Lyft L5 (geographic re-split)
        Metrics:
          mAP: 25.4
          Car AP 0-30 m: 66.7
          Car AP 30-50 m: 27.0
          Car AP 0-50 m: 52.2
          Pedestrian AP 0-50 m: 23.8
          DS: 0.327

  - Name: lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365
    In Collection: AsyncDepth
    Config: configs/asyncdepth/lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365.py
    Metadata:
      Training Data: Ithaca365
      Training Resources: 4 GPUs x 2 samples (2 cameras each)
      Epochs: 20
      Baseline: configs/lss/lss_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365.py
      Results Source: paper, Table II (mAP, AP) and its Ithaca365 DS table; not measured with this code
    Results:
      - Task: 3D Object Detection
        Dataset: Ithaca365
        Metrics:
          mAP: 42.9
          Car AP 0-30 m: 70.2
          Car AP 30-50 m: 38.2
          Car AP 0-50 m: 58.3
          Pedestrian AP 0-50 m: 27.5
          DS: 0.423

  - Name: lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft
    In Collection: AsyncDepth
    Config: configs/asyncdepth/lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Training Resources: 1 process x 2 samples (6 cameras each, CPU-sized)
      Iterations: 3000
      Baseline: configs/lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft.py
      Results Source: not trained on the Lyft layout
    Results: []

  - Name: lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-ithaca365
    In Collection: AsyncDepth
    Config: configs/asyncdepth/lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-ithaca365.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Training Resources: 1 process x 2 samples (2 cameras each, CPU-sized)
      Iterations: 3000
      Baseline: configs/lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-ithaca365.py
      Results Source: measured at 2000 iterations through the SynthTown study's config that inherits it
    Results: []

  - Name: smoke-asyncdepth_dla34_dlaneck_gn-all_kitti-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/smoke-asyncdepth_dla34_dlaneck_gn-all_kitti-mono3d.py
    Metadata:
      Training Data: KITTI (SMOKE's pipelines; past-traversal steps to be added for data that has them)
      Baseline: mmdet3d::smoke/smoke_dla34_dlaneck_gn-all_4xb8-6x_kitti-mono3d.py
      Purpose: the depth branch on a third stock detector, by config alone; not trained
    Results: []

  - Name: smoke-asyncdepth_dla34_dlaneck_gn-all_1xb4-3000it_synthtown-lyft-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/smoke-asyncdepth_dla34_dlaneck_gn-all_1xb4-3000it_synthtown-lyft-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Training Resources: 1 process x 4 images (CPU-sized)
      Iterations: 3000
      Baseline: configs/smoke/smoke_dla34_dlaneck_gn-all_1xb4-3000it_synthtown-lyft-mono3d.py
      Purpose: the depth branch in stock SMOKE on data with past traversals (rendered after AffineResize); trained and evaluated for 2 iterations in tests/models/test_smoke_reuse.py
    Results: []

  - Name: pgd-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d
    In Collection: AsyncDepth
    Config: configs/asyncdepth/pgd-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Training Resources: 1 process x 4 images (CPU-sized)
      Iterations: 3000
      Baseline: configs/pgd/pgd_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py
      Purpose: the depth branch in stock PGD (AsyncDepthFCOSMono3D with PGDHead), by config alone; trained and evaluated for 2 iterations in tests/models/test_pgd_reuse.py
    Results: []

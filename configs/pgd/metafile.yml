# PGD baselines of AsyncDepth's reuse in another stock mmdet3d detector (mmdet3d's PGD:
# FCOSMono3D with PGDHead, no AsyncDepth key). Checkpoints are not released: no model has
# `Weights`. `Results: []`: not trained here beyond the test suite's two iterations.
Collections:
  - Name: PGD
    Metadata:
      Training Data:
        - SynthTown
      Training Techniques:
        - AdamW
      Architecture:
        - FCOSMono3D
        - PGDHead
        - ResNet
        - FPN
    Paper:
      URL: https://arxiv.org/abs/2404.05139
      Title: 'Better Monocular 3D Detectors with LiDAR from the Past'
    README: configs/pgd/README.md
    Code:
      URL: https://github.com/open-mmlab/mmdetection3d/blob/v1.4.0/mmdet3d/models/dense_heads/pgd_head.py
      Version: v1.4.0

Models:
  - Name: pgd_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d
    In Collection: PGD
    Config: configs/pgd/pgd_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Training Resources: 1 process x 4 images (CPU-sized)
      Iterations: 3000
      Purpose: the baseline of the PGD + AsyncDepth pair; trained and evaluated for 2 iterations in tests/models/test_pgd_reuse.py
    Results: []

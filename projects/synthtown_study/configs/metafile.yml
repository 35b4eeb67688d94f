# The SynthTown study's runs (projects/synthtown_study/report.md): each config is a
# library config of configs/ with the data and schedule settings of one run. Every result
# here was measured with this code on a 2-core CPU machine, with the paper's metric (AP in
# %, mAP over cars and pedestrians on 0-50 m, DS); one training seed per row unless the
# dataset says "training seed 1". Checkpoints are not released: no model has `Weights`.
# mmdet3d keeps projects out of its root model-index.yml; so does this repository (the
# package's .mim/ ships configs/ only), so `mim search` lists the library's models only.
Collections:
  - Name: SynthTown study
    Metadata:
      Training Data:
        - SynthTown (Lyft layout)
        - SynthTown (Ithaca365 layout)
      Training Techniques:
        - AdamW
      Training Resources: 2 CPU cores
      Architecture:
        - FCOSMono3D
        - AsyncDepthFCOSMono3D
        - DepthSupervisedFCOSMono3D
        - LSSDetector
        - AsyncDepthLSSDetector
        - CompactDepthFeaturizer
        - DownsampleAverage
        - FusionConcat
        - ResNet
        - FPN
    Paper:
      URL: https://arxiv.org/abs/2404.05139
      Title: 'Better Monocular 3D Detectors with LiDAR from the Past'
    README: projects/synthtown_study/configs/README.md
    Code:
      URL: projects/synthtown_study/synthtown_study/study.py
      Version: v0.1.0

Models:
  # ---- FCOS3D baselines (projects/synthtown_study/configs/fcos3d/)
  - Name: fcos3d_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 1600
      Batch Size: 4
      Report: C1 (make demo), C17 (past-only test history), C18 (rerun with two training seeds)
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 3.95
          Car AP 0-30 m: 16.18
          Car AP 30-50 m: 2.19
          Car AP 0-50 m: 7.69
          Pedestrian AP 0-50 m: 0.21
          DS: 0.133
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0, past-only test history
        Metrics:
          mAP: 4.05
          Car AP 0-30 m: 15.96
          Car AP 30-50 m: 2.48
          Car AP 0-50 m: 7.85
          Pedestrian AP 0-50 m: 0.25
          DS: 0.137

  - Name: fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Report: C2 (the baseline of C7, C12-C14)
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 5.9
          Car AP 0-30 m: 20.6
          Car AP 30-50 m: 2.4
          Car AP 0-50 m: 10.8
          Pedestrian AP 0-50 m: 1.1
          DS: 0.160
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0, training seed 1
        Metrics:
          mAP: 6.7
          Car AP 0-30 m: 22.5
          Car AP 30-50 m: 2.3
          Car AP 0-50 m: 11.5
          Pedestrian AP 0-50 m: 1.9
          DS: 0.165
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 5.8
          Car AP 0-30 m: 21.8
          Car AP 30-50 m: 1.7
          Car AP 0-50 m: 11.1
          Pedestrian AP 0-50 m: 0.5
          DS: 0.147

  - Name: fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 6000
      Batch Size: 4
      Report: C3
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 10.5
          Car AP 0-30 m: 29.4
          Car AP 30-50 m: 2.1
          Car AP 0-50 m: 15.3
          Pedestrian AP 0-50 m: 5.7
          DS: 0.201

  - Name: fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Iterations: 6000
      Batch Size: 4
      Report: C4 (the baseline of C6), C8, C10
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 11.4
          Car AP 0-30 m: 30.3
          Car AP 30-50 m: 14.2
          Car AP 0-50 m: 22.0
          Pedestrian AP 0-50 m: 0.8
          DS: 0.177
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0, training seed 1
        Metrics:
          mAP: 11.5
          Car AP 0-30 m: 30.4
          Car AP 30-50 m: 14.4
          Car AP 0-50 m: 21.6
          Pedestrian AP 0-50 m: 1.4
          DS: 0.177
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 1
        Metrics:
          mAP: 7.9
          Car AP 0-30 m: 17.7
          Car AP 30-50 m: 6.1
          Car AP 0-50 m: 13.4
          Pedestrian AP 0-50 m: 2.4
          DS: 0.157
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0, 8 drives
        Metrics:
          mAP: 11.69

  - Name: fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-minpts1-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-minpts1-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout), training boxes with at least one LiDAR point
      Iterations: 6000
      Batch Size: 4
      Report: C9
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 1
        Metrics:
          mAP: 8.9
          Car AP 0-30 m: 16.3
          Car AP 30-50 m: 9.1
          Car AP 0-50 m: 14.4
          Pedestrian AP 0-50 m: 3.4
          DS: 0.167

  - Name: fcos3d_r18-scratch_fpn_head-gn-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout), with a dense depth target from the current scan
      Iterations: 6000
      Batch Size: 4
      Report: C5
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 11.7
          Car AP 0-30 m: 30.9
          Car AP 30-50 m: 14.4
          Car AP 0-50 m: 22.1
          Pedestrian AP 0-50 m: 1.3
          DS: 0.179

  # ---- Lift-Splat baseline (projects/synthtown_study/configs/lss/)
  - Name: lss_r18-scratch_resnet-bev_centerhead_1xb2-2000it_synthtown-ithaca365
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-2000it_synthtown-ithaca365.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Iterations: 2000
      Batch Size: 2
      Report: C16
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 9.64
          Car AP 0-30 m: 18.26
          Car AP 30-50 m: 19.29
          Car AP 0-50 m: 19.28
          Pedestrian AP 0-50 m: 0.00
          DS: 0.183
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0, training seed 1
        Metrics:
          mAP: 9.1
          Car AP 0-30 m: 18.4
          Car AP 30-50 m: 17.5
          Car AP 0-50 m: 18.2
          Pedestrian AP 0-50 m: 0.0
          DS: 0.226

  # ---- AsyncDepth (projects/synthtown_study/configs/asyncdepth/)
  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 1600
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
      Report: C1 (make demo), C17 (past-only test history), C18 (rerun with two training seeds)
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 4.40
          Car AP 0-30 m: 15.82
          Car AP 30-50 m: 2.67
          Car AP 0-50 m: 8.37
          Pedestrian AP 0-50 m: 0.44
          DS: 0.139
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0, past-only test history
        Metrics:
          mAP: 4.62
          Car AP 0-30 m: 15.60
          Car AP 30-50 m: 2.64
          Car AP 0-50 m: 8.61
          Pedestrian AP 0-50 m: 0.64
          DS: 0.140

  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C2, C12 (test-time localisation noise)
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 7.5
          Car AP 0-30 m: 22.4
          Car AP 30-50 m: 2.8
          Car AP 0-50 m: 12.4
          Pedestrian AP 0-50 m: 2.5
          DS: 0.172
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 7.3
          Car AP 0-30 m: 22.5
          Car AP 30-50 m: 2.2
          Car AP 0-50 m: 11.9
          Pedestrian AP 0-50 m: 2.7
          DS: 0.161

  - Name: fcos3d-asyncdepth-nearest_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-nearest_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C7
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 7.22
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 7.00

  - Name: fcos3d-asyncdepth-tdrop15_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-tdrop15_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C18
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 7.76
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 6.31

  - Name: fcos3d-asyncdepth-tdrop30_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-tdrop30_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C18
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 7.46

  - Name: fcos3d-asyncdepth-tdrop30_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-tdrop30_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 1600
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
      Report: not measured yet
    Results: []

  - Name: fcos3d-asyncdepth-tdrop15_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-tdrop15_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 1600
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py
      Report: C18
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 3.64

  - Name: fcos3d-asyncdepth-dc128_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-dc128_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C13 (world 0); world 1 in the report's Lyft-layout table
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 7.5
          Car AP 0-30 m: 23.1
          Car AP 30-50 m: 3.2
          Car AP 0-50 m: 13.3
          Pedestrian AP 0-50 m: 1.7
          DS: 0.170
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 5.9
          Car AP 0-30 m: 19.4
          Car AP 30-50 m: 2.0
          Car AP 0-50 m: 10.2
          Pedestrian AP 0-50 m: 1.6
          DS: 0.152

  - Name: fcos3d-asyncdepth-dc128-noiseaug_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-dc128-noiseaug_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout), past poses perturbed (0.2 m, 1 degree)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C13
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 6.5
          Car AP 0-30 m: 21.1
          Car AP 30-50 m: 2.5
          Car AP 0-50 m: 11.2
          Pedestrian AP 0-50 m: 1.9
          DS: 0.158

  - Name: fcos3d-asyncdepth-dc128-syncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-dc128-syncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout), the current LiDAR scan as depth input (an oracle)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C13
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 9.1
          Car AP 0-30 m: 27.2
          Car AP 30-50 m: 2.8
          Car AP 0-50 m: 15.1
          Pedestrian AP 0-50 m: 3.1
          DS: 0.186

  - Name: fcos3d-asyncdepth-downavg_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-downavg_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C13
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 0
        Metrics:
          mAP: 6.7
          Car AP 0-30 m: 22.3
          Car AP 30-50 m: 2.6
          Car AP 0-50 m: 11.9
          Pedestrian AP 0-50 m: 1.5
          DS: 0.165

  - Name: fcos3d-asyncdepth-lite-s2d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-lite-s2d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C14
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 7.6
          Car AP 0-50 m: 12.9
          Pedestrian AP 0-50 m: 2.3

  - Name: fcos3d-asyncdepth-lite_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-lite_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C14
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 6.3
          Car AP 0-50 m: 10.9
          Pedestrian AP 0-50 m: 1.8

  - Name: fcos3d-asyncdepth-stride2_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-stride2_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 3000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py
      Report: C14
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 5.8
          Car AP 0-50 m: 10.1
          Pedestrian AP 0-50 m: 1.5

  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d.py
    Metadata:
      Training Data: SynthTown (Lyft layout)
      Iterations: 6000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d.py
      Report: C3
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Lyft layout, world 1
        Metrics:
          mAP: 10.6
          Car AP 0-30 m: 27.2
          Car AP 30-50 m: 2.6
          Car AP 0-50 m: 15.1
          Pedestrian AP 0-50 m: 6.2
          DS: 0.202

  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Iterations: 6000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d.py
      Report: C4
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 11.9
          Car AP 0-30 m: 28.3
          Car AP 30-50 m: 16.8
          Car AP 0-50 m: 22.4
          Pedestrian AP 0-50 m: 1.4
          DS: 0.182

  - Name: fcos3d-asyncdepth-nearest_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-nearest_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Iterations: 6000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d.py
      Report: C6 (world 0), C8 (world 1), C10 and C11 (8 drives)
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 12.7
          Car AP 0-30 m: 32.0
          Car AP 30-50 m: 16.7
          Car AP 0-50 m: 23.8
          Pedestrian AP 0-50 m: 1.6
          DS: 0.185
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 1
        Metrics:
          mAP: 6.5
          Car AP 0-30 m: 17.4
          Car AP 30-50 m: 5.5
          Car AP 0-50 m: 10.6
          Pedestrian AP 0-50 m: 2.4
          DS: 0.152
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0, 8 drives
        Metrics:
          mAP: 12.55

  - Name: fcos3d-asyncdepth-nearest_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-minpts1-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth-nearest_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-minpts1-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout), training boxes with at least one LiDAR point
      Iterations: 6000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32_1xb4-6000it_synthtown-ithaca365-minpts1-mono3d.py
      Report: C9
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 1
        Metrics:
          mAP: 8.7
          Car AP 0-30 m: 15.8
          Car AP 30-50 m: 9.9
          Car AP 0-50 m: 13.5
          Pedestrian AP 0-50 m: 3.8
          DS: 0.174

  - Name: fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-mono3d
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-mono3d.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout), with a dense depth target from the current scan
      Iterations: 6000
      Batch Size: 4
      Baseline: projects/synthtown_study/configs/fcos3d/fcos3d_r18-scratch_fpn_head-gn-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-mono3d.py
      Report: C5
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 12.1
          Car AP 0-30 m: 30.1
          Car AP 30-50 m: 16.4
          Car AP 0-50 m: 22.4
          Pedestrian AP 0-50 m: 1.8
          DS: 0.180

  - Name: lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-2000it_synthtown-ithaca365
    In Collection: SynthTown study
    Config: projects/synthtown_study/configs/asyncdepth/lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-2000it_synthtown-ithaca365.py
    Metadata:
      Training Data: SynthTown (Ithaca365 layout)
      Iterations: 2000
      Batch Size: 2
      Baseline: projects/synthtown_study/configs/lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-2000it_synthtown-ithaca365.py
      Report: C16
    Results:
      - Task: 3D Object Detection
        Dataset: SynthTown, Ithaca365 layout, world 0
        Metrics:
          mAP: 9.85
          Car AP 0-30 m: 18.29
          Car AP 30-50 m: 20.61
          Car AP 0-50 m: 19.70
          Pedestrian AP 0-50 m: 0.00
          DS: 0.183

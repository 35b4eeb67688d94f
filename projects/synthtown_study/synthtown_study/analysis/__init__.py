"""Analyses of a trained study model's detections and of the SynthTown world.

Each module is one analysis with functions that return their results and a ``main`` for
the command line, run from the repository root as
``python -m projects.synthtown_study.synthtown_study.analysis.<name> --help``:

- :mod:`.dump_frames`: a checkpoint's detections and ground truth on the test frames,
  pickled once for the others;
- :mod:`.reevaluate`: the paper's metric on dumped frames with another ``min_gt_points``;
- :mod:`.score_ranking`: how near and far car predictions rank against each other;
- :mod:`.far_predictions`: what the confident far car predictions lie on;
- :mod:`.hidden_cars`: which cars the LiDAR and the camera see, from the world itself.
"""

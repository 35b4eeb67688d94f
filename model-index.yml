# The model zoo, as mmdet3d's: one metafile.yml per config folder, read by `mim search
# asyncdepth_plugin` and by mmengine when it resolves `asyncdepth_plugin::` config paths
# (both from <package>/.mim/model-index.yml, which `pip install -e .` links here, each
# import relative to .mim/). Checkpoints are not released: no model has `Weights`.
# Only configs/ is shipped in .mim/, so only its metafiles are imported: the SynthTown
# study's (projects/synthtown_study/configs/metafile.yml) stays out, as mmdet3d keeps
# its projects out of its own model-index.yml.
Import:
  - configs/fcos3d/metafile.yml
  - configs/lss/metafile.yml
  - configs/asyncdepth/metafile.yml
  - configs/smoke/metafile.yml
  - configs/pgd/metafile.yml

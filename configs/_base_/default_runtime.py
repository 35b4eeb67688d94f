# mmdet3d's default runtime (hooks, logging, environment) with the plugin imported; the
# stock mmengine Runner builds every config.
_base_ = ['mmdet3d::_base_/default_runtime.py']
custom_imports = dict(imports=['asyncdepth_plugin'], allow_failed_imports=False)
# checkpoints written then renamed, old ones deleted after (engine/checkpoints.py); a
# checkpoint of another model refused unless allow_partial_checkpoint (warm start: what
# starts from random init is logged; engine/checkpoint_match.py); a command-line override
# of a config variable that did not reach the components derived from it (mmdet3d's own
# tools do not expand the plugin's shorthands) stops the run (engine/override_check.py)
default_hooks = dict(checkpoint=dict(type='AtomicCheckpointHook'),
                     checkpoint_match=dict(type='CheckpointMatchHook'),
                     override_check=dict(type='OverrideCheckHook'),
                     visualization_past_depth=dict(type='PastDepthVisualizationHook'))
allow_partial_checkpoint = False
# mmdet3d's visualizer with the past-depth panel (image with boxes | past depth | BEV), for
# --show / --show-dir of tools/test.py; PastDepthVisualizationHook (above) hands each
# sample's past depth maps to it (asyncdepth_plugin/visualization/)
vis_backends = [dict(type='LocalVisBackend')]
visualizer = dict(type='AsyncDepthLocalVisualizer', vis_backends=vis_backends,
                  name='visualizer')

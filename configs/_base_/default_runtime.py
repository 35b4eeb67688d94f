# mmdet3d's default runtime (hooks, logging, environment), the plugin imported, and the
# runner that applies the AsyncDepth knobs after --cfg-options (engine/knobs.py).
_base_ = ['mmdet3d::_base_/default_runtime.py']
custom_imports = dict(imports=['asyncdepth_plugin'], allow_failed_imports=False)
runner_type = 'AsyncDepthRunner'
# checkpoints written then renamed, old ones deleted after (engine/checkpoints.py)
default_hooks = dict(checkpoint=dict(type='AtomicCheckpointHook'))

# mmdet3d's default runtime (hooks, logging, environment) with the plugin imported; the
# stock mmengine Runner builds every config.
_base_ = ['mmdet3d::_base_/default_runtime.py']
custom_imports = dict(imports=['asyncdepth_plugin'], allow_failed_imports=False)

# mmengine reads <package>/.mim/model-index.yml when resolving `asyncdepth_plugin::` config
# paths. No released checkpoints yet, so no model entries: base-config lookups fall through
# to .mim/configs/<path>.
Import: []

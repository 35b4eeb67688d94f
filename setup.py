"""Installation of asyncdepth_plugin.

Like mmdet3d, the package ships its configs and tools inside itself (``.mim/``) so that
``asyncdepth_plugin::...`` style lookups and ``python -m`` entry points work from an
installed copy, not only from a source checkout.
"""
import os
import os.path as osp
import shutil

from setuptools import find_packages, setup

HERE = osp.dirname(osp.abspath(__file__))


def add_mim_extension():
    """Link (or copy, where links fail) configs/, tools/ and model-index.yml into .mim/."""
    mim = osp.join(HERE, 'asyncdepth_plugin', '.mim')
    os.makedirs(mim, exist_ok=True)
    for name in ('configs', 'tools', 'model-index.yml'):
        src = osp.join(HERE, name)
        dst = osp.join(mim, name)
        if osp.islink(dst) or osp.isfile(dst):
            os.remove(dst)
        elif osp.isdir(dst):
            shutil.rmtree(dst)
        if not osp.exists(src):
            continue
        try:
            os.symlink(osp.relpath(src, mim), dst, target_is_directory=osp.isdir(src))
        except OSError:
            if osp.isdir(src):
                shutil.copytree(src, dst)
            else:
                shutil.copyfile(src, dst)


def read_version():
    ns = {}
    with open(osp.join(HERE, 'asyncdepth_plugin', 'version.py')) as f:
        exec(f.read(), ns)
    return ns['__version__']


add_mim_extension()
setup(
    name='asyncdepth_plugin',
    version=read_version(),
    description='AsyncDepth for MMDetection3D: monocular 3D detectors with LiDAR from the past',
    python_requires='>=3.9',
    packages=find_packages(include=['asyncdepth_plugin', 'asyncdepth_plugin.*']),
    include_package_data=True,
    package_data={'asyncdepth_plugin': ['.mim/configs/**/*', '.mim/tools/*',
                                        '.mim/model-index.yml']},
    zip_safe=False,
    license='Apache-2.0',
)

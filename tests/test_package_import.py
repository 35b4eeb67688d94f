"""``import asyncdepth_plugin`` registers every component and pulls in nothing built on the
library: not the study project, the benchmarks or the figure scripts, and not SynthTown's
generator."""
import json
import textwrap

from conftest import run_python

NOT_IMPORTED = ('projects', 'asyncdepth_plugin.synthetic', 'asyncdepth_plugin.benchmarks',
                'asyncdepth_plugin.apis')


def test_the_library_import_pulls_in_no_study_module():
    script = textwrap.dedent("""
        import json, sys
        import asyncdepth_plugin
        names = asyncdepth_plugin.registered_components()
        print(json.dumps(dict(modules=sorted(sys.modules), models=names['MODELS'],
                              transforms=names['TRANSFORMS'], datasets=names['DATASETS'])))
    """)
    out = json.loads(run_python(['-c', script], timeout=120).stdout.strip().splitlines()[-1])
    bad = [m for m in out['modules']
           if any(m == name or m.startswith(name + '.') for name in NOT_IMPORTED)]
    assert bad == [], f'import asyncdepth_plugin imported {bad}'
    # ... and it did register the components
    for name in ('AsyncDepthFCOSMono3D', 'AsyncDepthSMOKEMono3D', 'AsyncDepthLSSDetector',
                 'DepthFeaturizer', 'FusionConcat'):
        assert name in out['models']
    for name in ('LoadPastTraversals', 'AsyncDepthRenderer', 'PackAsyncDepthInputs'):
        assert name in out['transforms']
    assert {'LyftResplitDataset', 'Ithaca365Dataset'} <= set(out['datasets'])

"""Print the components that asyncdepth_plugin registers, per registry.

    python tools/list_components.py [--json]
"""
import argparse
import json

import asyncdepth_plugin

if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--json', action='store_true', help='machine-readable output')
    names = asyncdepth_plugin.registered_components()
    if parser.parse_args().json:
        print(json.dumps(names, indent=2))
    else:
        for registry, entries in names.items():
            print(f'{registry}:')
            for name in entries:
                print(f'  {name}')

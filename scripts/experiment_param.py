#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Prints one value of an experiment file, for experiment.launch to hand the onboard stack plain parameters
(`<param command=...>`, as robot_description is made by a command): the stack itself reads no experiment file.

Usage: experiment_param.py <name or path> <experiments_dir> <dotted key>   e.g. reference.position_m
A missing file or key is an error (exit 1), so roslaunch refuses to start rather than fly a default.
"""
import os
import sys

import yaml


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    name, directory, key = sys.argv[1:]
    path = name if os.path.isfile(name) else os.path.join(directory, name + ".yaml")
    try:
        with open(path) as f:
            value = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        sys.exit("experiment_param: cannot read experiment '%s': %s" % (path, e))
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            sys.exit("experiment_param: %s has no key '%s'" % (path, key))
        value = value[part]
    # YAML flow style keeps lists parseable by <param type="yaml">; repr keeps doubles exact.
    sys.stdout.write(yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("\n...").strip()
                     if isinstance(value, (list, dict)) else (repr(value) if isinstance(value, float) else str(value)))


if __name__ == "__main__":
    main()

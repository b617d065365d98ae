#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Prints one value of an experiment file, for experiment.launch to hand the onboard stack plain parameters
(`<param command=...>`, as robot_description is made by a command): the stack itself reads no experiment file.

Usage: experiment_param.py <name or path> <experiments_dir> number|numbers|text <dotted key>
       experiment_param.py <name or path> <experiments_dir> is <dotted key> <value> [<default>]
       experiment_param.py <name or path> <experiments_dir> has|yaml <key>
  number   one decimal number          e.g. arm_pitch_deg       -> 90.0
           (number <key> <default>: the default stands for a missing key)
  integer  one whole number            e.g. rotor_failure.rotor -> 2
           (integer <key> <default>: the default stands for a missing key)
  numbers  a list of decimal numbers   e.g. reference.position_m -> [0.0, 0.0, 1.0]
  text     a plain string              e.g. preset               -> rope_pull_3
           (text <key> <default>: the default stands for a missing key)
  is       true if the string equals <value>, else false; <default> stands for a missing key
                                       e.g. is start hover hover -> true
  has      true if the top-level key is there, else false  e.g. has mission -> true
  yaml     the top-level key's value as YAML text, its scalars as written (nothing is re-read); empty when
           the key is missing                               e.g. yaml mission -> the planner's ~mission_yaml
Scalars are read as their raw text (PyYAML's BaseLoader) and converted here with Python's float(), so a number
means what it means to the stack's own YAML reader (yaml-cpp, YAML 1.2): no YAML 1.1 octal (0110) or
sexagesimal (1:30) readings. A missing file, a missing key or a value of another kind is an error (exit 1),
so roslaunch refuses to start rather than fly a default.
"""
import math
import os
import sys

import yaml


def fail(message):
    sys.exit("experiment_param: " + message)


def number(text, where):
    try:
        value = float(text)
    except (TypeError, ValueError):
        fail("%s = %r is not a number" % (where, text))
    if not math.isfinite(value):
        fail("%s = %r is not finite" % (where, text))
    return value


def raw_value(path, key):
    """The top-level `key` of the file re-emitted from its node tree: scalars keep their text and style."""
    try:
        with open(path) as f:
            root = yaml.compose(f)
    except (OSError, yaml.YAMLError) as e:
        fail("cannot read experiment '%s': %s" % (path, e))
    if not isinstance(root, yaml.MappingNode):
        fail("%s is not a map" % path)
    for k, v in root.value:
        if k.value == key:
            return yaml.serialize(v).strip()
    return None


def main():
    if len(sys.argv) == 5 and sys.argv[3] in ("has", "yaml"):
        name, directory, kind, key = sys.argv[1:5]
        path = name if os.path.isfile(name) else os.path.join(directory, name + ".yaml")
        text = raw_value(path, key)
        if kind == "has":
            sys.stdout.write("false" if text is None else "true")
        else:
            sys.stdout.write("" if text is None else text)
        return
    is_form = len(sys.argv) in (6, 7) and sys.argv[3] == "is"
    with_default = len(sys.argv) == 6 and sys.argv[3] in ("number", "integer", "text")
    if not (is_form or with_default) and (
        len(sys.argv) != 5 or sys.argv[3] not in ("number", "integer", "numbers", "text")
    ):
        sys.exit(__doc__)
    name, directory, kind, key = sys.argv[1:5]
    path = name if os.path.isfile(name) else os.path.join(directory, name + ".yaml")
    try:
        with open(path) as f:
            value = yaml.load(f, Loader=yaml.BaseLoader)  # every scalar as its text
    except (OSError, yaml.YAMLError) as e:
        fail("cannot read experiment '%s': %s" % (path, e))
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            if with_default:
                value = sys.argv[5]
                break
            if is_form and len(sys.argv) == 7:
                value = sys.argv[6]
                break
            fail("%s has no key '%s'" % (path, key))
        value = value[part]
    where = "%s: %s" % (path, key)
    if kind == "is":
        if not isinstance(value, str) or not value:
            fail("%s is not a plain string" % where)
        sys.stdout.write("true" if value == sys.argv[5] else "false")
    elif kind == "number":
        sys.stdout.write(repr(number(value, where)))
    elif kind == "integer":
        value = number(value, where)
        if value != int(value):
            fail("%s = %r is not a whole number" % (where, value))
        sys.stdout.write(str(int(value)))
    elif kind == "numbers":
        if not isinstance(value, list):
            fail("%s is not a list" % where)
        sys.stdout.write("[" + ", ".join(repr(number(v, where)) for v in value) + "]")
    else:
        if not isinstance(value, str) or not value:
            fail("%s is not a plain string" % where)
        sys.stdout.write(value)


if __name__ == "__main__":
    main()

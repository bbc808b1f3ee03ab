"""One key of a params YAML file as a launch file's <arg> default, read while roslaunch reads
the launch file, so a number is written once, in params/, and launch files pass it on.

A launch file runs this file from a $(eval) with exec (roslaunch's eval allows no import and
no double underscore; this file may import):

  <arg name="lookahead_base" default="$(eval (lambda ns, src: exec(src, ns) or ns['value'])(
      dict(path=find('visual_servoing_tesse') + '/params/lookahead.yaml', key='lookahead_base'),
      open(dirname() + '/include/yaml_arg.py').read()))"/>

Names the caller sets: ``path`` (the YAML file) and ``key`` (a top-level key); this file sets
``value``. A missing file or key stops the launch with one line naming both.
"""
import yaml

try:
    with open(path) as _handle:  # noqa: F821  (set by the caller)
        _data = yaml.safe_load(_handle) or {}
except (OSError, yaml.YAMLError) as _exc:
    raise SystemExit(f"{path}: {_exc}") from None  # noqa: F821
if not isinstance(_data, dict) or key not in _data:  # noqa: F821
    raise SystemExit(f"{path}: no key {key!r}")  # noqa: F821
value = _data[key]  # noqa: F821

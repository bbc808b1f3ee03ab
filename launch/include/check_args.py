"""Launch-argument checks that roslaunch runs while it reads a launch file, before any node
starts: a mistake stops the launch with one line (<why>) and exit code 1, and no node is started
only to be killed mid-import. It raises SystemExit, which roslaunch's handlers do not catch
(they would add "The traceback for the exception was written to the log file").

A launch file runs this file from a $(eval) with exec (roslaunch's eval sees every builtin,
not `import`; this file may import):

  <group if="$(eval exec(open(find('visual_servoing_tesse') + '/launch/include/check_args.py')
                         .read(), dict(given=locals(), launch_file=dirname() + '/X.launch',
                         choices=dict(camera=('seg', 'rgb', 'zed')), numbers=dict(...),
                         checks=[(bad_condition, 'message'), ...])) or True)"/>

Names the caller may set (all but `given` optional):
  given        the $(eval)'s locals(): its `_args` holds the command line's name:=value pairs
               and the values of the args declared so far (roslaunch itself ignores a name
               the file does not declare)
  launch_file  the file (or a tuple of files) whose <arg> declarations are the names it
               takes: any other name given is refused, with the list of names it takes
  choices      {arg: allowed values}
  numbers      {arg: "unit or meaning"}: the value must be a number (or "", the default)
  positive     (arg, ...) of `numbers` whose value must also be above 0
  checks       [(condition, message)]: a true condition refuses the launch with message
"""
import xml.etree.ElementTree as ElementTree


def _values():
    return dict(getattr(given, "_args", {}))  # noqa: F821  (set by the caller)


def _fail(message):
    raise SystemExit(message)


def _declared(path):
    """Names of the file's <arg> declarations (an <arg> inside an <include> passes a value)."""
    names = []

    def walk(element):
        for child in element:
            if child.tag == "arg" and child.get("name"):
                names.append(child.get("name"))
            elif child.tag != "include":
                walk(child)
    walk(ElementTree.parse(path).getroot())
    return names


def _check():
    values = _values()
    ns = globals()
    paths = ns.get("launch_file") or ()
    if isinstance(paths, str):
        paths = (paths,)
    if paths:
        known = sorted({n for path in paths for n in _declared(path)})
        unknown = [n for n in values if not n.startswith("_") and n not in known]
        if unknown:
            name = paths[0].rsplit("/", 1)[-1]
            given_text = " ".join(f"{n}:={values[n]}" for n in unknown)
            _fail(f"{name} takes no argument {given_text}; it takes: {', '.join(known)}")
    for arg, allowed in ns.get("choices", {}).items():
        value = str(values.get(arg, ""))
        if value not in allowed:
            _fail(f"launch argument {arg}:={value} is not one of: {', '.join(allowed)}")
    for arg, meaning in ns.get("numbers", {}).items():
        value = str(values.get(arg, "")).strip()
        if value == "":
            continue
        try:
            number = float(value)
        except ValueError:
            _fail(f"launch argument {arg}:={value} is not a number ({meaning})")
        if number != number or number in (float("inf"), float("-inf")):
            _fail(f"launch argument {arg}:={value} is not a finite number ({meaning})")
        if arg in ns.get("positive", ()) and number <= 0:
            _fail(f"launch argument {arg}:={value} is not above 0 ({meaning})")
    for bad, message in ns.get("checks", ()):
        if bad:
            _fail(message)


_check()

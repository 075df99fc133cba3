"""uavsim.check(): the scene regression suite (`uavsim check`) from Python."""
import os

from . import _uavsim


def _collect(scenes):
    """scene files as `uavsim check` takes them: a file as given, a directory's *.json (not
    recursing), sorted by name"""
    if isinstance(scenes, (str, os.PathLike)):
        scenes = [scenes]
    out = []
    for s in scenes:
        s = os.fspath(s)
        if os.path.isdir(s):
            here = sorted(os.path.join(s, f) for f in os.listdir(s)
                          if f.endswith(".json") and os.path.isfile(os.path.join(s, f)))
            if not here:
                raise ValueError(f"{s}: directory holds no *.json scene files")
            out.extend(here)
        else:
            out.append(s)  # a missing file is reported as that scene's error row
    return out


def check(scenes="scenes", controller=None, junit=None, agents=None, jobs=1, **overrides):
    """Runs scene files against their expect blocks, as `uavsim check` does, and returns one dict
    per scene, in the order given:

        scene            the scene's name (its file's stem when it did not load)
        file             the path as given
        loaded           False: the file did not load (an error, not a failure); see error
        error            the load error's one-line message, or None
        ran              the run finished (False only when not loaded)
        no_expectations  the scene has no expect block (it then fails)
        pass             loaded, ran, has expectations and meets every one
        rows             [{figure, expected, measured, where, pass}], the expect block's rows
        trajectory_hash  'state64:...' of the run, or None
        metrics          the run's summary figures (JUnit's properties), or None
        wall_s           this scene's wall-clock time (s)
        replay           the command that runs it alone

    scenes      a file or directory, or a list of them (a directory: its *.json, not recursing)
    controller  None: each scene's own controller; a name: that built-in (`--controller`); or a
                callable obs -> commands, as for Simulator (then `agents` may name the UAVs it
                flies, the scene's controller flying the rest)
    junit       a path: also write the JUnit XML report `uavsim check --junit` writes
                (atomically)
    jobs        scenes run in parallel (built-in controllers only); the result does not
                depend on it
    overrides   dt_s, duration_s, model, avoidance, controller (a built-in's name), seed

    Ctrl-C stops the scenes at the end of a tick and raises KeyboardInterrupt (no report
    written).
    An invalid command raises ValueError; the callable's own exceptions propagate."""
    if isinstance(controller, str):  # a built-in by name, as `uavsim check --controller NAME`
        overrides["controller"], controller = controller, None
    files = _collect(scenes)
    if junit is not None:
        junit = os.fspath(junit)
        parent = os.path.dirname(junit) or "."
        if os.path.isdir(junit):
            raise ValueError(f"junit {junit}: is a directory")
        if not os.path.isdir(parent):
            raise ValueError(f"junit {junit}: folder {parent} does not exist")
    rows, xml = _uavsim._check(files, overrides, controller, agents, jobs)
    if junit is not None:
        _uavsim._write_file_atomic(junit, xml)
    return rows

"""Vantage: accessibility and visibility planning for dimensional metrology.

Plan an inspection from a scene built in Python (``plan_inspection``) or from a config, a dict
or a YAML file (``run``); see docs/python.md.

    import vantage
    scene = vantage.Scene()
    scene.add_box("plate", [-50, -50, -10], [50, 50, 0], role="workpiece")
    plan = vantage.plan_inspection(scene, [vantage.Feature("top", [[0, 0, 0.5]])],
                                   accessibility={"plugin": "raster", "params": {"resolution": 64}})
    plan.setups[0]["direction"]
"""
import os as _os
import pathlib as _pathlib

from ._core import (CalibrationPlan, Cone, ConfigError, Error, Feature, InputError, InspectionPlan, Interrupted,
                    PluginError, Scene, __version__, plugins)
from . import _core

__all__ = ["CalibrationPlan", "Cone", "ConfigError", "Error", "Feature", "InputError", "InspectionPlan", "Interrupted", "PluginError",
           "Scene", "plan_inspection", "plugins", "run", "run_to_folder", "__version__"]


def _plugin_folders():
    """The plugins beside this package: build/lib/vantage/plugins from build/python/vantage, and
    <prefix>/lib/vantage/plugins from <prefix>/lib/python3/dist-packages/vantage."""
    here = _pathlib.Path(__file__).resolve().parent
    for folder in (here.parent.parent / "lib" / "vantage" / "plugins", here.parent.parent.parent / "vantage" / "plugins"):
        if folder.is_dir():
            yield folder


for _folder in _plugin_folders():
    _core._add_plugin_folder(_folder)
# VANTAGE_PLUGIN_PATH and the user's trusted folders (docs/plugins.md, "Trust") as for the CLI.
for _folder in _os.environ.get("VANTAGE_PLUGIN_PATH", "").split(":"):
    if _folder:
        _core._add_plugin_folder(_folder)


def _section(value, what):
    if value is None:
        return None
    if isinstance(value, str):
        return {"plugin": value}
    if isinstance(value, dict):
        return value
    raise TypeError(f"{what}: expected a plugin name or {{'plugin': name, 'params': {{...}}}}, not {type(value).__name__}")


def plan_inspection(scene, features, *, accessibility, probe="straight", cone=None, setup_cover="exact", approach=None,
                    candidates=None, blockers=True, progress=None, setups=None, machine=None, sequence=None):
    """Plans an inspection: the features' cones, the fewest setups, the PIPs, their sequence.

    Each plugin argument is a name or a dict {"plugin": name, "params": {...}}, checked as a
    config section is (the same messages). ``candidates``: None (a cube map at the backend's
    resolution), an int (a cube map of that resolution) or an (n, 3) array of directions.
    ``setups``, ``machine`` and ``sequence`` are dicts of the config sections of those names
    (docs/config.md), in the scene's units.
    ``progress(stage, done, total)`` is called as the plan goes; an exception it raises stops it.
    The GIL is released while the plan runs.
    """
    sections = {"accessibility": _section(accessibility, "accessibility")}
    for key, value in (("probe", probe), ("cone", cone), ("setup_cover", setup_cover), ("approach", approach)):
        if value is not None:
            sections[key] = _section(value, key)
    for key, value in (("setups", setups), ("machine", machine), ("sequence", sequence)):
        if value is not None:
            if not isinstance(value, dict):
                raise TypeError(f"{key}: expected a dict of the config section, not {type(value).__name__}")
            sections[key] = value
    import yaml
    return _core._plan_inspection(scene, list(features), yaml.safe_dump(sections), candidates, blockers, progress)


def _config_text(config):
    if isinstance(config, dict):
        import yaml
        return yaml.safe_dump(config) + "\n"
    return _os.fspath(config)


def run(config, *, progress=None, allow_config_plugins=False):
    """Plans the job of a config: a dict (as the YAML would read) or the path of a YAML file.

    An inspection returns an InspectionPlan, a calibration a CalibrationPlan. Relative paths in a
    dict are taken from the current folder.
    """
    return _core._run(_config_text(config), progress, allow_config_plugins)


def run_to_folder(config, out, *, images=True, allow_config_plugins=False):
    """Runs a config as ``vantage run CONFIG --out OUT`` does: the report, pictures and report.html
    in ``out``. Returns {"report": path, "summary": {...}}."""
    return _core._run_to_folder(_config_text(config), _os.fspath(out), images, allow_config_plugins)

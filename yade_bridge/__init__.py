"""Bridge from lsmpqs to YADE DEM: build a scene, prepare a sample, run the coupling.

Importing the package imports nothing of yade, so ``yade -L yade_bridge.noremote``
can run before yade loads.  The public names below import their module (and
with it yade) on first use:

build
    build_grains, GrainBodies, grain_bodies, layer_depth, vector3, engines,
    engine_names, find_engine, bond_contacts, WALL_IDS, FIRST_GRAIN_ID
prepare
    prepare_sample, Preparation, Sample, PreparationError
sample_cache
    cache_key
dem_state
    positions, box, current_packing, wall_stresses, unbalanced_force,
    max_speed, check_blowup, DEMBlowUp
noremote
    close_servers (importing it also disables yade's network servers)
"""
import importlib

_PUBLIC = {
    "build": ("build_grains", "GrainBodies", "grain_bodies", "layer_depth", "vector3", "engines", "engine_names",
              "find_engine", "bond_contacts", "WALL_IDS", "FIRST_GRAIN_ID"),
    "prepare": ("prepare_sample", "Preparation", "Sample", "PreparationError"),
    "sample_cache": ("cache_key",),
    "dem_state": ("positions", "box", "current_packing", "wall_stresses", "unbalanced_force", "max_speed",
                  "check_blowup", "DEMBlowUp"),
    "noremote": ("close_servers",),
}
_WHERE = {name: module for module, names in _PUBLIC.items() for name in names}
__all__ = sorted(_WHERE)


def __getattr__(name):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

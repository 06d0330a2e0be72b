"""The cache of prepared samples: one file per set of inputs, checked before it is used.

A sample prepared by :mod:`yade_bridge.prepare` is saved with ``O.save`` in
the cache folder under a name that hashes every input of the protocol
(:func:`sample_inputs`: the Preparation, the scene's mechanical parameters,
yade's version).  The inputs are also stored in the file (O.tags, with what
the preparation measured), because a cache file is not trusted: the inputs
stored in it must equal the requested ones and it must hold the requested
number of grains, a file that cannot be read is reported by name, and either
way :func:`read_sample` says why and the caller prepares the sample again.
A file is written under a name of its own (:func:`partial_path`) and then
renamed, so that concurrent runs and a stop while saving leave no
half-written file under the cache name.
"""
from dataclasses import asdict
import gzip
import hashlib
import json
import os
import uuid

from . import build as _build
from .build import O, grain_bodies, yade

FORMAT = 4  # bump when the protocol changes, so old cache files are not reused
SAMPLE_TAG = "lsmpqs_sample"
# scene fields that change the prepared sample (the rest only matter once gas flows)
_MECHANICAL = ("dimension", "friction", "cohesion", "gravity", "friction_angle", "c0", "cohesion_scaling",
               "cohesion_radius", "young", "poisson", "density", "gravity_vector")


def sample_inputs(scene, preparation):
    """Everything that determines the prepared sample, as stored in the cache file (JSON types)."""
    attrs = scene.to_attrs()
    inputs = {"format": FORMAT, "yade": yade.config.version,
              "preparation": asdict(preparation),
              "scene": {name: attrs.get(name) for name in _MECHANICAL}}
    return json.loads(json.dumps(inputs, sort_keys=True))


def cache_key(scene, preparation):
    """Hash of everything that determines the prepared sample."""
    return hashlib.sha256(json.dumps(sample_inputs(scene, preparation), sort_keys=True).encode()).hexdigest()[:20]


def cache_path(cache_dir, scene, preparation):
    """The file of the sample for ``scene`` and ``preparation`` in ``cache_dir`` (the folder is created)."""
    os.makedirs(cache_dir, exist_ok=True)
    return os.path.join(os.path.abspath(cache_dir), f"sample-{cache_key(scene, preparation)}.yade.gz")


def partial_path(path):
    """A name beside ``path`` no other process or call uses (O.save picks the format by the suffix)."""
    stem = path[:-len(".yade.gz")] if path.endswith(".yade.gz") else path
    return f"{stem}.{os.getpid()}-{uuid.uuid4().hex}.partial.yade.gz"


def tag_sample(record, scene, preparation):
    """Put ``record`` (what the preparation measured) and the sample's inputs in O.tags, for O.save to keep."""
    record = dict(record, inputs=sample_inputs(scene, preparation), preparation=asdict(preparation))
    O.tags[SAMPLE_TAG] = json.dumps(record)


def read_sample(path, scene, preparation, log):
    """Load ``path`` into O; the records stored in it, or None when the file is not used (why is logged).

    Returns the record of :func:`tag_sample` and the grains' of
    :func:`yade_bridge.build.build_grains`.  The engines and O.dt are those of
    the file: the caller rebuilds them.
    """
    try:
        with gzip.open(path, "rb") as stream:  # reads the whole file: a truncated or damaged one fails here
            while stream.read(1 << 20):
                pass
        O.load(path)
        made = json.loads(O.tags[SAMPLE_TAG])
        info = json.loads(O.tags[_build.TAG])
        stored = made["inputs"]
        grains = len(grain_bodies().grain_ids)
    except Exception as error:  # noqa: BLE001 (whatever is wrong with the file, it is not used)
        log(f"prepare: cache file {path} is damaged or not a prepared sample ({type(error).__name__}: {error}); "
            "preparing the sample again")
        return None
    differs = _differences(stored, sample_inputs(scene, preparation))
    if differs:
        log(f"prepare: cache file {path} was made with other inputs ({'; '.join(differs)}); preparing the "
            "sample again")
        return None
    if grains != preparation.n_grains:
        log(f"prepare: cache file {path} holds {grains} grains, not {preparation.n_grains}; preparing the sample "
            "again")
        return None
    return made, info


def _differences(stored, wanted, prefix=""):
    """'name stored (asked wanted)' for every leaf of two nested dicts that differs."""
    if not (isinstance(stored, dict) and isinstance(wanted, dict)):
        return [] if stored == wanted else [f"{prefix} {stored!r} (asked {wanted!r})"]
    out = []
    for name in sorted(set(stored) | set(wanted)):
        out += _differences(stored.get(name), wanted.get(name), f"{prefix}.{name}" if prefix else name)
    return out

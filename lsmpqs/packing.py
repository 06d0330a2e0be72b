"""Grain packings: disks (2D) or spheres (3D) in an axis-aligned box.

A packing is the geometry everything else is computed from.  Grains may cross
the box faces (a box cut through grain centres is the normal way to stand for
a periodic or mirror-symmetric packing); what is refused is input that cannot
describe a pore space: no grains, NaN coordinates, non-positive radii, grains
wholly outside the box, or a box of zero or negative extent.
"""
from dataclasses import dataclass

import numpy as np


class PackingError(ValueError):
    """A packing or box that cannot describe a pore space."""


@dataclass(frozen=True)
class Packing:
    """Grain centres and radii in a box.

    Parameters
    ----------
    centres : (N, d) array
        Grain centres, d = 2 (disks) or 3 (spheres).
    radii : (N,) array
        Grain radii, in the same length unit as the centres.
    box : (2, d) array
        Lower and upper corners of the domain.
    """

    centres: np.ndarray
    radii: np.ndarray
    box: np.ndarray

    def __post_init__(self):
        centres = np.array(self.centres, dtype=float, ndmin=2)
        radii = np.array(self.radii, dtype=float, ndmin=1)
        box = np.array(self.box, dtype=float)
        object.__setattr__(self, "centres", centres)
        object.__setattr__(self, "radii", radii)
        object.__setattr__(self, "box", box)
        _check(centres, radii, box)

    @property
    def dim(self):
        """2 for disks, 3 for spheres."""
        return self.centres.shape[1]

    @property
    def n_grains(self):
        return len(self.radii)

    def moved(self, centres):
        """The same grains at new centres."""
        return Packing(centres, self.radii, self.box)


def _check(centres, radii, box):
    if centres.size == 0 or radii.size == 0:
        raise PackingError("the packing is empty: give at least one grain")
    if centres.ndim != 2 or centres.shape[1] not in (2, 3):
        raise PackingError(f"centres must be an (N, 2) or (N, 3) array, got shape {centres.shape}")
    n, dim = centres.shape
    if radii.shape != (n,):
        raise PackingError(f"{n} centres but {radii.size} radii")
    if box.shape != (2, dim):
        raise PackingError(
            f"the box must give {dim} lower and {dim} upper coordinates for a {dim}D packing, "
            f"got {box.size} numbers")
    for name, values in (("centre", centres), ("radius", radii), ("box", box)):
        bad = ~np.isfinite(values)
        if bad.any():
            where = np.argwhere(bad)[0]
            raise PackingError(f"{name} value at index {tuple(where)} is not finite ({values[tuple(where)]})")
    if (radii <= 0).any():
        i = int(np.argmax(radii <= 0))
        raise PackingError(f"grain {i} has radius {radii[i]:g}; radii must be positive")
    extent = box[1] - box[0]
    if (extent <= 0).any():
        k = int(np.argmax(extent <= 0))
        raise PackingError(f"the box has no extent along axis {'xyz'[k]}: {box[0, k]:g} to {box[1, k]:g}")
    nearest = np.clip(centres, box[0], box[1])
    outside = np.linalg.norm(centres - nearest, axis=1) >= radii
    if outside.any():
        i = int(np.argmax(outside))
        raise PackingError(
            f"grain {i} (centre {centres[i].tolist()}, radius {radii[i]:g}) lies wholly outside the box "
            f"{box[0].tolist()} to {box[1].tolist()}: remove it or enlarge the box")


def read_text(path, dim=None):
    """Read a packing in YADE's text format (``yade.export.text``).

    The file has an optional first line ``#format x_y_z_r`` and then one grain
    per line ``x y z r``.  A packing whose z are all equal is 2D (disks in the
    x-y plane) unless ``dim=3``.

    Returns
    -------
    centres : (N, d) array
    radii : (N,) array
    """
    rows = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            text = line.strip()
            if not text:
                continue
            if text.startswith("#"):
                if text.startswith("#format") and text.split()[-1] != "x_y_z_r":
                    raise PackingError(f"{path}:{number}: only '#format x_y_z_r' is read, got '{text}'")
                continue
            fields = text.split()
            if len(fields) != 4:
                raise PackingError(f"{path}:{number}: expected 'x y z r', got '{text}'")
            try:
                rows.append([float(v) for v in fields])
            except ValueError:
                raise PackingError(f"{path}:{number}: not numbers: '{text}'") from None
    if not rows:
        raise PackingError(f"{path} holds no grains")
    data = np.array(rows)
    if dim is None:
        dim = 2 if np.all(data[:, 2] == data[0, 2]) else 3
    if dim not in (2, 3):
        raise PackingError(f"dim must be 2 or 3, got {dim}")
    return data[:, :dim], data[:, 3]


def write_text(path, packing):
    """Write a packing in YADE's text format, readable by ``yade.ymport.text``."""
    centres = packing.centres
    if packing.dim == 2:
        centres = np.column_stack([centres, np.zeros(packing.n_grains)])
    with open(path, "w") as f:
        f.write("#format x_y_z_r\n")
        for c, r in zip(centres.tolist(), packing.radii.tolist()):  # Python floats: exact repr on any numpy
            f.write(f"{c[0]!r} {c[1]!r} {c[2]!r} {r!r}\n")


def random_packing(n_grains, dim, radius_range=(1.0, 1.0), solid_fraction=None, seed=0,
                   tolerance=0.01, max_sweeps=20000):
    """A dense random packing in a square/cubic box, by overlap removal.

    Grains are placed uniformly at random in a box sized for ``solid_fraction``
    and pushed apart pairwise until no two overlap by more than ``tolerance``
    times the smaller radius.  Centres stay inside the box, so grains cross
    its faces as in a sample cut from a larger packing.  Reproducible: the
    same arguments give the same packing.

    Parameters
    ----------
    n_grains : int
    dim : {2, 3}
    radius_range : (float, float)
        Radii are uniform in this range.
    solid_fraction : float, optional
        Target area (2D) or volume (3D) fraction of grains; default 0.80 in 2D,
        0.58 in 3D, close to random close packing.
    seed : int
    tolerance : float
        Overlap accepted, as a fraction of the smaller radius of a pair.

    Returns
    -------
    Packing
    """
    from scipy.spatial import cKDTree

    if dim not in (2, 3):
        raise PackingError(f"dim must be 2 or 3, got {dim}")
    if n_grains < 1:
        raise PackingError("the packing is empty: give at least one grain")
    solid_fraction = solid_fraction or (0.80 if dim == 2 else 0.58)
    rng = np.random.default_rng(seed)
    radii = rng.uniform(radius_range[0], radius_range[1], n_grains)
    unit = np.pi if dim == 2 else 4.0 / 3.0 * np.pi
    side = (np.sum(unit * radii ** dim) / solid_fraction) ** (1.0 / dim)
    centres = rng.uniform(0.0, side, (n_grains, dim))
    for _ in range(max_sweeps):
        pairs = cKDTree(centres).query_pairs(2.0 * radii.max(), output_type="ndarray")
        if len(pairs) == 0:
            break
        i, j = pairs[:, 0], pairs[:, 1]
        delta = centres[j] - centres[i]
        distance = np.maximum(np.linalg.norm(delta, axis=1), 1e-12)
        overlap = radii[i] + radii[j] - distance
        touching = overlap > 0
        if not np.any(overlap > tolerance * np.minimum(radii[i], radii[j])):
            break
        push = (0.5 * overlap[touching] / distance[touching])[:, None] * delta[touching]
        np.add.at(centres, i[touching], -push)
        np.add.at(centres, j[touching], push)
        np.clip(centres, 0.0, side, out=centres)
    else:
        raise PackingError(f"could not remove the overlaps of {n_grains} grains at solid fraction "
                           f"{solid_fraction:g} in {max_sweeps} sweeps; lower the solid fraction")
    return Packing(centres, radii, [[0.0] * dim, [side] * dim])


def cross_section(packing, height, min_radius=0.0):
    """The disks a plane z = ``height`` cuts from a 3D packing (the report's 2D sections of a 3D pack).

    Sections of touching spheres rarely touch, so unlike a dense 2D disk
    packing the pore space stays open.  Disks smaller than ``min_radius`` are
    dropped (they would only be resolved by a finer grid).
    """
    if packing.dim != 3:
        raise PackingError("cross_section needs a 3D packing")
    offset = packing.centres[:, 2] - height
    keep = np.abs(offset) < packing.radii
    radii = np.sqrt(packing.radii[keep] ** 2 - offset[keep] ** 2)
    large = radii >= min_radius
    if not large.any():
        raise PackingError(f"the plane z = {height:g} cuts no grain of radius {min_radius:g} or more")
    return Packing(packing.centres[keep][large, :2], radii[large], packing.box[:, :2])

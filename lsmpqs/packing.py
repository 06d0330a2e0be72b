"""Grain packings: disks (2D) or spheres (3D) in an axis-aligned box.

A packing is the geometry everything else is computed from.  Grains may cross
the box faces (a box cut through grain centres is the normal way to stand for
a periodic or mirror-symmetric packing); what is refused is input that cannot
describe a pore space: no grains, NaN coordinates, non-positive radii, grains
wholly outside the box, a box of zero or negative extent, or two grains
overlapping so far that a centre lies inside the other grain (slight
overlaps, as DEM contacts have, are accepted).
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
    """Refuse input that cannot describe a pore space (see the module doc).

    Grains may overlap slightly (DEM contacts, rounding), but not so far that
    the centre of one lies inside another (centres closer than the larger
    radius): that is no packing of grains but grains merged or hidden in
    others, a packing denser than possible.  The kinematic rule's rigid
    fraction R_f >= 0.5 keeps equal grains on the accepted side.
    """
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
    if n > 1:
        from scipy.spatial import cKDTree

        pairs = cKDTree(centres).query_pairs(radii.max(), output_type="ndarray")
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            distance = np.linalg.norm(centres[i] - centres[j], axis=1)
            larger = np.maximum(radii[i], radii[j])
            deep = distance < larger
            if deep.any():
                k = int(np.argmin(np.where(deep, distance / larger, np.inf)))
                a, b = sorted((int(i[k]), int(j[k])))
                raise PackingError(
                    f"grains {a} and {b} (radii {radii[a]:g} and {radii[b]:g}) overlap too far for a packing: "
                    f"their centres are {distance[k]:.3g} apart, closer than the larger radius {larger[k]:g}, "
                    f"so the centre of one lies inside the other ({int(deep.sum())} such pair(s)). In contact "
                    f"they would be {radii[a] + radii[b]:g} apart; move them at least {larger[k]:g} apart "
                    f"(slight overlaps are accepted), remove one, or lower the solid fraction")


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
    with open(path, encoding="utf-8-sig") as f:  # a byte-order mark, as some editors write, is skipped
        for number, line in enumerate(_lines(f, path), 1):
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


def _lines(f, path):
    """The lines of a text file; bytes that are not UTF-8 raise a PackingError naming the file."""
    try:
        yield from f
    except UnicodeDecodeError as error:
        raise PackingError(f"{path} is not a UTF-8 text file ({error})") from None


def write_text(path, packing):
    """Write a packing in YADE's text format, readable by ``yade.ymport.text``."""
    centres = packing.centres
    if packing.dim == 2:
        centres = np.column_stack([centres, np.zeros(packing.n_grains)])
    with open(path, "w") as f:
        f.write("#format x_y_z_r\n")
        for c, r in zip(centres.tolist(), packing.radii.tolist()):  # Python floats: exact repr on any numpy
            f.write(f"{c[0]!r} {c[1]!r} {c[2]!r} {r!r}\n")

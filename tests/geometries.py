"""Small packings with known answers, shared by the tests."""
import numpy as np

from lsmpqs import Packing


def throat_2d(radius_low=1.0, radius_high=1.0, half_gap=0.2, length=1.5):
    """Two disks across a throat of half-gap ``half_gap`` on the line x = 0.

    The box runs through both centres, so the mirror planes repeat the throat
    into a column of identical throats; gas enters at x = -length.
    """
    y_low, y_high = -(radius_low + half_gap), radius_high + half_gap
    return Packing([[0.0, y_low], [0.0, y_high]], [radius_low, radius_high],
                   [[-length, y_low], [length, y_high]])


def half_throat_2d(radius=1.0, half_gap=0.2, length=1.5):
    """The equal-disk throat cut along its axis: one disk, mirror plane y = 0 through the throat."""
    return Packing([[0.0, radius + half_gap]], [radius], [[-length, 0.0], [length, radius + half_gap]])


def tangent_meniscus_apex(radius, half_gap, curvature):
    """x of the apex of a meniscus of radius 1/C tangent to both disks of ``half_throat_2d`` (zero contact angle)."""
    rho = 1.0 / curvature
    centre = -np.sqrt((radius + rho) ** 2 - (radius + half_gap) ** 2)
    return centre + rho


def first_percolating(records):
    """Curvature of the first step whose gas spans inlet to outlet (None if none)."""
    return next((r.curvature for r in records if r.percolated), None)


def walled_throat_2d(radius=1.0, half_gap=0.2, length=1.5, inset=0.3):
    """Two disks across a throat of half-gap ``half_gap`` on the line x = 0, clear of the mirror planes.

    Unlike ``throat_2d`` the box faces y = -/+ (radius + half_gap + inset) do
    not pass through the disk centres: each disk and its mirror image overlap
    (their centres are 2 ``inset`` apart), closing the pore space along the
    faces, so the throat is the only way from the inlet (x = -length) to the
    outlet.  The disks can then be shifted across the grid by fractions of a
    spacing in any direction (``shifted``) without opening a gap against a
    mirror plane.  Entry curvature 1/h (docs/physics.md).
    """
    y = radius + half_gap
    return Packing([[0.0, -y], [0.0, y]], [radius, radius], [[-length, -y - inset], [length, y + inset]])


def shifted(packing, offset):
    """The same grains moved by ``offset`` inside the same box (a sub-voxel shift moves them against the grid)."""
    return Packing(packing.centres + np.asarray(offset, dtype=float), packing.radii, packing.box)

"""What several kinematic cases choose alike: the sample's section, the grid, the cap per curvature step."""
import numpy as np

from lsmpqs.packing import Packing


def voxels_for(packing, voxels_per_unit_radius, unit=1.0):
    """The solver's voxels_per_radius (nodes per smallest radius) for a spacing of unit / voxels_per_unit_radius."""
    return voxels_per_unit_radius * packing.radii.min() / unit


def rcp_time_step_cap(voxels_per_radius):
    """The 3D random pack's cap per curvature step: 160 x voxels_per_radius^2 (4000 at 5), as dt ~ dx^2."""
    return int(160 * voxels_per_radius ** 2)


def reaching_plane(packing, height):
    """The spheres of a 3D packing whose section by the plane z = ``height`` reaches into the box's x-y face.

    ``cross_section`` keeps every sphere the plane cuts; a sphere centred
    outside the box (a periodic image of ``random_close_packing``) may reach
    into the box in 3D while its section disk lies wholly outside, which
    ``Packing`` refuses.
    """
    offset = packing.centres[:, 2] - height
    radius = np.sqrt(np.clip(packing.radii ** 2 - offset ** 2, 0.0, None))
    xy = packing.centres[:, :2]
    nearest = np.clip(xy, packing.box[0, :2], packing.box[1, :2])
    keep = (np.abs(offset) >= packing.radii) | (np.linalg.norm(xy - nearest, axis=1) < radius)
    return Packing(packing.centres[keep], packing.radii[keep], packing.box)

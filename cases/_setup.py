"""What several kinematic cases choose alike: the sample's section, the grid, the cap per curvature step."""
import numpy as np

from lsmpqs.packing import Packing


def solver_voxels_per_radius(packing, voxels_per_sphere_radius):
    """The solver's voxels_per_radius (nodes per smallest radius) for a grid spacing of 1 / voxels_per_sphere_radius.

    The 2D section and the hcp crystal are built of unit spheres but hold
    smaller grains (disks the plane cuts off the spheres' centres, the shrunk
    defect sphere), so their grid is set per sphere radius, a unit length.
    """
    return voxels_per_sphere_radius * packing.radii.min()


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

"""What fills the space a moved grain vacated.

``VACATED_SPACE`` names the choices:

``"touching"`` (default)
    the fluid that touched the grain's surface there: each vacated node
    takes phi from the nearest node of the old pore space.  Gas follows a
    grain it pushes.
``"water"``
    water: vacated nodes keep the positive phi of the grain's old inside,
    which is what re-masking phi = max(phi, psi) alone gives.  Where gas
    touched the grain, the crescent left between gas and grain is water that
    was not there before, and gas enclosing it traps it at the next check.

Neither conserves water (docs/kinematic_cases.md: the choice decides the
wetter end in 2D, not in 3D).
"""
from scipy import ndimage

VACATED_SPACE = ("touching", "water")


def check_vacated_space(vacated_space):
    """Raise a ValueError naming the choices if ``vacated_space`` is not one of them."""
    if vacated_space not in VACATED_SPACE:
        raise ValueError(f"vacated_space must be one of {VACATED_SPACE}, got {vacated_space!r}")


def fill_vacated(phi, old_solid, psi, vacated_space):
    """Fill (in place) the nodes of ``phi`` inside the old grains (``old_solid``) that the new ``psi`` frees."""
    if vacated_space == "touching":
        vacated = old_solid & (psi < 0)
        if vacated.any():
            nearest_pore = ndimage.distance_transform_edt(old_solid, return_distances=False, return_indices=True)
            phi[vacated] = phi[tuple(axis[vacated] for axis in nearest_pore)]

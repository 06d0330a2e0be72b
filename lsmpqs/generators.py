"""Packings to drain: random and random close packs, sections of them, lattices with a defect, hcp.

Every generator returns a ``Packing``, whose checks (no overlaps beyond a
centre, no grains outside the box) apply to what it builds.
"""
import numpy as np

from .packing import Packing, PackingError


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
    dropped (they would only be resolved by a finer grid), and so are disks
    that do not reach into the 2D box (a sphere centred outside the box can
    reach into it while its section does not).
    """
    if packing.dim != 3:
        raise PackingError("cross_section needs a 3D packing")
    offset = packing.centres[:, 2] - height
    keep = np.abs(offset) < packing.radii
    centres = packing.centres[keep, :2]
    radii = np.sqrt(packing.radii[keep] ** 2 - offset[keep] ** 2)
    lower, upper = packing.box[:, :2]
    outside = np.linalg.norm(np.maximum(np.maximum(lower - centres, centres - upper), 0.0), axis=1)
    chosen = (radii >= min_radius) & (outside < radii)
    if not chosen.any():
        raise PackingError(f"the plane z = {height:g} cuts no grain of radius {min_radius:g} or more in the box")
    return Packing(centres[chosen], radii[chosen], packing.box[:, :2])


def triangular_lattice(n_columns=8, n_rows=5, half_gap=0.1, radius=1.0, defect_row=None,
                       defect_offset=(0.0, 0.1), clearance=None):
    """Equal disks on a regular triangular lattice, one of them (M) offset at the inlet (report, Fig. 2).

    Columns are vertical: column i sits at ``x = x_0 + i * a sqrt(3) / 2``, its
    disks at ``y = j a`` (even i) or ``(j + 1/2) a`` (odd i), ``a = 2 (radius +
    half_gap)``, so every neighbouring pair is separated by a throat of half-gap
    ``half_gap`` (entry curvature 1 / half_gap, docs/physics.md).  Along y the box
    runs through the centres of the first and last disk of the even columns:
    those mirror planes are symmetry lines of the lattice, so the box stands
    for a lattice unbounded in y.  Along x it runs through the centres of the
    first and last column (the default): the inlet face is then the face of
    a semi-infinite lattice and gas enters straight into the throats between
    the disks of column 0.  With ``clearance`` it runs instead from
    ``clearance`` in front of the first disk surfaces to ``clearance`` behind
    the last ones.

    Parameters
    ----------
    n_columns : int
        Columns of disks from the inlet (x-) to the outlet (x+).
    n_rows : int
        Lattice periods along y (even columns hold n_rows + 1 disks, the two end
        ones cut in half by the mirror planes; odd columns hold n_rows).
    half_gap : float
        Half the gap between neighbouring disks.
    radius : float
    defect_row : int, optional
        Row j of the disk of column 0 that is offset (default: the middle one,
        ``n_rows // 2``).  Column 0 is listed first, so its index in the
        packing is j.  Not one of the two mirror-cut disks.
    defect_offset : (float, float)
        Displacement of the defect disk; it may not make M overlap a neighbour.
    clearance : float, optional
        Free space between the inlet/outlet faces and the nearest disk surfaces
        (default: none, the faces pass through the end columns' centres).

    Returns
    -------
    Packing
    """
    if n_columns < 2 or n_rows < 2:
        raise PackingError("the lattice needs at least 2 columns and 2 rows")
    if half_gap <= 0:
        raise PackingError(f"half_gap must be positive (touching disks close every 2D throat), got {half_gap}")
    a = 2.0 * (radius + half_gap)
    column_step = a * np.sqrt(3.0) / 2.0
    x_first = 0.0 if clearance is None else radius + clearance
    centres = []
    for i in range(n_columns):
        rows = np.arange(n_rows + 1) if i % 2 == 0 else np.arange(n_rows) + 0.5
        centres += [[x_first + i * column_step, a * j] for j in rows]
    centres = np.array(centres)
    defect_row = n_rows // 2 if defect_row is None else int(defect_row)
    if not 0 < defect_row < n_rows:
        raise PackingError(f"defect_row must lie strictly between 0 and {n_rows} (the mirror-cut disks), got {defect_row}")
    centres[defect_row] += np.asarray(defect_offset, dtype=float)
    others = np.delete(centres, defect_row, axis=0)
    if np.linalg.norm(others - centres[defect_row], axis=1).min() < 2.0 * radius:
        raise PackingError(f"defect offset {list(defect_offset)} makes disk M overlap a neighbour")
    x_last = x_first + (n_columns - 1) * column_step
    box = [[0.0, 0.0], [x_last if clearance is None else x_last + radius + clearance, a * n_rows]]
    return Packing(centres, np.full(len(centres), float(radius)), box)


# The plane orientations of the crystal as ``hcp_packing`` lays it out, by their normals: the close-packed
# layers (x-y), and the planes through each of the layers' three row directions (y, and y turned by +-60 degrees)
HCP_PLANE_NORMALS = {"close-packed layers": (0.0, 0.0, 1.0), "planes along the y rows": (1.0, 0.0, 0.0),
                     "planes along the +60-degree rows": (0.5, -np.sqrt(3.0) / 2.0, 0.0),
                     "planes along the -60-degree rows": (0.5, np.sqrt(3.0) / 2.0, 0.0)}


def hcp_packing(n_x=4, n_y=3, n_layers=3, radius=1.0, gap=0.0, defect=None, defect_shift=(0.0, 0.15, 0.0),
                defect_scale=0.8, clearance=None):
    """Equal spheres in hexagonal close packing, one defect sphere at the inlet moved and shrunk (report, Fig. 8).

    Close-packed layers lie in x-y planes and are stacked ABAB along z, the
    layers a distance ``d sqrt(2/3)`` apart, ``d = 2 radius + gap`` the
    nearest-neighbour distance.  In a layer, rows run along y (spheres ``d``
    apart) and follow each other along x, the flow direction, ``d sqrt(3)/2``
    apart, each row shifted by ``d / 2`` along y from the previous; layer B is
    shifted by ``(d / (2 sqrt 3), d / 2)`` from layer A.  The y faces pass
    through sphere centres and the z faces through the first and last layer:
    all of them are mirror planes of the hcp lattice, so the box stands for an
    unbounded crystal across the flow.  Along x the box runs through the
    centres of the first and the last row of the A layers (the default: the
    inlet face is the face of a semi-infinite crystal), or from ``clearance``
    in front of the first sphere surfaces to ``clearance`` behind the last
    ones.

    Parameters
    ----------
    n_x : int
        Rows along x (flow direction).
    n_y : int
        Lattice periods ``d`` along y.
    n_layers : int
        Close-packed layers along z (at least 2).
    radius, gap : float
        Sphere radius and gap between neighbours (0: touching, the report's hcp).
    defect : int, optional
        Index of the defect sphere; default the sphere of the first row of
        layer ``n_layers // 2`` nearest the middle of the box in y.
    defect_shift : (float, float, float)
        Displacement of the defect sphere, as a fraction of ``radius``.
    defect_scale : float
        Its radius is ``defect_scale * radius``.
    clearance : float, optional
        Free space between the inlet/outlet faces and the nearest sphere
        surfaces (default: none, see above).

    Returns
    -------
    Packing

    See Also
    --------
    HCP_PLANE_NORMALS : the crystal's plane orientations in this layout.
    """
    if n_x < 2 or n_y < 1 or n_layers < 2:
        raise PackingError("the hcp block needs at least 2 rows, 1 period across and 2 layers")
    if not 0 < defect_scale <= 1:
        raise PackingError(f"defect_scale must lie in (0, 1], got {defect_scale}")
    d = 2.0 * radius + gap
    row_step = d * np.sqrt(3.0) / 2.0
    layer_step = d * np.sqrt(2.0 / 3.0)
    centres = []
    for k in range(n_layers):
        shift_x, shift_y = (d / (2.0 * np.sqrt(3.0)), d / 2.0) if k % 2 else (0.0, 0.0)
        for i in range(n_x):
            y0 = (shift_y + (d / 2.0 if i % 2 else 0.0)) % d
            for y in np.arange(y0, n_y * d + 1e-9, d):
                centres.append([i * row_step + shift_x, y, k * layer_step])
    centres = np.array(centres)
    if clearance is not None:
        centres[:, 0] += radius + clearance
    radii = np.full(len(centres), float(radius))
    if defect is None:
        middle = centres[:, 2] == (n_layers // 2) * layer_step
        first = middle & (np.abs(centres[:, 0] - centres[middle, 0].min()) < 1e-9)
        candidates = np.flatnonzero(first)
        defect = int(candidates[np.argmin(np.abs(centres[candidates, 1] - n_y * d / 2.0))])
    centres[defect] += np.asarray(defect_shift, dtype=float) * radius
    radii[defect] *= defect_scale
    x_end = (n_x - 1) * row_step if clearance is None else centres[:, 0].max() + radius + clearance
    box = [[0.0, 0.0, 0.0], [x_end, n_y * d, (n_layers - 1) * layer_step]]
    return Packing(centres, radii, box)


def remove_near(packing, point, count):
    """The packing without the ``count`` grains whose centres lie nearest ``point`` (e.g. an opening at the inlet).

    Returns
    -------
    packing : Packing
    removed : ndarray of int
        Indices of the removed grains in the original packing.
    """
    if not 0 <= count < packing.n_grains:
        raise PackingError(f"cannot remove {count} of {packing.n_grains} grains")
    distance = np.linalg.norm(packing.centres - np.asarray(point, dtype=float), axis=1)
    removed = np.sort(np.argsort(distance, kind="stable")[:count])
    keep = np.setdiff1d(np.arange(packing.n_grains), removed)
    return Packing(packing.centres[keep], packing.radii[keep], packing.box), removed


def random_close_packing(side, dim=3, solid_fraction=0.6, radius_range=(1.0, 1.0), seed=0, tolerance=0.01,
                         max_sweeps=20000):
    """A cubic (square) sample of a dense random packing, with no thinning at the box faces.

    Grains are placed at random in a periodic cell of side ``side`` and pushed
    apart (minimum-image pairs) while their radii grow from 70 % to full size,
    until no two overlap by more than ``tolerance`` times the smaller radius.
    The sample is the cell itself, with every periodic image that reaches into
    it: inside the box the pore space is that of the bulk packing, unlike
    ``random_packing``, whose centres are drawn inside the box, so that the
    grains crossing its faces leave a loose layer along every face (a 7-radius
    cube of it at solid fraction 0.64 holds 46 % solid).  Images centred
    outside the box stay put under the kinematic rule, which refuses moves
    that leave the box.  Reproducible: the same arguments give the same
    packing.

    Parameters
    ----------
    side : float
        Box side, in the radius unit.
    dim : {2, 3}
    solid_fraction : float
        Volume (area) fraction of the periodic cell taken by grains; it sets
        the number of grains.  Random close packing of equal spheres is 0.64;
        up to about 0.62 the overlap removal converges in seconds.
    radius_range : (float, float)
        Radii uniform in this range.
    seed : int
    tolerance : float
    max_sweeps : int

    Returns
    -------
    Packing
    """
    from scipy.spatial import cKDTree

    if dim not in (2, 3):
        raise PackingError(f"dim must be 2 or 3, got {dim}")
    rng = np.random.default_rng(seed)
    unit = np.pi if dim == 2 else 4.0 / 3.0 * np.pi
    mean_power = np.mean(rng.uniform(radius_range[0], radius_range[1], 10000) ** dim)
    n = int(round(solid_fraction * side ** dim / (unit * mean_power)))
    if n < 1:
        raise PackingError(f"a box of side {side:g} holds no grain of radius {radius_range[1]:g}")
    radii = rng.uniform(radius_range[0], radius_range[1], n)
    centres = rng.uniform(0.0, side, (n, dim))
    scale = 0.7
    for _ in range(max_sweeps):
        r = radii * scale
        tree = cKDTree(centres, boxsize=side)
        pairs = tree.query_pairs(2.0 * r.max(), output_type="ndarray")
        i, j = pairs[:, 0], pairs[:, 1]
        delta = centres[j] - centres[i]
        delta -= side * np.round(delta / side)
        distance = np.maximum(np.linalg.norm(delta, axis=1), 1e-12)
        overlap = r[i] + r[j] - distance
        worst = np.max(overlap / np.minimum(r[i], r[j]), initial=0.0)
        if worst <= tolerance:
            if scale == 1.0:
                break
            scale = min(1.0, scale * 1.002)
            continue
        touching = overlap > 0
        push = (0.5 * overlap[touching] / distance[touching])[:, None] * delta[touching]
        np.add.at(centres, i[touching], -push)
        np.add.at(centres, j[touching], push)
        centres = np.mod(centres, side)
    else:
        raise PackingError(f"could not remove the overlaps of {n} grains at solid fraction {solid_fraction:g} "
                           f"in {max_sweeps} sweeps; lower the solid fraction")
    shifts = np.array(np.meshgrid(*[[-1, 0, 1]] * dim, indexing="ij")).reshape(dim, -1).T * side
    images = (centres[None, :, :] + shifts[:, None, :]).reshape(-1, dim)
    image_radii = np.tile(radii, len(shifts))
    nearest = np.clip(images, 0.0, side)
    inside = np.linalg.norm(images - nearest, axis=1) < image_radii
    # the grains centred in the box first, in generation order, then the images reaching in
    home = np.repeat(np.all(shifts == 0, axis=1), n)
    order = np.concatenate([np.flatnonzero(inside & home), np.flatnonzero(inside & ~home)])
    return Packing(images[order], image_radii[order], [[0.0] * dim, [float(side)] * dim])

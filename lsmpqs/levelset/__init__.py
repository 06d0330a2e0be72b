"""Level-set numerics: padded fields, upwind and central stencils, PQS motion, reinitialisation, contact angle."""
from .padded import GHOST, PaddedLayout
from .stencils import SCHEMES
from .advance import RUNGE_KUTTA_STAGES, cfl_time_step, curvature_at, pqs_stage
from .reinitialise import reinitialise_step, subcell_distances
from .band import clamp_nodes, gradient_drift, interface_displacement, nodes_near, nodes_within
from .wetting import continue_into_solid, solid_normals

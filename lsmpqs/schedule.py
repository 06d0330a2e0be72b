"""Curvature schedules: the imposed curvatures of a drainage (rising) or an imbibition (falling)."""
import numpy as np

def parse_schedule(text, direction):
    """Curvatures from 'START:STOP:STEP' (STOP included when the steps land on it).

    ``direction`` is +1 for drainage (C must rise) and -1 for imbibition.
    """
    try:
        start, stop, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"curvature schedule '{text}' is not START:STOP:STEP") from None
    return curvature_schedule(start, stop, step, direction)

def curvature_schedule(start, stop, step, direction):
    """Validated array of curvatures from start to stop by step."""
    process = "drainage" if direction > 0 else "imbibition"
    if not all(np.isfinite([start, stop, step])):
        raise ValueError("the curvature schedule has a non-finite value")
    if step == 0:
        raise ValueError("the curvature step is zero")
    if np.sign(step) != direction or np.sign(stop - start) not in (0, direction):
        need = "rise (START < STOP, STEP > 0)" if direction > 0 else "fall (START > STOP, STEP < 0)"
        raise ValueError(f"in {process} the curvature must {need}; got {start:g}:{stop:g}:{step:g}")
    count = int(np.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(count)

"""Scene: effects, what each needs, and the round trip through HDF5 attributes."""
import h5py
import numpy as np
import pytest

from lsmpqs.scene import Scene, SceneError
from lsmpqs.settings import SolverSettings

DEM = dict(mobility="dem", dimension=2, gamma=0.05, young=1e8, density=2650.0)


def full_dem():
    return Scene(**DEM, surface_tension=True, friction=True, friction_angle=30.0, cohesion=True, c0=1e5,
                 gravity=True, gravity_vector=(0.0, -9.81), contact_angle=20.0)


def test_effects_lists_what_is_on():
    assert Scene("fixed", 2).effects() == ["gas_pressure", "trapping"]
    assert Scene("fixed", 2, gas_pressure=False, trapping=False).effects() == []
    assert Scene("kinematic", 3, k0=2.0).effects() == ["kinematic", "gas_pressure", "trapping"]
    assert full_dem().effects() == ["dem", "gas_pressure", "surface_tension", "gravity", "friction", "cohesion",
                                    "trapping", "contact_angle"]


@pytest.mark.parametrize("kwargs, message", [
    (dict(mobility="fixed", dimension=2, surface_tension=True), "surface_tension needs gamma"),
    (dict(mobility="kinematic", dimension=2), "mobility 'kinematic' needs k0"),
    (dict(mobility="dem", dimension=2, gamma=0.05, density=2650.0), "mobility 'dem' needs young"),
    (dict(mobility="dem", dimension=2, gamma=0.05, young=1e8), "mobility 'dem' needs density"),
    (dict(mobility="dem", dimension=2, young=1e8, density=2650.0), "gas_pressure with mobility 'dem' needs gamma"),
    (dict(DEM, friction=True), "friction needs friction_angle"),
    (dict(DEM, cohesion=True), "cohesion needs c0"),
    (dict(DEM, gravity=True), "gravity needs gravity_vector"),
    (dict(mobility="fixed", dimension=2, cohesion=True, c0=1e5), "cohesion acts on grains only in the DEM"),
    (dict(mobility="kinematic", dimension=2, k0=1.0, friction=True, friction_angle=30.0), "friction acts on grains"),
    (dict(mobility="fixed", dimension=2, gravity=True, gravity_vector=(0, -9.81)), "gravity acts on grains"),
    (dict(mobility="rigid", dimension=2), "mobility must be one of"),
    (dict(mobility="fixed", dimension=1), "dimension must be 2 or 3"),
    (dict(DEM, gamma=-1.0), "gamma must be a positive number"),
    (dict(DEM, young=float("nan")), "young must be a positive number"),
    (dict(DEM, friction=True, friction_angle=95.0), "friction_angle must be in"),
    (dict(mobility="fixed", dimension=2, contact_angle=120.0), "contact_angle"),
    (dict(DEM, gravity=True, gravity_vector=(0.0, 0.0, -9.81)), "gravity_vector needs 2"),
    (dict(DEM, gravity=True, gravity_vector=9.81), "gravity_vector must be a sequence"),
    (dict(mobility="fixed", dimension=2, cohesion_scaling="linear"), "cohesion_scaling"),
    (dict(mobility="fixed", dimension=2, trapping=1), "trapping must be True or False"),
    (dict(mobility="kinematic", dimension=2, k0=1.0, rigid_fraction=1.5), "rigid_fraction"),
])
def test_an_effect_without_what_it_needs_is_an_error(kwargs, message):
    with pytest.raises(SceneError, match=message):
        Scene(**kwargs)


def test_parameters_of_effects_that_are_off_are_kept_and_allowed():
    s = Scene("fixed", 2, friction_angle=30.0, c0=1e5, young=1e8)
    assert s.effects() == ["gas_pressure", "trapping"] and s.c0 == 1e5


def test_cohesion_inversely_proportional_to_radius():
    radii = np.array([1.0, 1.5, 2.0]) * 1e-6
    s = Scene(**DEM, cohesion=True, c0=1e5)
    assert np.allclose(s.cohesion_of(radii), [1e5, 1e5 / 1.5, 5e4])
    assert np.allclose(Scene(**DEM, cohesion=True, c0=1e5, cohesion_radius=2e-6).cohesion_of(radii),
                       [2e5, 2e5 / 1.5, 1e5])
    assert np.allclose(Scene(**DEM, cohesion=True, c0=1e5, cohesion_scaling="uniform").cohesion_of(radii), 1e5)
    with pytest.raises(SceneError, match="cohesion off"):
        Scene(**DEM).cohesion_of(radii)


@pytest.mark.parametrize("scene", [Scene("fixed", 2), Scene("kinematic", 3, k0=2.0, rigid_fraction=0.7),
                                   full_dem(), Scene(**DEM, cohesion=True, c0=3.0, cohesion_radius=1e-6)])
def test_attrs_round_trip_through_hdf5(scene, tmp_path):
    with h5py.File(tmp_path / "run.h5", "w") as f:
        f.attrs.update(scene.to_attrs())
    with h5py.File(tmp_path / "run.h5", "r") as f:
        back = Scene.from_attrs(dict(f.attrs))
    assert back == scene
    assert Scene.from_json(scene.to_json()) == scene


def test_unknown_attrs_are_an_error():
    attrs = Scene("fixed", 2).to_attrs()
    attrs["viscosity"] = 1e-3
    with pytest.raises(SceneError, match="unknown scene attributes.*viscosity"):
        Scene.from_attrs(attrs)


def test_scene_is_frozen():
    with pytest.raises(AttributeError):
        Scene("fixed", 2).mobility = "dem"


def test_the_scene_gives_the_solver_settings_and_the_grain_models():
    """Trapping, gamma, the contact angle (degrees in the scene and the grain models), k0 and R_f: one place."""
    from lsmpqs.grains import FixedGrains, KinematicGrains
    from lsmpqs.kinematic import KinematicRule

    scene = Scene("kinematic", 2, trapping=False, gamma=0.05, contact_angle=30.0, k0=0.2, rigid_fraction=0.7,
                  pinned=(3,), vacated_space="water")
    assert scene.solver_settings(max_time_steps=100) == SolverSettings(max_time_steps=100)
    with pytest.raises(SceneError, match="trapping is an effect of the scene"):
        scene.solver_settings(trapping=True)
    # the scene's force switches: gas pressure on, surface tension off by default
    assert scene.fixed_grains() == FixedGrains(0.05, 30.0, gas_pressure=True, surface_tension=False)
    assert scene.grain_model() == KinematicGrains(0.05, 30.0, True, False,
                                                  rule=KinematicRule(0.2, 0.7, (3,), "water"))
    assert Scene("fixed", 3).grain_model() == FixedGrains(surface_tension=False)  # no gamma: units of gamma
    with pytest.raises(SceneError, match="in YADE"):
        Scene("dem", 3, gamma=0.05, young=1e8, density=2650.0).grain_model()
    with pytest.raises(SceneError, match="vacated_space"):
        Scene("kinematic", 2, k0=0.2, vacated_space="air")


def test_grain_models_read_back_in_degrees_also_from_run_files_that_stored_radians():
    """Run files store the contact angle in degrees; older ones stored radians under another key."""
    from lsmpqs.grains import FixedGrains, KinematicGrains, from_json
    from lsmpqs.kinematic import KinematicRule

    for model in (FixedGrains(0.05, 30.0), KinematicGrains(0.05, 30.0, rule=KinematicRule(0.2, 0.7, (3,), "water"))):
        assert from_json(model.to_json()) == model
    old = '{"name": "fixed", "gamma": 0.05, "contact_angle": 0.5235987755982988}'   # pi / 6
    assert from_json(old).contact_angle == pytest.approx(30.0, rel=1e-12)

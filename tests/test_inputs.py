"""Bad input gets a clear error that says what is wrong."""
import re

import numpy as np
import pytest

from lsmpqs import Packing, PackingError, PQSSolver, SolverSettings, curvature_schedule, parse_schedule, read_text
from lsmpqs.cli import main

BOX = [[0.0, 0.0], [4.0, 2.0]]


@pytest.mark.parametrize("centres, radii, box, message", [
    (np.empty((0, 2)), [], BOX, "empty"),
    ([[1.0, np.nan]], [0.5], BOX, "not finite"),
    ([[1.0, 1.0]], [-0.5], BOX, "radius"),
    ([[1.0, 1.0]], [0.0], BOX, "radius"),
    ([[9.0, 1.0]], [0.5], BOX, "wholly outside"),
    ([[1.0, 1.0]], [0.5], [[0.0, 0.0], [0.0, 2.0]], "no extent"),
    ([[1.0, 1.0]], [0.5, 0.5], BOX, "2 radii"),
    ([[1.0, 1.0]], [0.5], [[0, 0, 0], [1, 1, 1]], "box"),
])
def test_bad_packings_are_refused(centres, radii, box, message):
    with pytest.raises(PackingError, match=message):
        Packing(centres, radii, box)


def test_grains_cut_by_the_box_are_accepted():
    packing = Packing([[0.0, 1.0], [4.2, 1.0]], [0.5, 0.5], BOX)
    assert packing.n_grains == 2


@pytest.mark.parametrize("text, direction, message", [
    ("1:2", +1, "START:STOP:STEP"),
    ("1:5:0", +1, "zero"),
    ("5:1:0.5", +1, "must rise"),
    ("1:5:-0.5", -1, "must fall"),
    ("1:nan:0.5", +1, "non-finite"),
])
def test_bad_schedules_are_refused(text, direction, message):
    with pytest.raises(ValueError, match=message):
        parse_schedule(text, direction)


def test_schedule_includes_its_end():
    assert np.allclose(curvature_schedule(1.0, 2.0, 0.25, +1), [1.0, 1.25, 1.5, 1.75, 2.0])


def test_solver_refuses_unusable_settings():
    packing = Packing([[2.0, 1.0]], [0.5], BOX)
    with pytest.raises(ValueError, match="at least 2"):
        PQSSolver(packing, voxels_per_radius=1)
    with pytest.raises(ValueError, match="same face"):
        PQSSolver(packing, 4, inlet="x-", outlet="x-")
    with pytest.raises(ValueError, match="does not exist in 2D"):
        PQSSolver(packing, 4, outlet="z+")
    with pytest.raises(ValueError, match="unknown solver settings"):
        SolverSettings.from_dict({"tolerance": 1})
    with pytest.raises(ValueError, match="scheme"):
        SolverSettings(scheme="upwind1")


def test_packing_file_errors(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("#format x_y_r\n0 0 1\n")
    with pytest.raises(PackingError, match="x_y_z_r"):
        read_text(bad)
    bad.write_text("#format x_y_z_r\n0 0 0\n")
    with pytest.raises(PackingError, match="expected 'x y z r'"):
        read_text(bad)
    bad.write_text("#format x_y_z_r\n")
    with pytest.raises(PackingError, match="no grains"):
        read_text(bad)


def test_yade_text_format_dimension(tmp_path):
    flat = tmp_path / "flat.txt"
    flat.write_text("#format x_y_z_r\n0 0 0.5 1\n2 0 0.5 1\n")
    assert read_text(flat)[0].shape == (2, 2)
    assert read_text(flat, dim=3)[0].shape == (2, 3)


def test_command_line_reports_bad_input_and_exits_2(tmp_path, capsys):
    packing = tmp_path / "pack.txt"
    packing.write_text("#format x_y_z_r\n9 1 0 0.5\n")
    code = main(["drain", str(packing), "--box", "0,0,4,2", "--curvature", "1:2:0.5",
                 "--voxels-per-radius", "4", "--out", str(tmp_path / "run.h5")])
    assert code == 2
    assert "wholly outside" in capsys.readouterr().err
    packing.write_text("#format x_y_z_r\n1 1 0 0.5\n")
    code = main(["drain", str(packing), "--box", "0,0,0,4,2,1", "--curvature", "1:2:0.5",
                 "--voxels-per-radius", "4", "--out", str(tmp_path / "run.h5")])
    assert code == 2
    assert "2D but --box gives 3D" in capsys.readouterr().err


def test_packing_file_with_a_byte_order_mark_or_not_in_utf8(tmp_path):
    marked = tmp_path / "marked.txt"
    marked.write_bytes(b"\xef\xbb\xbf#format x_y_z_r\n0 0 0 1\n3 0 0 1\n")
    centres, radii = read_text(marked)
    assert centres.tolist() == [[0.0, 0.0], [3.0, 0.0]] and radii.tolist() == [1.0, 1.0]
    latin = tmp_path / "latin.txt"
    latin.write_bytes("#format x_y_z_r\n# r\xe9sum\xe9\n0 0 0 1\n".encode("latin-1"))
    with pytest.raises(PackingError, match=re.escape(f"{latin} is not a UTF-8 text file")):
        read_text(latin)

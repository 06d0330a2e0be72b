"""The command line never loses a file: it refuses what it cannot do before touching any, and says why."""
import json
import shutil

import h5py
import numpy as np
import pytest

from lsmpqs import Packing, PQSSolver, write_text
from lsmpqs.cli import main
from lsmpqs.grains import FixedGrains
from lsmpqs.io import RunFile
from lsmpqs.memory import MemoryWarning, check_memory

PACKING = Packing([[0.0, 0.0], [0.0, 2.6]], [1.0, 1.0], [[-3.0, 0.0], [3.0, 2.6]])
BOX, SCHEDULE, VOXELS = "-3,0,3,2.6", "3:3.2:0.2", "6"
ARGS = ["--box", BOX, "--curvature", SCHEDULE, "--voxels-per-radius", VOXELS, "--quiet"]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A packing file and a finished two-step drainage of it."""
    folder = tmp_path_factory.mktemp("finished")
    write_text(folder / "pack.txt", PACKING)
    assert main(["drain", str(folder / "pack.txt"), *ARGS, "--out", str(folder / "run.h5")]) == 0
    return folder


@pytest.fixture
def run(finished, tmp_path):
    """Copies of the packing and of the finished run in a fresh folder."""
    for name in ("pack.txt", "run.h5"):
        shutil.copyfile(finished / name, tmp_path / name)
    return tmp_path


def _drain(folder, *extra, out="run.h5", args=ARGS):
    return main(["drain", str(folder / "pack.txt"), *args, "--out", str(folder / out), *extra])


def _files(folder):
    """Every file of the folder with its bytes."""
    return {path.name: path.read_bytes() for path in folder.iterdir()}


def test_an_existing_out_is_kept_unless_overwrite(run, capsys):
    (run / "notes.txt").write_text("results I keep\n")
    before = _files(run)
    for out in ("run.h5", "notes.txt"):
        assert _drain(run, out=out) == 2
        assert f"{run / out} exists; give --overwrite to replace it" in capsys.readouterr().err
    assert _files(run) == before
    assert _drain(run, "--overwrite", out="notes.txt") == 0
    with RunFile.open(run / "notes.txt", "r") as replaced:
        assert replaced.completed_steps == 2


@pytest.mark.parametrize("extra", [[], ["--overwrite"], ["--resume"]])
def test_the_packing_is_never_written_over(run, capsys, extra):
    before = _files(run)
    assert _drain(run, *extra, out="pack.txt") == 2
    assert "is the packing file" in capsys.readouterr().err
    assert _files(run) == before


def test_imbibition_never_writes_over_its_drainage_or_an_earlier_imbibition(run, capsys):
    drainage = str(run / "run.h5")
    for extra in ([], ["--overwrite"]):
        assert main(["imbibe", drainage, "--curvature", "3.2:3:-0.2", "--out", drainage, "--quiet", *extra]) == 2
        assert "is the drainage run imbibition starts from" in capsys.readouterr().err
    assert main(["imbibe", drainage, "--curvature", "3.2:3:-0.2", "--quiet"]) == 0
    before = _files(run)
    assert main(["imbibe", drainage, "--curvature", "3.2:3:-0.1", "--quiet"]) == 2
    assert "run-imbibition.h5 exists; give --overwrite" in capsys.readouterr().err
    assert _files(run) == before
    assert main(["imbibe", drainage, "--curvature", "3.2:3:-0.1", "--quiet", "--overwrite"]) == 0
    with RunFile.open(run / "run-imbibition.h5", "r") as imbibition:
        assert imbibition.completed_steps == 3


@pytest.mark.parametrize("change, message", [
    (["--gamma", "-1"], "--gamma must be finite and positive, got -1"),
    (["--gamma", "nan"], "--gamma must be finite and positive, got nan"),
    (["--field-stride", "0"], "--field-stride must be at least 1"),
    (["--field-stride", "-1"], "--field-stride must be at least 1"),
    (["--voxels-per-radius", "inf"], "--voxels-per-radius must be a finite number of at least 2, got inf"),
    (["--voxels-per-radius", "nan"], "--voxels-per-radius must be a finite number of at least 2, got nan"),
    (["--speed-tolerance", "0"], "--speed-tolerance must be finite and positive"),
    (["--rigid-fraction", "0.8"], "--rigid-fraction only applies with --grains kinematic"),
    (["--grains", "kinematic", "--k0", "nan"], "--k0 must be finite and positive"),
    (["--grains", "kinematic", "--k0", "0.1", "--rigid-fraction", "1.5"], "--rigid-fraction must lie in (0, 1]"),
    (["--resume"], "--resume continues --out and --overwrite replaces it"),
    (["--curvature", "2.5:4.2:1e-12"], "has 1.7e+12 steps"),
    (["--voxels-per-radius", "1e4"], "lower --voxels-per-radius"),
    (["--max-memory", "100K"], "or raise --max-memory"),
    (["--inlet", "q+"], "unknown face 'q+'"),
])
def test_bad_options_are_refused_before_any_file_is_touched(run, capsys, change, message):
    """Each bad option against an existing --out that --overwrite would replace: nothing changes."""
    before = _files(run)
    assert _drain(run, "--overwrite", *change) == 2
    assert message in capsys.readouterr().err
    assert _files(run) == before


def test_an_empty_out_is_refused(run, capsys):
    before = _files(run)
    assert main(["drain", str(run / "pack.txt"), *ARGS, "--out", ""]) == 2
    assert "--out is empty" in capsys.readouterr().err
    assert main(["imbibe", str(run / "run.h5"), "--curvature", "3.2:3:-0.2", "--out", ""]) == 2
    assert "--out is empty" in capsys.readouterr().err
    assert _files(run) == before


def _replace(args, option, value):
    i = args.index(option)
    return args[:i + 1] + [value] + args[i + 2:]


@pytest.mark.parametrize("change, message", [
    (["--box", "-3,0,3,2.5"], "--box: run -3,0,3,2.6, now -3,0,3,2.5"),
    (["--voxels-per-radius", "7"], "--voxels-per-radius: run 6, now 7"),
    (["--curvature", "3:3.4:0.2"], "another curvature schedule"),
    (["--no-trapping"], "--no-trapping: run trapping = True, now False"),
    (["--scheme", "eno2"], "--scheme: run scheme = 'weno5', now 'eno2'"),
    (["--speed-tolerance", "0.02"], "--speed-tolerance: run speed_tolerance = 0.01, now 0.02"),
    (["--inlet", "y-", "--outlet", "y+"], "--inlet: run x-, now y-; --outlet: run x+, now y+"),
    (["--gamma", "2"], "--gamma: run 1.0, now 2.0"),
    (["--grains", "kinematic", "--k0", "0.1"], "--grains: run 'fixed', now 'kinematic'"),
    (["--field-stride", "2"], "--field-stride: run 1, now 2"),
    ("moved disk", "is not the one the run started from"),
])
def test_resume_refuses_other_input_and_names_what_differs(run, capsys, change, message):
    args, extra = ARGS, []
    if change == "moved disk":
        write_text(run / "pack.txt", PACKING.moved([[0.0, 0.0], [0.1, 2.6]]))
    elif change[0] in ARGS:
        args = _replace(ARGS, *change)
    else:
        extra = change
    before = _files(run)
    assert _drain(run, "--resume", *extra, args=args) == 2
    err = capsys.readouterr().err
    assert message in err and "was run with other input than this --resume gives" in err, err
    assert _files(run) == before


def test_resume_needs_the_packing(run, capsys):
    (run / "pack.txt").unlink()
    before = _files(run)
    assert _drain(run, "--resume") == 2
    assert "pack.txt" in capsys.readouterr().err
    assert _files(run) == before


def test_imbibition_refuses_a_run_it_cannot_start_from(run, capsys):
    empty = run / "empty.h5"
    RunFile.create(empty, PQSSolver(PACKING, 6), "drainage", [3.0, 3.2], FixedGrains()).close()
    before = _files(run)
    assert main(["imbibe", str(empty), "--curvature", "3:2:-0.5", "--quiet"]) == 2
    assert f"{empty} has no completed step" in capsys.readouterr().err
    assert main(["imbibe", str(run / "run.h5"), "--curvature", "3.4:3:-0.2", "--quiet"]) == 2
    assert "must start at or below the last curvature" in capsys.readouterr().err
    assert _files(run) == before


def _foreign(path):
    with h5py.File(path, "w") as f:
        f["data"] = np.arange(3)


def _no_phi(path):
    with h5py.File(path, "r+") as f:
        del f["fields/phi"]


def _grains_key(path):
    with h5py.File(path, "r+") as f:
        f.attrs["grains"] = json.dumps(json.loads(f.attrs["grains"]) | {"colour": "red"})


def _settings_json(path):
    with h5py.File(path, "r+") as f:
        f.attrs["settings"] = '{"scheme": "weno5",'


def _text(path):
    path.write_text("not a run file\n")


@pytest.mark.parametrize("damage, message", [
    (_foreign, "is not an lsmpqs run file (format attribute None"),
    (_no_phi, "fields/phi missing"),
    (_grains_key, "the attribute 'grains' is not a grain model"),
    (_settings_json, "the attribute 'settings' is not valid solver settings"),
    (_text, "cannot open run file"),
])
@pytest.mark.parametrize("command", ["imbibe", "resume"])
def test_a_foreign_or_damaged_run_file_is_named(run, capsys, damage, message, command):
    path = run / "run.h5"
    damage(path)
    before = _files(run)
    if command == "imbibe":
        code = main(["imbibe", str(path), "--curvature", "3.2:3:-0.2", "--quiet"])
    else:
        code = _drain(run, "--resume")
    err = capsys.readouterr().err
    assert code == 2 and str(path) in err and message in err, err
    assert "Traceback" not in err
    assert _files(run) == before


def test_a_box_without_pore_space_is_refused_and_leaves_no_file(tmp_path, capsys):
    write_text(tmp_path / "pack.txt", Packing([[0.0, 0.0]], [5.0], [[-1.0, -1.0], [1.0, 1.0]]))
    assert main(["drain", str(tmp_path / "pack.txt"), "--box", "-1,-1,1,1", "--curvature", "1:2:1",
                 "--voxels-per-radius", "10", "--out", str(tmp_path / "run.h5")]) == 2
    assert "holds no pore space" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pack.txt"]


def test_memory_estimate_refuses_and_warns():
    with pytest.raises(ValueError, match=r"needs about .* GiB but the --max-memory is .*lower --voxels-per-radius"):
        check_memory(PACKING, 6, max_memory=1e5)
    needed = check_memory(PACKING, 6, max_memory=1e12)
    with pytest.warns(MemoryWarning, match="of the --max-memory"):
        check_memory(PACKING, 6, max_memory=1.5 * needed)
    with pytest.raises(ValueError, match="the available memory"):
        check_memory(PACKING, 1e5)

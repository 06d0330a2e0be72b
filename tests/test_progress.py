"""Progress of long steps: the heartbeat reports the step's own numbers, and only where it is wanted."""
import io
import logging
import re

import pytest

from lsmpqs import Packing, PQSSolver, write_text
from lsmpqs.cli import main
from lsmpqs.progress import Heartbeat, duration, wanted
from lsmpqs.throats import throat_2d

HEARTBEAT = re.compile(r"\.\.\. C = (?P<c>[\d.]+): (?P<steps>\d+) time steps in .*, Sw = (?P<sw>[\d.]+), "
                       r"(interface moving (?P<ratio>[\d.e+-]+)x the speed at rest|interface motion not measured yet"
                       r".*); at most .* left \(cap (?P<cap>\d+) steps\)")


def test_heartbeat_lines_follow_the_step():
    """With a zero interval every check prints: steps rise, Sw stays within the step's range, the cap is the solver's."""
    solver = PQSSolver(throat_2d(1.0, 1.0, half_gap=0.3), 8)
    stream = io.StringIO()
    solver.heartbeat = Heartbeat(interval=0.0, stream=stream)
    before = solver.water_saturation()
    record = solver.equilibrate(2.5)
    lines = [HEARTBEAT.search(line) for line in stream.getvalue().splitlines()]
    assert lines and all(lines), stream.getvalue()
    steps = [int(m["steps"]) for m in lines]
    assert steps == sorted(steps) and steps[-1] == record.time_steps  # the last check is the one that converged
    assert all(float(m["c"]) == 2.5 and int(m["cap"]) == 300 * 8 ** 2 for m in lines)
    saturations = [float(m["sw"]) for m in lines]
    assert all(record.water_saturation - 1e-4 <= sw <= before + 1e-4 for sw in saturations)  # drainage: Sw falls
    measured = [float(m["ratio"]) for m in lines if m["ratio"]]
    assert measured and measured[-1] < 0.2 * measured[0]  # the interface slows as it comes to rest


def test_the_heartbeat_waits_for_its_interval():
    solver = PQSSolver(throat_2d(1.0, 1.0, half_gap=0.3), 8)
    stream = io.StringIO()
    solver.heartbeat = Heartbeat(interval=3600.0, stream=stream)
    solver.equilibrate(2.5)
    assert stream.getvalue() == ""


def test_wanted_follows_the_terminal_unless_asked():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    assert wanted(None, io.StringIO()) is False
    assert wanted(None, Terminal()) is True
    assert wanted(True, io.StringIO()) is True and wanted(False, Terminal()) is False
    assert [duration(s) for s in (45, 720, 11520)] == ["45 s", "12 min", "3.2 h"]


@pytest.fixture
def packing_file(tmp_path):
    write_text(tmp_path / "pack.txt", Packing([[0.0, 0.0], [0.0, 2.6]], [1.0, 1.0], [[-3.0, 0.0], [3.0, 2.6]]))
    return tmp_path / "pack.txt"


def _drain(packing_file, *options):
    return main(["drain", str(packing_file), "--box", "-3,0,3,2.6", "--curvature", "3:3.2:0.2",
                 "--voxels-per-radius", "6", "--out", str(packing_file.parent / "run.h5"), *options])


def test_verbose_prints_the_solver_log_and_quiet_nothing(packing_file, capsys):
    assert _drain(packing_file, "--quiet") == 0
    assert capsys.readouterr().err == ""
    assert _drain(packing_file, "--overwrite", "-v") == 0
    err = capsys.readouterr().err
    assert re.search(r"lsmpqs\.pqs: C=3 step \d+: moved", err), err  # every steady-state check
    assert "[  2/2] C =" in err
    logger = logging.getLogger("lsmpqs")  # -v is for that command only, not for the rest of the process
    assert logger.level == logging.NOTSET and not logger.handlers
    assert _drain(packing_file, "--overwrite", "--quiet") == 0
    assert capsys.readouterr().err == ""


def test_quiet_and_progress_together_are_refused(packing_file, capsys):
    assert _drain(packing_file, "--quiet", "--progress") == 2
    assert "--quiet turns progress lines off and --progress on" in capsys.readouterr().err
    assert not (packing_file.parent / "run.h5").exists()

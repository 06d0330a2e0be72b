"""A drain stopped at any HDF5 write of one step resumes bit for bit or refuses; a damaged file is reported.

A kill (SIGKILL, power kept) leaves on disk what the HDF5 library had
written when it came: the file is copied before every write call of the
step's commit, which is what a kill just before that call leaves.  Ctrl-C
is a KeyboardInterrupt raised from the call itself, after which the code
runs its own clean-up (``finally``, closing the file) as it would.
"""
import shutil

import h5py
import numpy as np
import pytest

from lsmpqs import Packing, write_text
from lsmpqs.cli import main
from lsmpqs.io import RunFile

# two disks across a throat of half-gap 0.3 against the mirror planes y = 0 and y = 2.6: entry C 3.33
PACKING = Packing([[0.0, 0.0], [0.0, 2.6]], [1.0, 1.0], [[-3.0, 0.0], [3.0, 2.6]])
ARGS = ["--box", "-3,0,3,2.6", "--curvature", "3:3.6:0.2", "--voxels-per-radius", "8", "--quiet"]
STEPS = 4
STOPPED = 3  # the write of the fourth step, after the gas has broken through at the third
TIMINGS = {"wall_seconds", "levelset_seconds", "reinit_seconds", "connectivity_seconds", "forces_seconds",
           "motion_seconds"}
WRITES = [(h5py.Group, "create_group"), (h5py.Group, "create_dataset"), (h5py.Group, "__setitem__"),
          (h5py.Group, "__delitem__"), (h5py.Group, "move"), (h5py.Dataset, "__setitem__"),
          (h5py.Dataset, "resize"), (h5py.AttributeManager, "__setitem__"),
          (h5py.AttributeManager, "__delitem__"), (h5py.File, "flush")]


class Calls:
    """Counts the HDF5 write calls of the step ``STOPPED`` write and lets ``action(n)`` act before call n."""

    def __init__(self, monkeypatch, action):
        self.count, self.action, self.active = 0, action, False
        for owner, name in WRITES:
            monkeypatch.setattr(owner, name, self._wrap(getattr(owner, name)))
        append = RunFile.append

        def counted_append(run_file, *args):
            self.active = run_file.completed_steps == STOPPED
            try:
                return append(run_file, *args)
            finally:
                self.active = False
        monkeypatch.setattr(RunFile, "append", counted_append)

    def _wrap(self, method):
        def wrapped(*args, **kwargs):
            if self.active:
                self.count += 1
                self.action(self.count - 1)
            return method(*args, **kwargs)
        return wrapped


def _view(path):
    """What a reader sees: steps (timings left out) and fields through the documented paths, snapshots."""
    with h5py.File(path, "r") as f:
        steps = {k: f["steps"][k][...] for k in f["steps"] if k not in TIMINGS}
        fields = {k: f["fields"][k][...] for k in f["fields"]}
        snapshots = {k: f["snapshots"][k][...] for k in f["snapshots"]}
    return steps, fields, snapshots


def _same(a, b):
    return all(part_a.keys() == part_b.keys() and all(np.array_equal(part_a[k], part_b[k]) for k in part_a)
               for part_a, part_b in zip(a, b))


def _drain(tmp_path, out, *extra):
    return main(["drain", str(tmp_path / "pack.txt"), *ARGS, "--out", str(out), *extra])


def _reads_as(path, states):
    """The number of completed steps the file reads as, checked to be exactly that run's state."""
    with RunFile.open(path, "r") as run_file:
        done = run_file.completed_steps
    assert done in states, f"{path} reads as {done} steps"
    assert _same(_view(path), states[done]), f"{path} reads as {done} steps but does not hold them"
    return done


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """The uninterrupted run, and copies of its file just before each write call of step ``STOPPED``."""
    tmp_path = tmp_path_factory.mktemp("killed")
    write_text(tmp_path / "pack.txt", PACKING)
    out = tmp_path / "run.h5"
    copies = []

    def copy(n):
        copies.append(tmp_path / f"killed-{n:02d}.h5")
        shutil.copyfile(out, copies[-1])
    with pytest.MonkeyPatch.context() as monkeypatch:
        Calls(monkeypatch, copy)
        assert _drain(tmp_path, out) == 0
    with RunFile.open(copies[0], "r") as before:
        assert before.completed_steps == STOPPED
    states = {STOPPED: _view(copies[0]), STEPS: _view(out)}
    assert not np.array_equal(states[STOPPED][1]["phi"], states[STEPS][1]["phi"]), \
        "the stopped step does not change phi: a stale phi would go unnoticed"
    return tmp_path, copies, states


def test_a_run_killed_at_any_write_of_a_step_resumes_bit_for_bit(killed, capsys):
    tmp_path, copies, states = killed
    assert len(copies) >= 20, "the step's commit made fewer HDF5 calls than expected: is the hook in place?"
    before = {STOPPED: 0, STEPS: 0}
    for copy in copies:
        before[_reads_as(copy, states)] += 1
        path = tmp_path / f"resumed-{copy.name}"
        shutil.copyfile(copy, path)
        assert _drain(tmp_path, path, "--resume") == 0, capsys.readouterr().err
        assert _same(_view(path), states[STEPS]), f"{path} resumed to another result"
    print(f"killed at {len(copies)} write calls: {before[STOPPED]} read as {STOPPED} steps, {before[STEPS]} "
          f"as {STEPS}; all {len(copies)} resumed bit for bit")
    assert before[STOPPED] == len(copies) - 1, "only the commit's last write may make the step visible"


def test_a_run_stopped_by_ctrl_c_at_any_write_of_a_step_resumes_bit_for_bit(killed, monkeypatch, capsys):
    tmp_path, copies, states = killed
    stop_at = [None]

    def interrupt(n):
        if n == stop_at[0]:
            raise KeyboardInterrupt
    calls = Calls(monkeypatch, interrupt)
    counts = {"resumed": 0, "refused": 0, STOPPED: 0, STEPS: 0}
    for n in range(len(copies) + 5):
        path = tmp_path / f"interrupted-{n:02d}.h5"
        shutil.copyfile(copies[0], path)
        calls.count, stop_at[0] = 0, n
        capsys.readouterr()
        code = _drain(tmp_path, path, "--resume")
        if calls.count <= n:  # the write had fewer calls than n: no stop came
            assert code == 0 and n > 0
            break
        message = capsys.readouterr().err
        assert code == 130, message
        done = _reads_as(path, states)
        counts[done] += 1
        assert f"holds {done} of {STEPS} steps" in message or (done == STEPS and f"all {STEPS} steps" in message), \
            message
        stop_at[0] = None
        code = _drain(tmp_path, path, "--resume")
        message = capsys.readouterr().err
        if code == 0:
            assert _same(_view(path), states[STEPS]), f"{path} resumed to another result"
            counts["resumed"] += 1
        else:
            assert str(path) in message, message
            counts["refused"] += 1
    stops = counts["resumed"] + counts["refused"]
    print(f"Ctrl-C at {stops} write calls: {counts[STOPPED]} left {STOPPED} steps, {counts[STEPS]} {STEPS} steps; "
          f"{counts['resumed']} resumed bit for bit, {counts['refused']} refused")
    assert stops >= 20 and counts["resumed"] == stops


def test_a_damaged_dataset_is_reported_by_name(killed, capsys):
    tmp_path, copies, states = killed
    path = tmp_path / "damaged.h5"
    shutil.copyfile(tmp_path / "run.h5", path)
    with h5py.File(path, "r") as f:
        chunk = f["fields/phi"].id.get_chunk_info(0)
    with open(path, "r+b") as f:
        f.seek(chunk.byte_offset + chunk.size // 2)
        byte = f.read(1)
        f.seek(-1, 1)
        f.write(bytes([byte[0] ^ 0xFF]))
    damaged = path.read_bytes()
    imbibition = tmp_path / "damaged-imbibition.h5"
    assert main(["imbibe", str(path), "--curvature", "3.6:3:-0.2", "--quiet"]) == 2
    message = capsys.readouterr().err
    assert str(path) in message and "fields/phi" in message and "damaged" in message, message
    assert not imbibition.exists()
    assert path.read_bytes() == damaged

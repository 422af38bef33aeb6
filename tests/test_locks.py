"""Locks no other run can take (workflow/scripts/_runlocks.py): per-run records, a run
removes only its own locks, the locks of a provably gone process are cleared, a run whose
files a live run holds is refused in one line."""

import importlib.util
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time

import pytest
from conftest import CONFIGS, ROOT, SNAKEFILE, workdir

spec = importlib.util.spec_from_file_location(
    "railslosh_runlocks", ROOT / "workflow" / "scripts" / "_runlocks.py"
)
runlocks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(runlocks)

TINY = CONFIGS / "tiny.yaml"
TWO = CONFIGS / "two-params.yaml"
SAMPLES = "results/tiny/samples.nc"


@pytest.fixture
def sleeper():
    """A live process of this host (not this one), killed at the end."""
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    yield proc
    proc.kill()
    proc.wait()


def dead_pid():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def record(pid, study="tiny", **over):
    rec = runlocks.this_process(study, pid)
    rec.update(over)
    return rec


# --- the process of a record ------------------------------------------------------------


def test_a_live_process_with_its_own_start_time_is_not_gone(sleeper):
    assert runlocks.process_start(sleeper.pid) is not None
    assert runlocks.gone(record(sleeper.pid)) is None


def test_a_dead_pid_is_gone():
    assert runlocks.gone(record(dead_pid())).endswith("is gone")


def test_a_live_pid_with_another_start_time_is_a_reused_pid(sleeper):
    rec = record(sleeper.pid)
    rec["start"] = str(int(rec["start"]) + 1)
    assert "another process now" in runlocks.gone(rec)


def test_a_record_of_an_earlier_boot_is_gone(sleeper):
    assert "restarted" in runlocks.gone(record(sleeper.pid, boot="not-this-boot"))


def test_a_record_of_another_host_is_never_gone():
    assert runlocks.gone(record(dead_pid(), host=socket.gethostname() + "-elsewhere")) is None


def test_conflicts_follow_snakemakes_rule():
    held = [("input", "tracks/a.yaml"), ("output", "results/a/x.nc")]
    # another study reading the same track and writing its own files: no conflict
    assert runlocks.conflicts(held, {"tracks/a.yaml"}, {"results/b/x.nc"}) == []
    assert runlocks.conflicts(held, {"results/a/x.nc"}, set()) == ["results/a/x.nc"]
    assert runlocks.conflicts(held, set(), {"tracks/a.yaml"}) == ["tracks/a.yaml"]
    # the db backend has one row per file and kind: a shared input conflicts there
    assert runlocks.conflicts(held, {"tracks/a.yaml"}, set(), db=True) == ["tracks/a.yaml"]


# --- clearing stale records (file backend) ----------------------------------------------


def _held(folder, rec, name, files):
    records = runlocks.Records(folder)
    records.lockdir.mkdir(parents=True, exist_ok=True)
    (records.lockdir / name).write_text("\n".join(files) + "\n")
    rec.update(backend="file", locks=[records.file_lock(name)])
    records.write(rec)
    return records


def test_the_record_of_a_dead_pid_is_cleared_with_one_line(tmp_path, sleeper, capsys):
    folder = tmp_path / ".snakemake"
    records = _held(folder, record(dead_pid()), "0.output.lock", [SAMPLES])
    _held(folder, record(sleeper.pid, study="other"), "1.output.lock", ["results/other/s.nc"])
    runlocks.clear_stale(None, records)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "removed the stale lock of an interrupted run" in err[0]
    assert "study 'tiny'" in err[0] and "is gone" in err[0]
    # the live run's lock and record are kept, the dead one's are gone
    assert sorted(p.name for p in records.lockdir.iterdir()) == ["1.output.lock"]
    assert [r["pid"] for r in records.others().values()] == [sleeper.pid]


def test_a_live_pid_with_another_start_time_is_cleared(tmp_path, sleeper, capsys):
    rec = record(sleeper.pid)
    rec["start"] = str(int(rec["start"]) + 1)
    records = _held(tmp_path / ".snakemake", rec, "0.output.lock", [SAMPLES])
    runlocks.clear_stale(None, records)
    assert "another process now" in capsys.readouterr().err
    assert not list(records.lockdir.iterdir()) and not records.others()


def test_a_stale_record_under_this_runs_own_pid_is_cleared(tmp_path, capsys):
    """A killed run's PID, reused by the next run: its record has the same name as this run's
    (host.pid) but another start time; it is cleared before this run writes its own."""
    rec = record(os.getpid())
    rec["start"] = str(int(rec["start"]) - 1)
    records = _held(tmp_path / ".snakemake", rec, "0.output.lock", [SAMPLES])
    runlocks.clear_stale(None, records, record(os.getpid()))
    assert "another process now" in capsys.readouterr().err
    assert not list(records.lockdir.iterdir()) and not records.others()


def test_a_lock_file_a_killed_run_was_about_to_record_is_removed(tmp_path, sleeper):
    """Killed between writing its lock file and recording it: the record names it as pending;
    removed unless a live run claims that name."""
    records = _held(tmp_path / ".snakemake", record(dead_pid()), "0.output.lock", [SAMPLES])
    rec = next(iter(records.others().values()))
    (records.lockdir / "0.input.lock").write_text("tracks/paper-path.yaml\n")
    (records.lockdir / "1.input.lock").write_text("tracks/paper-path.yaml\n")
    rec["pending"] = ["0.input.lock", "1.input.lock"]
    records.write(rec)
    live = record(sleeper.pid, study="other", backend="file", locks=[], pending=["1.input.lock"])
    records.write(live)
    runlocks.clear_stale(None, records)
    assert sorted(p.name for p in records.lockdir.iterdir()) == ["1.input.lock"]


def test_a_lock_file_of_the_same_name_but_another_run_is_kept(tmp_path):
    records = _held(tmp_path / ".snakemake", record(dead_pid()), "0.output.lock", [SAMPLES])
    lock = records.lockdir / "0.output.lock"
    lock.unlink()  # removed (snakemake --unlock), then the name taken by a run of another tool
    lock.write_text(f"{SAMPLES}\n")
    os.utime(lock, ns=(1, 1))  # (a new file: another modification time, maybe the same inode)
    runlocks.clear_stale(None, records)
    assert lock.exists() and not records.others()


# --- Snakemake ----------------------------------------------------------------------------


def _cmd(*args, backend="file"):
    return [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--cores", "1"] + [
        "--persistence-backend",
        backend,
        *args,
    ]


def _run(wd, *args, backend="file"):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.run(
        _cmd(*args, backend=backend), cwd=wd, capture_output=True, text=True, env=env, timeout=300
    )
    proc.text = proc.stdout + proc.stderr
    proc.ours = [ln for ln in proc.text.splitlines() if ln.startswith("railslosh:")]
    return proc


def _records(wd):
    return runlocks.Records(wd / ".snakemake").others()


def _assert_refused(proc, pid):
    assert proc.returncode == 1
    assert "Traceback" not in proc.text and "LockException" not in proc.text
    assert len(proc.ours) == 1, proc.ours
    line = proc.ours[0]
    assert f"refused: study 'tiny', process {pid} on {socket.gethostname()}" in line
    assert SAMPLES in line


@pytest.mark.slow
def test_two_studies_in_one_folder_one_running(tmp_path):
    """Study A runs (a real Snakemake, stopped with SIGSTOP once it holds its lock); a second
    run of A is refused in one line; study B runs beside it and, when it ends, leaves A's
    lock and record alone; so a third run of A is refused too; after A has ended, A runs."""
    wd = workdir(tmp_path)
    a = subprocess.Popen(
        _cmd(SAMPLES, "--configfile", str(TINY)),
        cwd=wd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        t0 = time.monotonic()
        while time.monotonic() - t0 < 120 and a.poll() is None:
            recs = list(_records(wd).values())
            if recs and recs[0]["locks"]:
                break
            time.sleep(0.005)
        os.killpg(a.pid, signal.SIGSTOP)
        (rec,) = _records(wd).values()
        assert rec["pid"] == a.pid and rec["study"] == "tiny"
        locks = sorted(p.name for p in (wd / ".snakemake" / "locks").iterdir())
        assert locks == ["0.output.lock"]

        _assert_refused(_run(wd, SAMPLES, "--configfile", str(TINY)), a.pid)
        other = _run(wd, "results/two-params/samples.nc", "--configfile", str(TWO))
        assert other.returncode == 0, other.text[-3000:]
        assert (wd / "results" / "two-params" / "samples.nc").is_file()
        # B has ended: A's lock files and record are still there
        assert sorted(p.name for p in (wd / ".snakemake" / "locks").iterdir()) == locks
        assert [r["pid"] for r in _records(wd).values()] == [a.pid]
        _assert_refused(_run(wd, SAMPLES, "--configfile", str(TINY)), a.pid)
    finally:
        os.killpg(a.pid, signal.SIGCONT)
        a.wait(timeout=300)
    assert a.returncode == 0
    assert not list((wd / ".snakemake" / "locks").iterdir()) and not _records(wd)
    again = _run(wd, SAMPLES, "--configfile", str(TINY))
    assert again.returncode == 0 and not again.ours, again.text[-3000:]


@pytest.mark.slow
def test_db_backend_a_held_lock_of_a_live_process(tmp_path, sleeper):
    """--persistence-backend db: the lock rows of a live run (a record naming a live process)
    refuse a run of the same study, survive the end of a run of another study, and are
    removed, in one line, once that process is gone."""
    wd = workdir(tmp_path)
    dry = _run(wd, "-n", "--configfile", str(TINY), backend="db")  # creates the database
    assert dry.returncode == 0, dry.text[-3000:]
    db = wd / ".snakemake" / "metadata.db"
    namespace = str((wd / ".snakemake").resolve())

    def rows():
        with sqlite3.connect(db) as con:
            return con.execute("select file_path, lock_type from snakemake_locks").fetchall()

    with sqlite3.connect(db) as con:
        con.execute(
            "insert into snakemake_locks (namespace, file_path, lock_type) values (?, ?, ?)",
            (namespace, SAMPLES, "output"),
        )
    rec = record(sleeper.pid, backend="db", locks=[["output", SAMPLES]])
    runlocks.Records(wd / ".snakemake").write(rec)

    _assert_refused(_run(wd, SAMPLES, "--configfile", str(TINY), backend="db"), sleeper.pid)
    other = _run(wd, "results/two-params/samples.nc", "--configfile", str(TWO), backend="db")
    assert other.returncode == 0, other.text[-3000:]
    assert rows() == [(SAMPLES, "output")]  # the other run removed only its own rows
    sleeper.kill()
    sleeper.wait()
    proc = _run(wd, SAMPLES, "--configfile", str(TINY), backend="db")
    assert proc.returncode == 0, proc.text[-3000:]
    assert len(proc.ours) == 1 and "removed the stale lock of an interrupted run" in proc.ours[0]
    assert rows() == [] and not _records(wd)
    assert (wd / SAMPLES).is_file()


@pytest.mark.slow
def test_unlock_removes_every_lock_and_record(tmp_path, sleeper):
    wd = workdir(tmp_path)
    records = _held(wd / ".snakemake", record(sleeper.pid), "0.output.lock", [SAMPLES])
    proc = _run(wd, "--unlock", "--configfile", str(TINY))
    assert proc.returncode == 0, proc.text[-3000:]
    assert not records.lockdir.exists() or not list(records.lockdir.iterdir())
    assert not records.others()


def test_the_record_is_json_naming_the_study(tmp_path):
    records = runlocks.Records(tmp_path)
    rec = record(os.getpid(), study="s")
    records.write(rec)
    (path,) = records.dir.iterdir()
    assert path.name == f"{socket.gethostname()}.{os.getpid()}.json"
    assert json.loads(path.read_text())["study"] == "s"

"""Locks no other run can take: one record per run beside Snakemake's own lock.

Snakemake (9.x) locks a working directory by writing the input and output files of a run's
DAG into ``.snakemake/locks/<i>.{input,output}.lock`` (file backend) or into the table
``snakemake_locks`` (``--persistence-backend db``), and refuses a run whose files overlap a
held lock.  Two of its habits break runs side by side in one folder:

* at the end of a run it removes the *whole* ``.snakemake/locks`` folder (file backend) or
  every lock row of the folder (db backend), the locks of any other run still going with it;
* a lock left by a killed run (kill -9, power loss) stays until ``snakemake --unlock``.

So :func:`install` replaces the lock of Snakemake's persistence with one that

* writes a record of the run (host, PID, the process's start time from ``/proc``, the boot,
  the study, the lock files or rows it took) to ``.snakemake/railslosh-runs/<host>.<pid>.json``,
  one file per run, written atomically;
* at its end removes only its own lock files or rows and its own record;
* before locking, clears the locks and record of a run whose process is provably gone: same
  host, and the PID not alive, or alive with another start time (a reused PID), or the machine
  rebooted since.  A record from another host is never touched.  One line says so;
* refuses, in one line naming the study and process, a run whose files a live run holds.

The persistence path itself cannot be set per study in Snakemake 9 (only a remote job gets
another one), hence a replacement of the lock instead of one folder per study.
``snakemake --unlock`` (an explicit request) keeps removing every lock, and the records too.
Nothing here runs in a dry run or with ``--nolock``: Snakemake then takes no lock.
"""

from __future__ import annotations

import json
import os
import socket
import sys
import time
from contextlib import contextmanager
from pathlib import Path

RECORDS = "railslosh-runs"  # the per-run records, in Snakemake's persistence folder
LEGACY = "railslosh-run.json"  # the one shared record of earlier versions
PREFIX = "railslosh:"


# --- processes --------------------------------------------------------------------------


def process_start(pid: int) -> str | None:
    """The start time of process ``pid`` (clock ticks after boot, ``/proc/<pid>/stat`` field
    22), or None where it cannot be read (no such process, no /proc)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # the command name (field 2) is in parentheses and may hold spaces or parentheses
    fields = stat.rsplit(")", 1)[-1].split()
    return fields[19] if len(fields) > 19 else None


def boot_id() -> str | None:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return None


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def this_process(study: str, pid: int | None = None) -> dict:
    pid = os.getpid() if pid is None else pid
    return {
        "host": socket.gethostname(),
        "pid": pid,
        "start": process_start(pid),
        "boot": boot_id(),
        "study": study,
        "since": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        "backend": None,
        "locks": [],
    }


def gone(record: dict) -> str | None:
    """Why the process of ``record`` is provably gone, or None (alive, or cannot be told:
    another host)."""
    try:
        host, pid = record["host"], int(record["pid"])
    except (KeyError, TypeError, ValueError):
        return None
    if host != socket.gethostname():
        return None
    now_boot = boot_id()
    if record.get("boot") and now_boot and record["boot"] != now_boot:
        return f"process {pid} on {host} is gone: the machine has restarted since"
    if not alive(pid):
        return f"process {pid} on {host} is gone"
    start, now = record.get("start"), process_start(pid)
    if start and now and str(start) != now:
        return f"process {pid} on {host} is gone: that PID is another process now"
    return None


def describe(record: dict) -> str:
    return (
        f"study '{record.get('study', '?')}', process {record.get('pid')} on "
        f"{record.get('host')} since {record.get('since', '?')}"
    )


# --- records ----------------------------------------------------------------------------


def _write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data) + "\n")
    os.replace(tmp, path)


def _read_json(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


class Records:
    """The run records of a persistence folder (``.snakemake``) and its lock files."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.dir = self.folder / RECORDS
        self.lockdir = self.folder / "locks"

    def path(self, record: dict) -> Path:
        return self.dir / f"{record['host']}.{record['pid']}.json"

    def others(self, me: dict | None = None) -> dict[Path, dict]:
        mine = self.path(me) if me else None
        out = {}
        for p in sorted(self.dir.glob("*.json")) if self.dir.is_dir() else []:
            rec = _read_json(p)
            if rec is not None and p != mine:
                out[p] = rec
        return out

    def write(self, record: dict) -> None:
        _write_json(self.path(record), record)

    def forget(self, record: dict) -> None:
        self.path(record).unlink(missing_ok=True)

    # lock files of the file backend, identified by name, inode and modification time (a
    # name, and an inode, may be reused once the file has gone)
    def file_lock(self, name: str) -> dict:
        st = (self.lockdir / name).stat()
        return {"name": name, "ino": st.st_ino, "mtime": st.st_mtime_ns}

    def _same(self, lock) -> bool:
        try:
            st = (self.lockdir / lock["name"]).stat()
            return (st.st_ino, st.st_mtime_ns) == (lock["ino"], lock["mtime"])
        except (OSError, KeyError, TypeError):
            return False

    def lock_keys(self, record: dict) -> list[tuple[str, str]]:
        """The (lock type, file) pairs a record holds."""
        if record.get("backend") == "db":
            return [tuple(r) for r in record.get("locks", [])]
        keys = []
        for lock in record.get("locks", []):
            if not self._same(lock):
                continue
            try:
                lines = (self.lockdir / lock["name"]).read_text().splitlines()
            except OSError:
                continue
            kind = "input" if lock["name"].endswith(".input.lock") else "output"
            keys += [(kind, line.strip()) for line in lines if line.strip()]
        return keys

    def remove_file_locks(self, record: dict, claimed=frozenset()) -> int:
        """Remove the lock files of ``record``: those it took, and those it was about to take
        (``pending``: a run killed between writing a lock file and its record) unless another
        record ``claimed`` that name."""
        n = 0
        for lock in record.get("locks", []):
            if self._same(lock):
                (self.lockdir / lock["name"]).unlink(missing_ok=True)
                n += 1
        for name in record.get("pending", []):
            path = self.lockdir / str(name)
            if name not in claimed and path.is_file():
                path.unlink(missing_ok=True)
                n += 1
        return n

    def names(self, record: dict) -> set:
        """The lock file names a record took or is about to take."""
        taken = {lock.get("name") for lock in record.get("locks", []) if isinstance(lock, dict)}
        return taken | set(record.get("pending", []))

    def next_free(self, kind: str) -> str:
        """The name Snakemake's file backend gives the next lock file of ``kind``."""
        i = 0
        while (self.lockdir / f"{i}.{kind}.lock").exists():
            i += 1
        return f"{i}.{kind}.lock"


def conflicts(keys, inputs: set[str], outputs: set[str], *, db: bool = False) -> list[str]:
    """The files of held locks ``keys`` that a run with these inputs and outputs would
    conflict on (Snakemake's rule: an input lock on an output, an output lock on either;
    in the db backend also an input lock on an input, one row per file and kind)."""
    return sorted(
        {
            key
            for kind, key in keys
            if key in outputs or ((kind == "output" or db) and key in inputs)
        }
    )


# --- Snakemake's persistence ---------------------------------------------------------------


def _is_db(persistence) -> bool:
    return hasattr(persistence, "engine") and hasattr(persistence, "namespace")


def _delete_db_rows(persistence, rows) -> None:
    from snakemake.persistence.db import LockORM
    from sqlalchemy import and_, delete
    from sqlmodel import Session

    rows = list(rows)
    with Session(persistence.engine) as session:
        for kind in ("input", "output"):
            keys = [key for k, key in rows if k == kind]
            for i in range(0, len(keys), 500):
                session.execute(
                    delete(LockORM).where(
                        and_(
                            LockORM.namespace == persistence.namespace,
                            LockORM.lock_type == kind,
                            LockORM.file_path.in_(keys[i : i + 500]),
                        )
                    )
                )
        session.commit()


def _say(message: str) -> None:
    sys.stderr.write(f"{PREFIX} {message}\n")
    sys.stderr.flush()


def clear_stale(persistence, records: Records, me: dict | None = None) -> None:
    """Remove the locks and records of runs whose process is provably gone."""
    others = records.others()  # (this run has no record yet: one of its PID is stale)
    live_keys, live_names = set(), set()
    stale = []
    for path, rec in others.items():
        why = gone(rec)
        if why is None:
            live_keys.update(records.lock_keys(rec))
            if rec.get("backend") != "db":
                live_names |= records.names(rec)
        else:
            stale.append((path, rec, why))
    for path, rec, why in stale:
        if rec.get("backend") == "db" and _is_db(persistence):
            rows = [tuple(r) for r in rec.get("locks", []) if tuple(r) not in live_keys]
            _delete_db_rows(persistence, rows)
            held = len(rows)
        else:
            held = records.remove_file_locks(rec, claimed=live_names)
        path.unlink(missing_ok=True)
        what = "the stale lock of an interrupted run" if held else "the record of a run"
        _say(f"removed {what} (study '{rec.get('study', '?')}': {why}); resuming")
    # the single record of earlier versions: its locks are the files no live record claims
    legacy = records.folder / LEGACY
    rec = _read_json(legacy) if legacy.is_file() else None
    if rec is not None and (why := gone(rec)) is not None:
        claimed = {
            lock.get("name")
            for r in records.others().values()
            if r.get("backend") != "db"
            for lock in r.get("locks", [])
            if isinstance(lock, dict)
        }
        n = 0
        for f in records.lockdir.glob("*.lock") if records.lockdir.is_dir() else []:
            if f.name not in claimed:
                f.unlink(missing_ok=True)
                n += 1
        legacy.unlink(missing_ok=True)
        what = "the stale lock of an interrupted run" if n else "the record of a run"
        _say(f"removed {what} ({why}); resuming")


def refuse(records: Records, me: dict, inputs: set[str], outputs: set[str]) -> None:
    """One line naming the live run that holds this run's files; exit 1."""
    for rec in records.others(me).values():
        db = me.get("backend") == "db"
        files = conflicts(records.lock_keys(rec), inputs, outputs, db=db)
        if files and gone(rec) is None:
            more = f" and {len(files) - 1} more" if len(files) > 1 else ""
            _say(
                f"refused: {describe(rec)} is running in {Path.cwd()} and holds files of "
                f"this run ({files[0]}{more}); wait until it has ended (a study with other "
                "outputs may run beside it)"
            )
            raise SystemExit(1)
    _say(
        f"refused: another Snakemake run holds a lock on files of this run in {Path.cwd()}, "
        "and no railslosh record says which; if no other run is active here, remove the "
        "lock with `snakemake --unlock`"
    )
    raise SystemExit(1)


def install(study: str) -> None:
    """Replace the lock of Snakemake's persistence (see the module's docstring)."""
    from snakemake.exceptions import LockException
    from snakemake.persistence import PersistenceBase

    PersistenceBase._railslosh_study = study
    if getattr(PersistenceBase, "_railslosh_lock", False):
        return
    snakemake_cleanup = PersistenceBase.cleanup_locks

    @contextmanager
    def lock(self):
        records = Records(self.path)
        me = this_process(self._railslosh_study)
        me["backend"] = "db" if _is_db(self) else "file"
        clear_stale(self, records, me)
        inputs = sorted({str(f) for f in self.all_inputfiles()})
        outputs = sorted({str(f) for f in self.all_outputfiles()})
        if self.locked:
            refuse(records, me, set(inputs), set(outputs))
        records.write(me)  # before the locks: a lock is never without its record
        taken = []
        try:
            try:
                for kind, keys in (("input", inputs), ("output", outputs)):
                    if keys and me["backend"] == "file":
                        me["pending"] = [records.next_free(kind)]
                        records.write(me)
                    self._write_locks(kind, keys)
                    if keys and me["backend"] == "db":
                        taken += [(kind, key) for key in keys]
                    elif keys:
                        name = Path(self._lockfile[kind]).name
                        taken.append(records.file_lock(name))
                    me["locks"] = taken
                    me.pop("pending", None)
                    records.write(me)
            except LockException:  # db: another run took a row first
                refuse(records, me, set(inputs), set(outputs))
            yield
        finally:
            try:
                if me["backend"] == "db":
                    _delete_db_rows(self, taken)
                else:
                    records.remove_file_locks(me)
                    getattr(self, "_lockfile", {}).clear()
            finally:
                records.forget(me)

    def cleanup_locks(self):  # snakemake --unlock: every lock, every record
        snakemake_cleanup(self)
        records = Records(self.path)
        for path in records.dir.glob("*.json") if records.dir.is_dir() else []:
            path.unlink(missing_ok=True)
        (records.folder / LEGACY).unlink(missing_ok=True)

    PersistenceBase.lock = lock
    PersistenceBase.cleanup_locks = cleanup_locks
    PersistenceBase._railslosh_lock = True


def before_execute(workflow, hook) -> None:
    """Call ``hook(dag_settings)`` as the run (or dry run) starts, after the Snakefile is read:
    Snakemake sets the DAG settings (targets, --forcerun) only then.  Defined here, in a plain
    module, so that Snakemake's messages about the run do not name a rule file."""
    execute = workflow.execute

    def hooked_execute(*args, **kwargs):
        if workflow.dag_settings is not None:
            hook(workflow.dag_settings)
        rule_blocks_off_this_machine(workflow, kwargs.get("executor_plugin"))
        return execute(*args, **kwargs)

    workflow.execute = hooked_execute


def rule_blocks_off_this_machine(workflow, executor_plugin) -> None:
    """Under a cluster executor, show Snakemake's block of each job even where the profile
    says ``quiet: rules`` (profiles/default): the jobs' own lines then go to the cluster's
    logs, and the block of a failed job ("Error in rule ..., log: ...") is the pointer to them.
    The logger holds the same set of quietness settings, so it is changed in place."""
    from snakemake.settings.enums import Quietness

    common = getattr(executor_plugin, "common_settings", None)
    quiet = getattr(workflow.output_settings, "quiet", None)
    profile = {Quietness.RULES, Quietness.HOST}  # the default profile's (not a --quiet given)
    if getattr(common, "non_local_exec", False) and isinstance(quiet, set) and quiet == profile:
        quiet.discard(Quietness.RULES)

"""Optuna studies of the sweeps as shared work queues: the storage (an embedded journal file or a PostgreSQL server), a
study created once and recognised as this project's, a fixed budget of queued slots, and dead workers'
trials retried.

- **Storage.** No URL: an Optuna ``JournalStorage`` file (``runs/optuna.journal``; several processes on one
  machine share it through a file lock - Optuna advises against SQLite for parallel workers). A
  ``postgresql://`` URL (rewritten to SQLAlchemy's ``postgresql+psycopg://`` driver): an ``RDBStorage`` with
  heartbeats, for workers on many machines.
- **Budget.** The study's creator queues its N slots (``enqueue_trial``); a worker pops the next waiting slot
  (atomic in both storages) and stops when none is left and none runs. Trials are never created beyond the
  budget, so N trials finish, none twice.
- **Dead workers.** On PostgreSQL a trial whose heartbeat is older than the grace period is failed by Optuna
  and a copy with the same parameters is queued (``RetryHeartbeatStaleTrialCallback``). The journal has no
  heartbeat: a trial records its worker's host and process, and a worker on the same host fails and queues
  again a trial whose process is gone.
- **Identity.** A study keeps ``aarb_gym`` in its user attributes (the kind of study and what defines it);
  a worker with another definition, or a study of another project, is refused with the difference named.
"""

from __future__ import annotations

import datetime
import os
import re
import socket
import time
import warnings
from pathlib import Path

from agents.errors import ConfigError
from agents.io import check_output_dir, process_alive, process_record

DEFAULT_JOURNAL = Path("runs") / "optuna.journal"
IDENTITY = "aarb_gym"
"""The study user attribute holding what defines the study (its kind, config and space)."""
SLOT = "slot"
"""User attribute of a queued slot: a trial without it was created beyond the budget (a race) and is failed."""
WORKER = "worker"
ORIGIN = "origin"
"""User attribute: the number of the trial first run with these parameters (a retried trial keeps it)."""
MAX_RETRY = 3
UNRECORDED_S = 60.0
"""A running trial whose worker has not recorded itself after this long [s] lost its worker (a worker records itself
the moment it takes a trial)."""
HEARTBEAT_S = 60
POLL_S = 2.0


SECRET_PARAMETERS = ("password", "passwd", "pwd", "sslpassword", "secret", "token")
"""Query parameters of a storage URL whose values are secrets (libpq takes ``?password=``)."""


def _parts(url: str) -> tuple[str, str, str, str]:
    """(scheme, user information, the rest of the authority and path, query) of ``url``; the user information ends
    at the last ``@`` before the path (so a raw ``@`` in a password stays in it)."""
    scheme, sep, rest = url.partition("://")
    if not sep:
        return "", "", url, ""
    rest, _, query = rest.partition("?")
    slash = rest.find("/", rest.rfind("@") + 1) if "@" in rest else rest.find("/")
    authority = rest if slash < 0 else rest[:slash]
    if "@" not in authority:
        return scheme, "", rest, query
    at = authority.rfind("@")
    return scheme, rest[:at], rest[at + 1:], query


def secrets(url: str) -> list[str]:
    """The secrets written in ``url``: its password and the values of its secret query parameters, each also
    percent-decoded and cut at a raw ``@`` or ``/``, longest first."""
    from urllib.parse import unquote

    _, userinfo, _, query = _parts(url)
    raw = [userinfo.split(":", 1)[1]] if ":" in userinfo else []
    raw += [pair.split("=", 1)[1] for pair in query.split("&")
            if "=" in pair and pair.split("=", 1)[0].lower() in SECRET_PARAMETERS]
    whole = {text for value in raw for text in (value, unquote(value)) if text}
    pieces = {piece for text in whole for piece in re.split(r"[@/]", text) if piece}  # as a driver may cut it
    return sorted(whole | pieces, key=len, reverse=True)


def redact(url: str) -> str:
    """``url`` with its password and secret query parameters replaced by ``***``."""
    scheme, userinfo, rest, query = _parts(url)
    if not scheme:
        return scrub(url, url)
    user = userinfo.split(":", 1)[0] + (":***" if ":" in userinfo else "")
    pairs = [(p.split("=", 1)[0] + "=***") if p.split("=", 1)[0].lower() in SECRET_PARAMETERS and "=" in p else p
             for p in query.split("&")] if query else []
    return f"{scheme}://{user + '@' if userinfo else ''}{rest}{'?' + '&'.join(pairs) if pairs else ''}"


def scrub(text: str, url: str) -> str:
    """``text`` (a driver's error message, say) with every secret of ``url`` in it replaced by ``***``."""
    for secret in secrets(url):
        text = text.replace(secret, "***")
    return text


def check_url(url: str) -> str:
    """``url`` when it names a storage ``open_storage`` takes; ConfigError naming it (without its secrets) and the
    allowed forms otherwise - a password with a raw ``@``, ``/`` or ``?`` among them (they must be
    percent-encoded: ``%40``, ``%2F``, ``%3F``)."""
    if url is None:
        return url
    if url.startswith("journal:") or url.endswith(".journal"):
        path = Path(url[len("journal:"):] if url.startswith("journal:") else url)
        if path.is_dir():
            raise ConfigError(f"{url!r} is a directory; allowed: journal:FILE, a journal file's path")
        try:
            check_output_dir(path.parent)
        except ValueError as error:
            raise ConfigError(f"{url!r}: the journal's {error}") from None
        return url
    if not url.startswith(("postgres://", "postgresql://", "postgresql+", "sqlite:", "mysql")):
        raise ConfigError(f"{redact(url)!r}: unknown storage; allowed: a postgresql://USER:PASSWORD@HOST:"
                          "PORT/DB URL, journal:FILE (or a FILE.journal path), or none (the embedded journal "
                          f"{DEFAULT_JOURNAL})")
    _, userinfo, _, _ = _parts(url)
    if "@" in userinfo or "/" in userinfo:
        raise ConfigError(f"{redact(url)!r}: the user or password holds a raw '@' or '/'; allowed: "
                          "percent-encode them in the URL ('@' as %40, '/' as %2F, e.g. with urllib.parse.quote)")
    return url


def storage_label(url: str | None) -> str:
    return f"journal {DEFAULT_JOURNAL}" if url is None else redact(url)


def open_storage(url: str | None, heartbeat_s: int = HEARTBEAT_S):
    """The Optuna storage of ``url`` (see the module docstring); an unreachable server or an unknown URL form
    raises ConfigError naming it."""
    import optuna
    from optuna.storages import JournalStorage, RDBStorage, RetryHeartbeatStaleTrialCallback
    from optuna.storages.journal import JournalFileBackend

    try:
        given = url = check_url(url)
    except ConfigError as error:
        raise ConfigError(f"--storage {error}") from None
    if url is None or url.startswith("journal:") or url.endswith(".journal"):
        path = Path(DEFAULT_JOURNAL if url is None else url[len("journal:"):] if url.startswith("journal:") else url)
        path.parent.mkdir(parents=True, exist_ok=True)
        return JournalStorage(JournalFileBackend(str(path)))
    if url.startswith(("postgres://", "postgresql://")):
        url = "postgresql+psycopg://" + url.split("://", 1)[1]
    if heartbeat_s < 1:
        raise ConfigError(f"--heartbeat {heartbeat_s}: allowed: an interval >= 1 s")
    engine = {"pool_pre_ping": True, **({"connect_args": {"connect_timeout": 10}} if "postgresql" in url else {})}
    for attempt in range(SCHEMA_ATTEMPTS):
        try:
            with warnings.catch_warnings():  # heartbeats and their retry are 'experimental' in Optuna's terms
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                return RDBStorage(url, engine_kwargs=engine, heartbeat_interval=heartbeat_s,
                                  grace_period=3 * heartbeat_s,
                                  heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY))
        except ImportError as error:
            raise ConfigError(f"--storage {redact(given)}: its database driver is not installed ({error}); for "
                              "PostgreSQL: pip install 'aarb-gym[postgres]' (psycopg)") from None
        except Exception as error:
            if attempt + 1 < SCHEMA_ATTEMPTS and _schema_race(error):
                time.sleep(0.5 * (attempt + 1))  # another worker is creating the tables: they exist in a moment
                continue
            first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
            raise ConfigError(f"--storage {redact(given)}: cannot open the storage ({scrub(first, given)})") from None


SCHEMA_ATTEMPTS = 5
"""Tries to open an RDB storage: workers started together on an empty database race to create Optuna's tables, and
the loser's CREATE fails (PostgreSQL: a duplicate pg_type row or an existing relation) while the tables are made."""


def _schema_race(error: Exception) -> bool:
    """Whether opening the storage failed because another process created the same tables at the same moment."""
    from sqlalchemy.exc import IntegrityError, ProgrammingError

    text = str(error)
    return isinstance(error, (IntegrityError, ProgrammingError)) and ("duplicate key" in text
                                                                      or "already exists" in text)


def open_study(storage, name: str, identity: dict, direction: str = "maximize", sampler=None, pruner=None):
    """(study, created): the study ``name`` with ``identity``, created when it does not exist. Two workers
    creating it at once: one creates, the other loads (``DuplicatedStudyError`` is the race, not an error)."""
    import optuna

    created = False
    try:
        study = optuna.load_study(study_name=name, storage=storage, sampler=sampler, pruner=pruner)
    except KeyError:
        try:
            study = optuna.create_study(study_name=name, storage=storage, direction=direction, sampler=sampler,
                                        pruner=pruner)
            study.set_user_attr(IDENTITY, identity)
            created = True
        except optuna.exceptions.DuplicatedStudyError:
            study = optuna.load_study(study_name=name, storage=storage, sampler=sampler, pruner=pruner)
    if not created:
        check_identity(study, identity)
    return study, created


def check_identity(study, identity: dict, wait_s: float = 10.0) -> None:
    """ConfigError when the study is another project's or was defined otherwise (naming the difference); a
    study created a moment ago by another worker gets ``wait_s`` to record its identity."""
    deadline = time.monotonic() + wait_s
    while IDENTITY not in study.user_attrs:
        if time.monotonic() > deadline:
            raise ConfigError(f"study {study.study_name!r} is not an aarb-gym study (no {IDENTITY!r} user attribute): "
                              "another project's study of the same name; choose another --study")
        time.sleep(0.2)
    theirs = study.user_attrs[IDENTITY]
    differ = sorted(k for k in set(theirs) | set(identity) if theirs.get(k) != identity.get(k))
    if differ:
        key = differ[0]
        raise ConfigError(f"study {study.study_name!r} exists with another {key} ({theirs.get(key)!r}, this worker "
                          f"{identity.get(key)!r}); use the same files or another --study")


def queue_slots(study, count: int, params: list[dict] | None = None, user_attrs: list[dict] | None = None) -> None:
    """Queue ``count`` slots: slot k with fixed Optuna ``params[k]`` (or none) and ``user_attrs[k]``."""
    for k in range(count):
        attrs = {SLOT: True, **((user_attrs or [{}] * count)[k])}
        study.enqueue_trial((params or [{}] * count)[k], user_attrs=attrs)


def _states(study, *names):
    from optuna.trial import TrialState

    return study.get_trials(deepcopy=False, states=tuple(getattr(TrialState, n) for n in names))


def worker_record(trial_number: int) -> dict:
    return {**process_record(), "trial": trial_number}


def retry_dead(study, log=print) -> int:
    """Fail and queue again the running trials of this host whose worker process is gone (the journal's
    dead-worker check; on PostgreSQL, Optuna's heartbeat also does it across hosts). Returns how many."""
    import optuna
    from optuna.storages import RetryHeartbeatStaleTrialCallback
    from optuna.trial import TrialState

    host, count = socket.gethostname(), 0
    for trial in _states(study, "RUNNING"):
        record = trial.user_attrs.get(WORKER)
        if not record:  # its worker was killed between taking the trial and recording itself
            started = trial.datetime_start
            if started is None or (datetime.datetime.now() - started).total_seconds() < UNRECORDED_S:
                continue
            record = {"pid": "?"}
        elif record.get("host") != host or record.get("trial") != trial.number or process_alive(record):
            continue
        try:
            study.tell(trial.number, state=TrialState.FAIL)
        except (ValueError, RuntimeError, optuna.exceptions.UpdateFinishedTrialError):
            continue  # another worker failed it first
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY)(study, study.get_trials(deepcopy=False)[trial.number])
        log(f"trial {trial.number}: its worker (pid {record['pid']}) is gone; queued again")
        count += 1
    return count


def _requeue_mine(study, log=print) -> None:
    """Queue again this process's trial that an interrupt (Ctrl-C, SIGTERM) failed: its next run resumes
    from the checkpoints the interrupt saved."""
    import optuna
    from optuna.storages import RetryHeartbeatStaleTrialCallback

    pid = os.getpid()
    for trial in _states(study, "FAIL"):
        record = trial.user_attrs.get(WORKER) or {}
        if record.get("pid") == pid and record.get("host") == socket.gethostname() \
                and "surplus" not in trial.user_attrs:
            retried = {n for t in study.get_trials(deepcopy=False) for n in t.system_attrs.get("retry_history", [])}
            if trial.number not in retried:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                    RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY)(study, trial)
                log(f"trial {trial.number}: interrupted; queued again (it resumes from its checkpoints)")


class Surplus(Exception):
    """A trial created beyond the budget (two workers raced for the last slot); failed, never run."""


def claim(trial) -> int:
    """Mark a popped trial as this worker's; its origin number (the first run of its parameters). A trial
    that is not a queued slot raises Surplus."""
    if not trial.user_attrs.get(SLOT):
        trial.set_user_attr("surplus", "created beyond the budget by a race for the last slot: not run")
        raise Surplus(f"trial {trial.number}")
    trial.set_user_attr(WORKER, worker_record(trial.number))
    origin = trial.user_attrs.get(ORIGIN)
    if origin is None:
        origin = trial.number
        trial.set_user_attr(ORIGIN, origin)
    return int(origin)


def work(study, objective, log=print, poll_s: float = POLL_S) -> int:
    """Run the study's queued slots until none waits and none runs (a dead worker's trial is retried here);
    returns how many trials this worker ran."""
    import optuna
    from optuna.storages import fail_stale_trials

    ran = 0
    while True:
        retry_dead(study, log)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            fail_stale_trials(study)
        if _states(study, "WAITING"):
            try:
                study.optimize(objective, n_trials=1, catch=(Surplus,), gc_after_trial=True)
            except KeyboardInterrupt:
                _requeue_mine(study, log)
                raise
            ran += 1
            continue
        if not _states(study, "RUNNING"):
            return ran
        time.sleep(poll_s)


def progress(study) -> dict:
    """Counts of the study's trials by state (a surplus trial counted apart)."""
    counts: dict = {}
    for trial in study.get_trials(deepcopy=False):
        key = "surplus" if "surplus" in trial.user_attrs else trial.state.name.lower()
        counts[key] = counts.get(key, 0) + 1
    return counts


__all__ = ["open_storage", "open_study", "check_identity", "queue_slots", "retry_dead", "claim", "work", "progress",
           "Surplus", "storage_label", "redact", "scrub", "secrets", "check_url"]

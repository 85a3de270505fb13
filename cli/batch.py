"""Many recordings at once: ``fit DIR_OR_GLOB ... --output-dir OUT [--jobs N]``.

A worker takes one file and returns its summary row, and never raises, so one
bad file is one bad line and the others go on. The same rows come back from
worker processes on this machine or from a Dask cluster (a lab's whole
database, with no change of code), and end in ``OUT/summary.csv``.
"""

from __future__ import annotations

import csv
import functools
import glob
import io
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from ..core.errors import ArmsAnimationError
from ..core.paths import check_output_dir, make_output_dir, write_atomic

if TYPE_CHECKING:  # loaded by a batch that runs: other commands start without them
    from ..core.fit_options import FitOptions
    from ..core.writers.kept_recording import KeepOptions

COLUMNS = ("file", "status", "frames", "fitted_frames", "rmse_mm", "markers", "error")
SUMMARY = "summary.csv"
FITTED, FAILED = "fitted", "failed"
Worker = Callable[[Path], dict]


def add_arguments(p) -> None:
    """The batch options, added to the ``fit`` command's parser."""
    p.add_argument("--output-dir", metavar="OUT",
                   help="fit every recording given (files, directories of .c3d files, glob "
                   "patterns) into OUT: one fitted C3D and one report JSON each, and "
                   f"OUT/{SUMMARY}")
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help="with --output-dir: recordings fitted at once (processes; -1: one per "
                   "core; default 1)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="with --output-dir: run the fits on the Dask cluster at ADDRESS "
                   "(e.g. tcp://10.0.0.5:8786; the files must be at the same paths there)")


def recordings(patterns: Sequence[str]) -> list[Path]:
    """The files named: as given, every ``*.c3d`` in a directory, or what a glob matches."""
    found: dict[Path, None] = {}
    for pattern in patterns:
        path = Path(pattern)
        if path.is_dir():
            matches = sorted(p for p in path.iterdir() if p.suffix.lower() == ".c3d"
                             and p.is_file())
        elif path.exists():
            matches = [path]
        else:
            matches = sorted(Path(p) for p in glob.glob(pattern, recursive=True)
                             if Path(p).is_file())
        if not matches:
            raise ArmsAnimationError(f"{pattern}: no such file, and no C3D file matches it")
        # By the name given, not its target: a study folder of links names its own trials.
        found.update((Path(os.path.normpath(match.absolute())), None) for match in matches)
    return list(found)


def outputs(files: Sequence[Path], out_dir: Path) -> dict[Path, Path]:
    """Each recording's fitted C3D in ``out_dir`` (its report beside it, as .json)."""
    targets: dict[Path, Path] = {}
    for file in files:
        target = (out_dir / file.name).with_suffix(".c3d")
        if target in targets:
            raise ArmsAnimationError(f"{targets[target]} and {file} would both be written "
                                     f"to {target}; give them separate batches")
        if target.resolve() == file.resolve():
            raise ArmsAnimationError(f"{file}: the output directory holds the recording "
                                     "itself; choose another output directory")
        targets[target] = file
    return {file: target for target, file in targets.items()}


def prepare(out_dir: str | os.PathLike) -> Path:
    """The output directory, made if need be (only if its parent exists), or refused."""
    return make_output_dir(out_dir, option="output_dir")


def safely(work: Worker, file: Path) -> dict:
    """``work(file)``, or a failed row saying why: never an exception."""
    try:
        row = dict(work(file))
    except Exception as error:  # one bad file must not stop the others
        row = {"status": FAILED, "error": _one_line(error)}
    row["file"] = str(file)
    row.setdefault("status", FITTED)
    return {column: row.get(column, "") for column in COLUMNS}


def run_batch(files: Sequence[Path], work: Worker, *, jobs: int = 1,
              scheduler=None,
              progress: Callable[[int, int, dict], None] | None = None) -> list[dict]:
    """Every file's row, in the order given; ``progress(done, total, row)`` as each finishes.

    ``scheduler``: a Dask scheduler's address, or a client connected to one.
    """
    check_jobs(jobs)
    rows = _on_dask(files, work, scheduler) if scheduler else _on_processes(files, work, jobs)
    done: dict[str, dict] = {}
    for row in rows:
        done[row["file"]] = row
        if progress:
            progress(len(done), len(files), row)
    return [done.get(str(file)) or safely(_lost, file) for file in files]


def check_jobs(jobs: int) -> None:
    """Refuse a count of processes that is none: 0, or below -1 (one per core)."""
    if jobs == 0 or jobs < -1:
        raise ArmsAnimationError(f"jobs {jobs}: give a number of processes >= 1, or -1 for "
                                 "one per core", option="jobs")


def _on_processes(files: Sequence[Path], work: Worker, jobs: int) -> Iterator[dict]:
    """The rows from ``jobs`` worker processes, started once for the whole batch.

    Starting a fresh interpreter that imports numpy and the fit costs 1-3 s a
    worker (joblib's loky did that): more than 50 files' fits. Where the system
    can, the workers are forked from this process with the fit already imported
    (70 ms for two); elsewhere they are spawned and import it once each.
    """
    if jobs == 1:  # no process to start: the same rows, in this process
        yield from (safely(work, file) for file in files)
        return
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    jobs = (os.cpu_count() or 1) if jobs == -1 else jobs
    context, initializer = _start_method()
    pending = {str(file): file for file in files}
    alone = False  # after a round that finished nothing: run the next file by itself
    while pending:
        group = list(pending.values())[:1] if alone else list(pending.values())
        finished = 0
        try:
            with ProcessPoolExecutor(min(jobs, len(group)), mp_context=context,
                                     initializer=initializer) as pool:
                futures = [pool.submit(safely, work, file) for file in group]
                for future in as_completed(futures):
                    row = future.result()
                    pending.pop(row["file"], None)
                    finished += 1
                    yield row
            alone = False
        except BrokenProcessPool as error:  # a worker died: out of memory, a crash in C code
            if alone:  # that file, by itself, took its process down
                file = pending.pop(str(group[0]))
                yield safely(_raiser(RuntimeError(f"the process fitting it died ({error})")),
                             file)
            alone = not alone and finished == 0


def _start_method():
    """Fork where it is the system's own way (Linux), with the fit imported first; else spawn."""
    import multiprocessing

    if sys.platform.startswith("linux"):
        _import_the_fit()
        return multiprocessing.get_context("fork"), None
    return multiprocessing.get_context("spawn"), _import_the_fit


def _import_the_fit() -> None:
    from ..core import fit  # noqa: F401
    from ..core.writers import c3d  # noqa: F401


CONNECT_SECONDS = 5.0  # the longest a batch waits for its scheduler (less if Dask's config says)


def connect(address: str):
    """A Dask client of the scheduler at ``address``, or one line saying it cannot be reached."""
    _probe(address)
    try:
        import dask
        from dask.distributed import Client
        from dask.utils import parse_timedelta
    except ImportError:
        raise ArmsAnimationError("a Dask scheduler needs dask.distributed: pip install "
                                 "'arms-animation[batch]'") from None
    configured = parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"), "s")
    seconds = min(configured, CONNECT_SECONDS)
    try:
        return _within(seconds + 1.0, functools.partial(Client, address, timeout=seconds))
    except Exception as error:  # not a scheduler at all: garbage for a handshake, say
        raise ArmsAnimationError(f"{address}: cannot reach the Dask scheduler ({error})",
                                 option="scheduler") from None


def _within(seconds: float, make: Callable[[], object]) -> object:
    """``make()``, or TimeoutError after ``seconds``.

    Dask bounds the connection but not the handshake read after it: a port that
    accepts and never answers (no scheduler there) would hold the batch for ever.
    The attempt runs in a daemon thread, which is left behind if it never ends.
    """
    import threading

    result: list = []

    def attempt() -> None:
        try:
            result.append(make())
        except Exception as error:
            result.append(error)

    thread = threading.Thread(target=attempt, name="dask-connect", daemon=True)
    thread.start()
    thread.join(seconds)
    if not result:
        raise TimeoutError(f"no answer in {seconds:g} s")
    if isinstance(result[0], Exception):
        raise result[0]
    return result[0]


def _probe(address: str) -> None:
    """Refuse at once a TCP address where nothing listens (Dask would retry until its timeout)."""
    import socket
    from urllib.parse import urlsplit

    try:
        where = urlsplit(address if "://" in address else f"tcp://{address}")
        host, port = where.hostname, where.port
    except ValueError:
        return  # Dask says what is wrong with it
    if where.scheme not in ("tcp", "tls") or not host or not port:
        return
    try:
        socket.create_connection((host, port), timeout=CONNECT_SECONDS).close()
    except OSError as error:
        raise ArmsAnimationError(f"{address}: cannot reach the Dask scheduler "
                                 f"({error.strerror or error})", option="scheduler") from None


def _on_dask(files: Sequence[Path], work: Worker, scheduler) -> Iterator[dict]:
    """The rows from a Dask cluster: ``scheduler`` its address, or a client of it."""
    from dask.distributed import as_completed as arrived

    client = connect(scheduler) if isinstance(scheduler, str) else scheduler
    return _collect(client, files, work, arrived)


def _collect(client, files: Sequence[Path], work: Worker, as_completed) -> Iterator[dict]:
    with client:
        futures = client.map(safely, [work] * len(files), list(files), pure=False)
        where = {future.key: file for future, file in zip(futures, files, strict=True)}
        for future in as_completed(futures):
            try:
                yield future.result()
            except Exception as error:  # a worker lost, a result that did not come back
                yield safely(_raiser(error), where[future.key])


def _lost(file: Path) -> dict:
    raise RuntimeError("no result came back for this file")


def _raiser(error: Exception) -> Worker:
    def work(file: Path) -> dict:
        raise error
    return work


def write_summary(rows: Iterable[dict], path: Path) -> None:
    """The summary table as CSV, written whole or not at all."""
    text = io.StringIO()
    writer = csv.DictWriter(text, COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_atomic(path, text.getvalue())


def line(done: int, total: int, row: dict) -> str:
    """One progress line per finished file."""
    name = Path(row["file"]).name
    count = f"[{done:>{len(str(total))}}/{total}]"
    if row["status"] != FITTED:
        return f"{count} failed {name}: {row['error']}"
    return (f"{count} fitted {name}: {row['fitted_frames']} of {row['frames']} frames, "
            f"RMSE {row['rmse_mm']} mm, {row['markers']}")


def run(patterns: Sequence[str], out_dir: str | os.PathLike, work_for: Callable[[Path], Worker],
        jobs: int = 1, scheduler: str | None = None) -> int:
    """The whole batch from the command line; the exit status (0: every file fitted, else 1).

    ``work_for(out_dir)`` gives the worker, so the options reach every process. Everything
    is checked before the output folder is made; a batch refused or stopped before its first
    file leaves no folder of its own making behind.
    """
    check_jobs(jobs)
    files = recordings(patterns)
    target = check_output_dir(out_dir, option="output_dir")
    outputs(files, target)  # clashes: before any work
    cluster = connect(scheduler) if scheduler else None  # unreachable: nothing made
    existed = target.exists()
    folder = prepare(out_dir)
    try:
        started = time.time()
        rows = run_batch(files, work_for(folder), jobs=jobs, scheduler=cluster,
                         progress=lambda done, total, row: print(line(done, total, row),
                                                                 flush=True))
        _sweep(folder, started)
        summary = folder / SUMMARY
        write_summary(rows, summary)
    except BaseException:  # Ctrl-C, a full disk: the folder goes too if it holds nothing
        if not existed:
            _remove_if_empty(folder)
        raise
    failed = sum(row["status"] != FITTED for row in rows)
    print(f"{summary}: {len(rows) - failed} of {len(rows)} recordings fitted")
    if failed:
        print(f"error: {failed} of {len(rows)} recordings could not be fitted "
              f"(listed in {summary})", file=sys.stderr)
        return 1
    return 0


def _remove_if_empty(folder: Path) -> None:
    try:
        folder.rmdir()  # only ever removes an empty folder
    except OSError:
        pass  # something was written: the user keeps it


def _sweep(folder: Path, started: float) -> None:
    """Remove the half-written files of workers that died during this batch.

    Every output is written to a temporary file beside it and renamed when
    whole; a process killed in between leaves the temporary file. Once every
    row is in, no worker of this batch is writing, so one made since it began
    is an orphan.
    """
    for leftover in folder.glob(".arms_*.tmp*"):
        try:
            if leftover.stat().st_mtime >= started - 1.0:
                leftover.unlink()
        except OSError:
            pass  # gone already, or not ours to remove


SINGLE_FILE = ("output", "report", "motion_out", "plot")


def from_args(args, options: FitOptions, keep: KeepOptions | None = None) -> int:
    """``fit DIR_OR_GLOB ... --output-dir OUT``: the ``fit`` command's options, every file."""
    given = [name for name in SINGLE_FILE if getattr(args, name, None)]
    if given:
        raise ArmsAnimationError(f"--{given[0].replace('_', '-')} is for one recording; with "
                                 "--output-dir each gets OUT/NAME.c3d and OUT/NAME.json")
    patterns = args.recording if isinstance(args.recording, list) else [args.recording]
    check_inputs(options)
    return run(patterns, args.output_dir, lambda folder: fit_worker(folder, options, keep),
               jobs=args.jobs, scheduler=args.scheduler)


def check_inputs(options: FitOptions) -> None:
    """The marker set and the files every fit reads, checked once: a typo there is one line
    and exit 2, not one failed row per recording."""
    from ..core.marker_sets import mapping_file
    from ..core.plugin_gait.subject_file import read_subject_file

    mapping_file(options.markers, options.hips)
    for option in ("static", "functional_trial"):
        given = getattr(options, option)
        if isinstance(given, str | os.PathLike) and not Path(given).is_file():
            what = "is not a file" if Path(given).exists() else "no such file"
            raise ArmsAnimationError(f"{os.fspath(given)}: {what}", option=option)
    if options.subject is not None:
        read_subject_file(options.subject)


def fit_worker(out_dir: Path, options: FitOptions | None = None,
               keep: KeepOptions | None = None) -> Worker:
    """The worker that fits one file into ``out_dir``: picklable, for processes and Dask."""
    from ..core.fit_options import FitOptions

    return functools.partial(fit_file, out_dir=out_dir, options=options or FitOptions(),
                             keep=keep)


def fit_file(file: Path, out_dir: Path, options: FitOptions,
             keep: KeepOptions | None = None) -> dict:
    """Fit one recording into ``out_dir`` (NAME.c3d, NAME.json); its summary row; the fitted
    file keeps the recording as ``keep`` says (its warnings go into the report)."""
    from ..core.fit import fit
    from ..core.writers.c3d import write_animation

    result = fit(file, options)
    target = (out_dir / file.name).with_suffix(".c3d")
    said = write_animation(target, result.animation, angles=result.angles or options.angles,
                           keep=keep)
    report = replace(result.report, warnings=(*result.report.warnings, *said))
    write_atomic(target.with_suffix(".json"), report.to_json())
    return {"frames": report.frames, "fitted_frames": report.fitted_frames,
            "rmse_mm": _rounded(report.rmse_mm), "markers": report.markers}


def _rounded(value) -> float | str:
    return "" if value is None else round(float(value), 2)


def _one_line(error: BaseException) -> str:
    from . import hint

    text = (hint(error) if isinstance(error, ArmsAnimationError) else str(error)).strip()
    text = text or type(error).__name__
    if not isinstance(error, ArmsAnimationError):
        text = f"{type(error).__name__}: {text}"
    return text.splitlines()[0]

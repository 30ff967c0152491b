"""Monte Carlo campaigns: ``attitude.campaign.run(spec, out=DIR)``, on every core of
this machine or, given a ``distributed.Client``, on a Dask cluster.

A campaign is the TOML file ``attitude campaign SPEC --out DIR`` runs (the format
is in the README's campaign section); both write the same files into ``DIR``, byte
for byte: ``runs.parquet``, ``summary.json``, ``figures/``, the spec's copy and the
journal that ``resume=True`` continues from.

On Dask, the runs go out in chunks of about ``chunk_seconds`` of work each (the cost
of a run measured first on this machine, on a few runs kept as results); each worker
runs its chunk in the native package, one thread, the GIL released, and returns its
records, which are appended to the journal as they come. A chunk of a worker that
is lost is given again by the scheduler, and a run recorded twice is kept once, so
no run is lost and the files are those of the local engine. The workers need the
``attitude`` package, and the spec's files (a scenario file, an FMU) at the same
path as here.

``python -m attitude.campaign SPEC --out DIR [--dask tcp://HOST:8786] [--resume]``
is what ``attitude campaign ... --dask`` starts.

:func:`view` shows a finished campaign in Rerun (the ``attitude[view]`` extra): its
runs flown again, overlaid, the failed ones marked, one opened in full;
``python -m attitude.campaign view DIR [--full K] [--rrd FILE]`` does it from the
shell.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterable, List, Optional, Tuple, Union

from . import _native
from .result import RunResult

if TYPE_CHECKING:  # the Rerun SDK is an optional extra (its name is taken by rerun() here)
    import rerun as rerun_sdk

__all__ = ["CampaignResult", "Progress", "VIEW_RUNS", "rerun", "records", "run", "view", "main"]

#: The most runs :func:`view` flies again when not told which (the first ones): a run
#: of the repository's PD campaign holds about a megabyte of rows.
VIEW_RUNS = 200


@dataclass(frozen=True)
class Progress:
    """How far a campaign has come: runs finished (``done`` of ``total``, those
    before a resume included), runs that failed to run, and seconds since it
    started."""

    done: int
    total: int
    failed: int
    elapsed: float


@dataclass(frozen=True)
class CampaignResult:
    """A campaign's outcome: its output directory, the summary as printed
    (``text``) and as ``summary.json`` holds it (``summary``), and whether it was
    stopped before every run finished."""

    out: Path
    text: str
    summary: Dict[str, Any]
    stopped: bool


def _spec_args(spec: Union[str, "os.PathLike[str]"]):
    """``(spec, is_path, base_dir)`` for the native module: a path to a campaign
    file, or a campaign's TOML text (relative paths in it from the working
    directory)."""
    if isinstance(spec, os.PathLike) or (isinstance(spec, str) and "\n" not in spec and "=" not in spec):
        return os.fspath(spec), True, ""
    return spec, False, os.getcwd()


def _result(out: Path, text: str, stopped: bool) -> CampaignResult:
    summary = json.loads((out / "summary.json").read_text())
    return CampaignResult(out=out, text=text, summary=summary, stopped=stopped)


def _run_chunk(spec_text: str, base_dir: str, runs: List[int]) -> bytes:
    """A worker's task: the records of ``runs``, as the journal holds them."""
    return _native.campaign_run_chunk(spec_text, base_dir, runs)


def _chunk_size(driver, todo: List[int], chunk_seconds: float, progress_of) -> int:
    """Runs the first pending runs here, doubling their number until they take a
    tenth of ``chunk_seconds`` or more, keeps their records, and returns the chunk
    size that makes about ``chunk_seconds`` of work."""
    taken, count, spent = 0, 1, 0.0
    while taken < len(todo) and spent < 0.1 * chunk_seconds:
        runs = todo[taken : taken + count]
        started = time.perf_counter()
        progress_of(driver.append(_native.campaign_run_chunk(driver.spec_text, driver.base_dir, runs)))
        spent += time.perf_counter() - started
        taken += len(runs)
        count *= 2
    del todo[:taken]
    per_run = spent / max(taken, 1)
    return max(1, math.ceil(chunk_seconds / max(per_run, 1e-9)))


def _run_dask(driver, client, chunk_seconds: float, chunk_runs: Optional[int], report) -> None:
    """Runs the driver's pending runs on the Dask cluster of ``client``."""
    from distributed import as_completed

    todo = list(driver.pending)
    size = chunk_runs if chunk_runs is not None else _chunk_size(driver, todo, chunk_seconds, report)
    chunks = [todo[i : i + size] for i in range(0, len(todo), size)]
    # The spec goes to every worker once, not with each chunk.
    spec = client.scatter(driver.spec_text, broadcast=True)
    futures = [client.submit(_run_chunk, spec, driver.base_dir, chunk, pure=False) for chunk in chunks]
    try:
        for future in as_completed(futures):
            report(driver.append(future.result()))
            future.release()
    except BaseException:
        client.cancel(futures)
        raise


def run(
    spec: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    client=None,
    *,
    threads: Optional[int] = None,
    resume: bool = False,
    chunk_seconds: float = 1.0,
    chunk_runs: Optional[int] = None,
    progress: Optional[Callable[[Progress], None]] = None,
) -> CampaignResult:
    """Runs campaign ``spec`` (a campaign file's path, or its TOML text) into the
    directory ``out``.

    Without ``client``, on ``threads`` threads of this machine (default: every
    core), the GIL released; with a ``distributed.Client``, on its cluster in
    chunks of about ``chunk_seconds`` of work (or ``chunk_runs`` runs each), the
    results gathered here. ``resume=True`` finishes an interrupted campaign in
    ``out``. ``progress`` is called as runs finish (on Dask, once per chunk).
    Ctrl-C stops the campaign with what finished written, then raises
    KeyboardInterrupt. Raises ValueError for a campaign that is not valid (its
    sentence names the cause), FileNotFoundError for a missing file.
    """
    out = Path(out)
    args = _spec_args(spec)
    if client is None:
        if threads is not None and threads < 1:
            raise ValueError("a campaign needs at least one thread")
        text, stopped = _native.campaign_run_local(*args, os.fspath(out), threads or 0, resume)
        return _result(out, text, stopped)
    if chunk_runs is not None and chunk_runs < 1:
        raise ValueError("a chunk needs at least one run")
    if not chunk_seconds > 0:
        raise ValueError(f"chunk_seconds must be positive but is {chunk_seconds}")
    driver = _native.CampaignDriver(*args, os.fspath(out), resume)
    state = {"done": driver.runs - len(driver.pending), "failed": 0}
    started = time.perf_counter()

    def report(appended) -> None:
        runs, failed = appended
        state["done"] += len(runs)
        state["failed"] += failed
        if progress is not None:
            progress(Progress(state["done"], driver.runs, state["failed"], time.perf_counter() - started))

    try:
        _run_dask(driver, client, chunk_seconds, chunk_runs, report)
    finally:
        text, stopped = driver.finish()
    return _result(out, text, stopped)


def records(out: Union[str, "os.PathLike[str]"]) -> List[Tuple[int, bool, str]]:
    """The runs recorded in the campaign directory ``out`` (its journal), in run
    order, as runs.parquet has them: ``(run, passes, reason)``, the reason (a
    failure to run, or the requirements missed) empty for a run that passes."""
    return _native.campaign_records(os.fspath(out))


def rerun(out: Union[str, "os.PathLike[str]"], runs: Iterable[int]) -> List[Tuple[RunResult, Optional[str]]]:
    """The runs ``runs`` of the campaign in ``out`` flown again (the GIL released),
    each as the :class:`RunResult` ``attitude.run`` gives, with every variable at
    every communication point (the rows of ``attitude campaign rerun DIR --run K``),
    and why it failed to run (None when it integrated to the end; its rows stop
    there). Raises ValueError for a run the campaign does not have."""
    flown = _native.campaign_rerun(os.fspath(out), [int(k) for k in runs])
    return [(RunResult(data), failure) for data, failure in flown]


def view(
    out_dir: Union[str, "os.PathLike[str]"],
    runs: Optional[Iterable[int]] = None,
    full: Optional[int] = None,
    path: Optional[Union[str, "os.PathLike[str]"]] = None,
    spawn: bool = False,
) -> "rerun_sdk.RecordingStream":
    """Shows the campaign in ``out_dir`` in Rerun (``attitude.view_runs``): the runs
    ``runs`` (default: those its journal records, the first :data:`VIEW_RUNS` of them,
    with a note on stderr when there are more) flown again and overlaid, every run's
    body-axis tips as traces ``runs/<run>/tip_<axis>``, the runs that fail (to run,
    or a requirement) grey, labelled with why and marked at their last row, and run
    ``full`` (flown too if not among them) in full under ``run/``. ``path`` (an
    ``.rrd`` file) and ``spawn`` as in ``attitude.view``."""
    from .view import view_runs

    recorded = records(out_dir)
    if runs is None:
        selected = [k for k, _, _ in recorded[:VIEW_RUNS]]
        if len(recorded) > VIEW_RUNS:
            print(f"viewing the first {VIEW_RUNS} of {len(recorded)} runs; runs= chooses others", file=sys.stderr)
    else:
        selected = [int(k) for k in runs]
    if full is not None and full not in selected:
        selected.append(int(full))
    why = {k: reason for k, passes, reason in recorded if not passes}
    flown = rerun(out_dir, selected)
    failed = {}
    for k, (_, failure) in zip(selected, flown):
        if k in why or failure is not None:
            failed[k] = why.get(k) or failure
    return view_runs([r for r, _ in flown], failed=failed, full=full, path=path, spawn=spawn, indices=selected)


def _view_main(argv: List[str]) -> int:
    """``python -m attitude.campaign view DIR [--full K] [--runs K ...] [--rrd FILE]
    [--spawn]``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m attitude.campaign view", description=view.__doc__)
    parser.add_argument("dir", help="the campaign's output directory")
    parser.add_argument("--full", type=int, metavar="K", help="open run K in full")
    parser.add_argument("--runs", type=int, nargs="+", metavar="K", help="the runs to overlay")
    parser.add_argument("--rrd", help="write the recording to this .rrd file")
    parser.add_argument("--spawn", action="store_true", help="show it in a viewer (the default without --rrd)")
    args = parser.parse_args(argv)
    try:
        view(args.dir, args.runs, args.full, args.rrd, args.spawn)
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if args.rrd:
        print(f"wrote {args.rrd}", file=sys.stderr)
    return 0


def _progress_line(p: Progress, width: int = 30) -> str:
    """The command line's progress bar."""
    filled = min(width, int(width * p.done / max(p.total, 1)))
    rate = p.done / max(p.elapsed, 1e-9)
    eta = f"{(p.total - p.done) / rate:.0f} s" if rate > 0 else "-"
    bar = "=" * filled + " " * (width - filled)
    return f"[{bar}] {p.done}/{p.total} runs  {rate:.1f} runs/s  {p.failed} failed  ETA {eta}"


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m attitude.campaign SPEC --out DIR [--dask ADDRESS] [--resume]``, or
    ``python -m attitude.campaign view DIR ...`` (:func:`view`; a spec file called
    ``view`` is ``./view``)."""
    import argparse

    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["view"]:
        return _view_main(argv[1:])
    parser = argparse.ArgumentParser(prog="attitude campaign", description="A Monte Carlo campaign.")
    parser.add_argument("spec", help="the campaign file (TOML)")
    parser.add_argument("--out", required=True, help="directory for the results")
    parser.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler, tcp://HOST:8786")
    parser.add_argument("--threads", type=int, help="threads of this machine (without --dask)")
    parser.add_argument("--resume", action="store_true", help="finish an interrupted campaign in --out")
    parser.add_argument("--chunk-seconds", type=float, default=1.0, help="work per Dask chunk [s]")
    args = parser.parse_args(argv)
    terminal = sys.stderr.isatty()

    def show(p: Progress) -> None:
        if terminal:
            print("\r" + _progress_line(p) + "\x1b[K", end="", file=sys.stderr, flush=True)

    client = None
    try:
        if args.dask is not None:
            from distributed import Client

            client = Client(args.dask)
        result = run(
            args.spec,
            args.out,
            client,
            threads=args.threads,
            resume=args.resume,
            chunk_seconds=args.chunk_seconds,
            progress=show,
        )
    except KeyboardInterrupt:
        print(f"\nstopped; what finished is in {args.out}, and --resume finishes it", file=sys.stderr)
        return 130
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        if client is not None:
            client.close()
    if terminal:
        print(file=sys.stderr)
    print(result.text, end="")
    print(f"wrote {args.out}")
    if result.stopped:
        s = result.summary
        print(
            f"error: stopped after {s['runs_done']} of {s['runs']} runs; what finished is in {args.out}, "
            "and --resume finishes it",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

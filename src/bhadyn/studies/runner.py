"""Running studies: all the cases of a call as one batch, each model at most once, resumed
where a previous call stopped.

Cases with the same resolved model in different studies of one call (the base case of
``positions``, ``rpm`` and ``wob``) run once and are copied (:func:`run_groups`). Executors
(:mod:`bhadyn.studies.executors`): ``workers=1`` runs in this process; otherwise a process
pool (spawned processes, default ``os.cpu_count()``); ``scheduler="tcp://HOST:PORT"``
submits the same cases to an existing Dask cluster. Nothing here prints: progress goes to a
callback of :class:`~bhadyn.studies.results.StudyEvent`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from bhadyn.analysis import run_problems
from bhadyn.io import folder_lock
from bhadyn.model import BHAModel, ModelError
from bhadyn.solve import duration_of
from bhadyn.studies.definition import Study, StudyError, load_study
from bhadyn.studies.executors import (
    DaskClient,
    Outcome,
    Task,
    dask_client,
    execute_dask,
    execute_pool,
    execute_serial,
    is_lost,
)
from bhadyn.studies.job import SUMMARY
from bhadyn.studies.plan import Case, plan_cases
from bhadyn.studies.report import finish_study
from bhadyn.studies.results import CaseResult, StudyEvent, StudyFailedError, StudyResult
from bhadyn.studies.store import (
    CASE_FILE,
    fresh_dir,
    is_finished,
    link_or_copy,
    read_json,
    write_case_file,
)

__all__ = ["Member", "run_groups", "run_studies", "run_study"]

#: Work after the cases of :func:`run_groups`: called with the pool they ran in (its workers
#: warm; None when they ran in this process or on Dask), how each folder got its result and
#: the errors.
Finisher = Callable[[Any, Mapping[Path, str], Mapping[Path, str]], None]

#: One folder of a group of equal models: the study it belongs to, its case and the folder.
Member = tuple[Study, Case, Path]


def run_studies(
    studies: Sequence[Study],
    out: str | Path,
    *,
    model: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    short: bool | None = None,
    workers: int | None = None,
    scheduler: str | DaskClient | None = None,
    shared_filesystem: bool = False,
    callback: Callable[[StudyEvent], None] | None = None,
    figures: bool = True,
    nest: bool | None = None,
) -> list[StudyResult]:
    """Run studies and write their folders; the cases of all of them run as one batch.

    Parameters
    ----------
    studies : the studies
    out : output folder; each study writes into ``out/<name>/`` when ``nest`` (default: when
        there is more than one study), else into ``out``
    model, overrides, short : see :func:`plan_cases`
    workers : processes of the local pool (default ``os.cpu_count()``); 1 runs in this process
    scheduler : a Dask scheduler address ``tcp://HOST:PORT`` (or a ``Client``); overrides
        ``workers``
    shared_filesystem : Dask workers write straight into ``out`` (which they must see at the
        same path) instead of sending the files back
    callback : receives a :class:`StudyEvent` when the batch is planned and after each case
    figures : write the study figures (the case figures are always written)

    Returns
    -------
    One :class:`StudyResult` per study. Cases that fail are reported there, not raised,
    unless nothing can be trusted (below).

    Raises
    ------
    StudyFailedError
        After the folders are written, when every case of the call failed, or when the
        process pool broke and left cases not run (a worker process died; or could not
        start, as when a script runs a study without ``if __name__ == "__main__":``). Its
        ``results`` are the studies' results.
    ModelError
        When a case's model is invalid, or its run could not be summarised (no measuring
        position, an analysis window longer than the run, ...:
        :func:`bhadyn.analysis.run_problems`), before anything runs; naming the case.
    bhadyn.io.FolderBusyError
        When another call holds a study's folder.
    """
    out = Path(out)
    nest = len(studies) > 1 if nest is None else nest
    if len({s.name for s in studies}) != len(studies):
        raise StudyError("two studies of one call share a name")
    if not nest and len(studies) > 1:
        raise StudyError("several studies need a folder each: nest=True (out/<name>/)")
    plans = [
        (
            s,
            out / s.name if nest else out,
            plan_cases(s, model=model, overrides=overrides, short=short),
        )
        for s in studies
    ]
    _refuse_unmeasurable((study, case) for study, _, cases in plans for case in cases)
    # Group the case folders of all studies by model digest: each model runs at most once.
    groups: dict[str, list[Member]] = {}
    for study, sdir, cases in plans:
        for case in cases:
            groups.setdefault(case.digest, []).append((study, case, sdir / "cases" / case.id))
    # Connect before touching any folder, so that a wrong address changes nothing.
    client, owned = dask_client(scheduler) if scheduler is not None else (None, False)
    try:
        with ExitStack() as held:
            # Each study folder is this call's alone (bhadyn.io.folder_lock): a second call
            # into one of them refuses instead of mixing cases.
            for sdir in sorted({sdir for _, sdir, _ in plans}):
                held.enter_context(folder_lock(sdir))
            results: list[StudyResult] = []

            def finish(pool: Any, how: Mapping[Path, str], errors: Mapping[Path, str]) -> None:
                results.extend(_results(plans, how, errors, figures, pool))

            run_groups(groups, workers, client, shared_filesystem, callback, follow_up=finish)
    finally:
        if owned and client is not None:
            client.close()
    _raise_if_failed(results)
    return results


def _raise_if_failed(results: list[StudyResult]) -> None:
    """Raise :class:`StudyFailedError` when the call has nothing to trust: every case
    failed, or cases were lost to a broken process pool."""
    cases = [c for r in results for c in r.cases]
    lost = [c for c in cases if is_lost(c.error)]
    if lost:
        raise StudyFailedError(
            f"the process pool broke: {len(lost)} of {len(cases)} cases were not run (a "
            "worker process died, or could not start). A script that runs a study in "
            "worker processes must do so under `if __name__ == \"__main__\":`, because each "
            "worker imports the script; the finished cases are kept and the same call "
            "resumes",
            results,
        )
    if cases and not any(c.ok for c in cases):
        first = next((c for c in cases if c.error), cases[0])
        why = (first.error or (first.summary or {}).get("message") or "").split("\n")[0]
        raise StudyFailedError(
            f"every case failed ({len(cases)}); {first.case.id}: {why or 'no summary'}",
            results,
        )


def _refuse_unmeasurable(cases: Iterable[tuple[Study, Case]]) -> None:
    """Raise :class:`ModelError` naming each case whose run could not be summarised
    (:func:`bhadyn.analysis.run_problems`), before anything runs."""
    problems = [
        (f"{study.name}/{case.id}: {path}", value, msg)
        for study, case in cases
        for path, value, msg in run_problems(case.model, duration_of(case.model))
    ]
    if problems:
        raise ModelError(problems)


def _results(
    plans: Sequence[tuple[Study, Path, list[Case]]],
    how: Mapping[Path, str],
    errors: Mapping[Path, str],
    figures: bool,
    pool: Any = None,
) -> list[StudyResult]:
    """The result of each planned study from how its case folders got their results. With
    a ``pool`` (the case pool, its workers warm) several studies write their files and
    figures side by side there; a study a worker could not finish is finished here."""
    jobs = []
    for study, sdir, cases in plans:
        case_results = []
        for case in cases:
            d = sdir / "cases" / case.id
            summary = read_json(d / SUMMARY) if how.get(d) != "error" else None
            case_results.append(CaseResult(case, d, summary, how.get(d, "error"), errors.get(d)))
        jobs.append((study, sdir, tuple(case_results)))
    if pool is None or len(jobs) < 2:
        return [finish_study(*job, figures=figures) for job in jobs]
    def submitted(job: tuple[Study, Path, tuple[CaseResult, ...]]) -> Any:
        try:
            return pool.submit(finish_study, *job, figures=figures)
        except Exception:  # noqa: BLE001 - a pool broken by a dead case worker
            return None

    def collected(job: tuple[Study, Path, tuple[CaseResult, ...]], fut: Any) -> StudyResult:
        try:
            if fut is not None:
                return fut.result()  # type: ignore[no-any-return]
        except Exception:  # noqa: BLE001 - a worker that died or failed: finish it here
            pass
        return finish_study(*job, figures=figures)

    futures = [submitted(job) for job in jobs]  # all submitted first: they run side by side
    return [collected(job, fut) for job, fut in zip(jobs, futures, strict=True)]


def run_groups(
    groups: Mapping[str, Sequence[Member]],
    workers: int | None,
    client: DaskClient | None,
    shared_filesystem: bool,
    callback: Callable[[StudyEvent], None] | None,
    light: bool = False,
    follow_up: Finisher | None = None,
) -> tuple[dict[Path, str], dict[Path, str]]:
    """Run each digest's model once (unless finished), copy it to its other folders; then
    ``follow_up`` with the pool the cases ran in (None when they did not run in a pool).

    Parameters
    ----------
    groups : ``{model digest: [(study, case, folder), ...]}``; the first folder of a group
        runs, the others get copies (hard links where possible)
    workers, client, shared_filesystem : the executor (see :func:`run_studies`); a client
        runs on Dask, else ``workers`` processes (1, or a single task: this process)
    callback : receives the :class:`StudyEvent` of the batch and of each case
    light : summary-only cases (no result.nc, no figures), as a calibration runs them
    follow_up : work that reuses the warm pool (the studies' files), called with the pool (or
        None) and the two mappings returned, complete by then

    Returns
    -------
    How each folder got its result (``"run"``, ``"skipped"``, ``"copied"``, ``"error"``), and
    the error text of each failed folder.

    Raises
    ------
    ModelError
        When a model's run could not be summarised (:func:`bhadyn.analysis.run_problems`),
        before any folder is touched.
    """
    _refuse_unmeasurable((m[0][0], m[0][1]) for m in groups.values() if m)
    how: dict[Path, str] = {}
    errors: dict[Path, str] = {}
    tasks: list[Task] = []
    for digest, members in groups.items():
        for study, case, d in members:
            if is_finished(d, digest, light, duration_of(case.model)):
                how[d] = "skipped"
                if not (d / CASE_FILE).is_file():
                    write_case_file(d, case, study.name, read_json(d / SUMMARY), None)
        if not any(d in how for _, _, d in members):
            _, case, first = members[0]
            fresh_dir(first)
            tasks.append(Task(digest, case.toml, first, light))
    total = len(tasks)
    if callback:
        callback(StudyEvent("planned", total=total, skipped=len(how)))
    n_done = 0

    def copy_group(digest: str) -> None:
        members = groups[digest]
        source = next((d for _, _, d in members if how.get(d) in ("run", "skipped")), None)
        for study, case, d in members:
            if d in how or source is None:
                continue
            fresh_dir(d)
            for f in source.iterdir():
                if f.name != CASE_FILE:
                    link_or_copy(f, d / f.name)
            write_case_file(d, case, study.name, read_json(d / SUMMARY), None)
            how[d] = "copied"

    def done(task: Task, outcome: Outcome) -> None:
        nonlocal n_done
        n_done += 1
        error = outcome.get("error")
        members = groups[task.key]
        study, case, _ = members[0]
        write_case_file(task.directory, case, study.name, outcome.get("summary"), error)
        if error:
            for _, _, d in members:
                how[d] = "error"
                errors[d] = error
        else:
            how[task.directory] = "run"
            copy_group(task.key)
        if callback:
            kind = "failed" if error else "finished"
            message = error.splitlines()[0] if error else ""
            callback(StudyEvent(kind, total=total, done=n_done, case=case.id, message=message))

    for digest in groups:
        copy_group(digest)  # models finished in one study's folder but not in another's
    in_pool = bool(tasks) and client is None
    in_pool = in_pool and (workers or os.cpu_count() or 1) > 1 and len(tasks) > 1
    if not tasks:
        pass
    elif client is not None:
        execute_dask(tasks, client, shared_filesystem, done)
    elif not in_pool:
        # One process is enough for one case, and spares spawning an interpreter.
        execute_serial(tasks, done)
    else:
        then = None if follow_up is None else lambda pool: follow_up(pool, how, errors)
        execute_pool(tasks, workers or os.cpu_count() or 1, done, then)
    if follow_up is not None and not in_pool:
        follow_up(None, how, errors)
    return how, errors


def run_study(study: Study | str | Path, out: str | Path, **kw: Any) -> StudyResult:
    """Run one study into ``out`` (see :func:`run_studies` for the keywords)."""
    if not isinstance(study, Study):
        found = load_study(study)
        if len(found) != 1:
            raise StudyError("run_study runs one study; use run_studies for 'all'")
        study = found[0]
    return run_studies([study], out, nest=False, **kw)[0]

"""``diffobs report DIR``: the pages of a folder and its index (docs/design.md §Index pages).

DIR is an experiment's folder (it has ``index.json``), or a folder of them (``runs/paper/``:
experiment folders, trade-off studies, single runs and pages at its top, and sub-folders of
the same kind, each indexed in turn). First every page that is missing, older than what it
draws or without its link back is rendered (each run's ``RUN.html`` beside its
``RUN.mcap``, each study's ``tradeoff.html``), then each experiment's index, then each
folder's own: an index of the indexes, the pages and the runs. In a folder of experiments an
experiment's index is written again only when it is stale by the same rule (its sources:
its ``index.json``, its run files and their pages); ``diffobs report EXPERIMENT_DIR``
always writes it.
"""

from __future__ import annotations

import contextlib
import json
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from diffobs.core import InputFileError, metadata_of, outcome_counts, write_whole

from ..read.runfile import open_run
from ..run_page.html import page_environment, render_report
from ..studies.tradeoff_page import open_study, render_tradeoff
from .index_links import INDEX, back_link
from .index_page import groups, read_index, render_experiment_index, run_files

Progress = Callable[[int, int, str], None]  # (steps done, steps in all, what was just done)
TITLE = re.compile(r"<title>(.*?)</title>", re.S)
STUDY = "tradeoff.json"
BACK = 'id="back-link"'  # reports/templates/back_link.html
HEAD = 16384  # characters of a page read for its title and back link
DEPTH = 3  # levels of sub-folders of experiments indexed below DIR


@dataclass
class Plan:
    """What ``report DIR`` finds in DIR and what it will write."""

    folder: Path
    experiments: list[Path] = field(default_factory=list)  # folders holding index.json
    studies: list[Path] = field(default_factory=list)  # folders holding tradeoff.json
    runs: list[Path] = field(default_factory=list)  # single runs at the folder's top
    pages: list[Path] = field(default_factory=list)  # other pages at its top
    folders: list[Plan] = field(default_factory=list)  # sub-folders of experiments, indexed
    own: bool = False  # DIR is itself an experiment's folder

    @property
    def indexes(self) -> list[Path]:
        """Every index the command writes (the folder's last)."""
        subs = [] if self.own else [e / INDEX for e in self.experiments]
        return [i for f in self.folders for i in f.indexes] + subs + [self.folder / INDEX]

    @property
    def every(self) -> list[Plan]:
        """This plan and those of its sub-folders, the deepest first."""
        return [p for f in self.folders for p in f.every] + [self]


def stale(page: Path, *sources: Path) -> bool:
    """Whether ``page`` is missing, older than one of ``sources``, or without its link back
    to an index (written before there was one)."""
    if not page.is_file():
        return True
    made = page.stat().st_mtime_ns
    return any(s.is_file() and s.stat().st_mtime_ns > made for s in sources) or not _links_back(
        page
    )


def _links_back(page: Path) -> bool:
    """Whether ``page`` has its link back to an index (just after its <body>)."""
    try:
        with page.open(encoding="utf-8", errors="replace") as stream:
            return BACK in stream.read(HEAD)
    except OSError:
        return False


def plan(folder: Path, depth: int = DEPTH) -> Plan:
    """What ``folder`` holds to index, and its sub-folders that hold some (``depth`` levels
    down); nothing is bad input (exit 2)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputFileError(str(folder), "no such folder")
    if (folder / "index.json").is_file():
        return Plan(folder, experiments=[folder], own=True)
    found = Plan(folder)
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and p.name[0] not in "._"):
        if (sub / "index.json").is_file():
            found.experiments.append(sub)
        elif (sub / STUDY).is_file():
            found.studies.append(sub)
        elif depth > 0:
            with contextlib.suppress(InputFileError):
                found.folders.append(plan(sub, depth - 1))
    found.runs = sorted(folder.glob("*.mcap"))
    runs = {r.with_suffix(".html") for r in found.runs}
    found.pages = sorted(p for p in folder.glob("*.html") if p.name != INDEX and p not in runs)
    if not (found.experiments or found.studies or found.runs or found.pages or found.folders):
        raise InputFileError(
            str(folder),
            "nothing to index: no index.json (an experiment's folder), and no experiment "
            "folders, trade-off studies, runs (.mcap) or pages (.html) in it or in its "
            "sub-folders",
        )
    return found


def report_folder(folder: Path, progress: Progress | None = None) -> tuple[Path, int, int]:
    """Render what is stale in ``folder`` and write its index; returns the index, how many
    pages were rendered and how many were up to date."""
    found = plan(folder)
    coming = found.indexes
    plans = found.every
    runs = [r for f in plans for e in f.experiments for r in run_files(e, read_index(e))]
    runs += [r for f in plans for r in f.runs]
    every_study = [s for f in plans for s in f.studies]
    pages = [r for r in runs if stale(r.with_suffix(".html"), r)]
    studies = [s for s in every_study if stale(s / "tradeoff.html", s / STUDY)]
    experiments = [
        e for f in plans for e in f.experiments if found.own or _index_stale(e, set(pages))
    ]
    comparisons = sum(len(groups(e, read_index(e))) for e in experiments)
    folders = [] if found.own else plans
    total = len(pages) + len(studies) + comparisons + len(experiments) + len(folders)
    done = 0

    def step(what: str) -> None:
        nonlocal done
        done += 1
        if progress:
            progress(done, total, what)

    for run in pages:
        render_report([open_run(run)], run.with_suffix(".html"), coming=coming)
        step(str(run.with_suffix(".html")))
    for study in studies:
        render_tradeoff([open_study(study)], study / "tradeoff.html", coming=coming)
        step(str(study / "tradeoff.html"))
    for experiment in experiments:
        render_experiment_index(experiment, coming, lambda e=experiment: step(f"{e}: a comparison"))
        step(str(experiment / INDEX))
    rendered = len(pages) + len(studies)
    kept = len(runs) + len(every_study) - rendered
    for each in folders:
        step(str(render_folder_index(each, coming)))
    return found.folder / INDEX, rendered, kept


def _index_stale(experiment: Path, rendered: set[Path]) -> bool:
    runs = run_files(experiment, read_index(experiment))
    sources = [experiment / "index.json", *runs, *(r.with_suffix(".html") for r in runs)]
    return any(r in rendered for r in runs) or stale(experiment / INDEX, *sources)


def _holds(found: Plan) -> str:
    """``3 experiments, 1 study, 2 pages, 1 run``: what a folder's index lists."""
    counts = [
        (len(found.folders), "folder"), (len(found.experiments), "experiment"),
        (len(found.studies), "study"), (len(found.pages), "page"), (len(found.runs), "run"),
    ]  # fmt: skip
    words = {"study": "studies"}
    return ", ".join(f"{n} {words.get(w, w + 's') if n != 1 else w}" for n, w in counts if n)


def _title(page: Path) -> str:
    """A page's <title> without its leading ``diffobs`` (``comparison: a, b``); its name if
    it has none."""
    try:
        with page.open(encoding="utf-8", errors="replace") as stream:
            head = stream.read(HEAD)
    except OSError:
        return page.stem
    found = TITLE.search(head)
    if not found:
        return page.stem
    return re.sub(r"^diffobs ", "", " ".join(found.group(1).split()))


def _run_row(run: Path) -> dict:
    """A single run's line: its name, description, status, checks, page (metadata only)."""
    records = metadata_of(run) or {}
    spec, summary = {}, {}
    try:
        spec = json.loads(records.get("diffobs.spec", {}).get("json", "{}"))
        summary = json.loads(records.get("diffobs.summary", {}).get("json", "{}"))
    except ValueError:
        pass
    checks = summary.get("checks") or []
    page = run.with_suffix(".html")
    return {
        "name": run.name,
        "href": page.name if page.is_file() else "",
        "description": spec.get("description", "") if isinstance(spec, dict) else "",
        "status": records.get("diffobs.summary", {}).get("status", "?"),
        "passed": sum(bool(c.get("passed")) for c in checks),
        "total": len(checks),
    }


def _experiment_row(folder: Path, top: Path) -> dict:
    document = read_index(folder)
    files = run_files(folder, document)
    description = ""
    if files:
        record = (metadata_of(files[-1]) or {}).get("diffobs.spec", {})
        try:
            description = json.loads(record.get("json", "{}")).get("description", "")
        except (ValueError, AttributeError):
            description = ""
    rows = document["runs"]
    return {
        "name": str(document.get("spec", folder.name)),
        "href": f"{folder.relative_to(top).as_posix()}/{INDEX}",
        "description": description,
        "outcomes": outcome_counts(rows),
        "passed": sum(int(r.get("checks_passed", 0)) for r in rows),
        "total": sum(int(r.get("checks_total", 0)) for r in rows),
        "monte_carlo": bool(document.get("statistics")),
    }


def render_folder_index(found: Plan, coming=()) -> Path:
    """Write ``found.folder/index.html``: its experiments, studies, pages and runs."""
    top = found.folder
    out = top / INDEX
    studies = []
    for folder in found.studies:
        page = folder / "tradeoff.html"
        study = open_study(folder)
        studies.append({
            "name": study.name,
            "href": page.relative_to(top).as_posix() if page.is_file() else "",
            "settings": len(study.rows),
        })  # fmt: skip
    html = (
        page_environment()
        .get_template("index.html")
        .render(
            kind="folder",
            name=top.resolve().name,
            experiments=[_experiment_row(e, top) for e in found.experiments],
            studies=studies,
            pages=[{"href": p.name, "title": _title(p)} for p in found.pages],
            folders=[
                {"name": f.folder.name, "href": f"{f.folder.name}/{INDEX}", "holds": _holds(f)}
                for f in found.folders
            ],
            runs=[_run_row(r) for r in found.runs],
            back_link=back_link(out, coming),
        )
    )
    write_whole(out, html)
    return out

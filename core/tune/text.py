"""A tuning as people read it: the table ``diffobs tune`` prints, and TUNED.yaml, the spec
patch that sets the tuned values (each with what it was in a comment on its line)."""

from __future__ import annotations

from pathlib import Path

import yaml

from ..identify.plan import extends_path
from ..runs.frame import run_file
from ..spec.load import parse_override, set_dotted
from .search import LIKELIHOOD, Tuning


def _g(x: float | None, digits: int = 4) -> str:
    return "—" if x is None else f"{x:.{digits}g}"


def _nis(diagnostics: dict) -> list[tuple[str, str]]:
    rows = []
    for kind, n in diagnostics.get("nis_mean", {}).items():
        low, high = n["band"]
        inside = "inside" if n["within"] else "outside"
        rows.append((f"NIS mean ({kind}, {n['dof']} dof)",
                     f"{_g(n['value'])} ({inside} [{_g(low)}, {_g(high)}])"))  # fmt: skip
    for kind, w in diagnostics.get("innovation_whiteness", {}).items():
        verdict = "white" if w["white"] else "NOT white"
        rows.append((f"innovations ({kind})",
                     f"{verdict}: {100 * w['share_outside']:.0f} % of lags outside"))  # fmt: skip
    return rows


def _prediction(diagnostics: dict) -> list[tuple[str, str]]:
    p = diagnostics.get("prediction_rms")
    if not p:
        return []
    rows = []
    for h in p["horizons"]:
        if h["x"] is None:
            continue
        rows.append((f"pose prediction RMS at {h['k']}·Δ ({_g(h['seconds'], 3)} s)",
                     f"x {_g(h['x'])} m, y {_g(h['y'])} m, θ {_g(h['theta'])} rad"))  # fmt: skip
    return rows


def tune_table(result: Tuning, source: str) -> str:
    """The settings before and after, the objective, then the diagnostics of both passes."""
    kind = result.spec.observer.kind
    lines = [
        f"tuned {kind} on {source} by {result.objective} ({result.evaluations} forward "
        f"passes from {result.starts} starts)"
    ]
    rows = [("setting", "before", "after", "searched")]
    for t in result.values:
        rows.append((" = ".join(t.knob.keys), _g(t.before), _g(t.after),
                     f"[{_g(t.knob.low)}, {_g(t.knob.high)}]"))  # fmt: skip
    if result.objective == LIKELIHOOD:
        rows.append(
            ("log-likelihood", _g(-result.score_before, 10), _g(-result.score_after, 10), "")
        )
    else:
        rows.append(("prediction score [1]", _g(result.score_before), _g(result.score_after), ""))
    before = dict(_nis(result.before) + _prediction(result.before))
    after = dict(_nis(result.after) + _prediction(result.after))
    for name in after:
        rows.append((name, before.get(name, "—"), after[name], ""))
    width = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        lines.append(f"{r[0]:<{width[0]}}  {r[1]:<{width[1]}}  {r[2]:<{width[2]}}  {r[3]}".rstrip())
    return "\n".join(lines)


def tuned_yaml(result: Tuning, extends: str, source: str, overrides: tuple[str, ...]) -> str:
    """TUNED.yaml: ``extends`` the spec tuned with, the ``--set`` overrides it was given,
    and the tuned values (each with its value before)."""
    sets = " ".join(f"--set {k}={_g(t.after, 8)}" for t in result.values for k in t.knob.keys)
    head = [
        f"# diffobs tune: {result.spec.observer.kind} on {source}, by {result.objective}",
        f"# ({result.evaluations} forward passes). Apply it as a spec (diffobs estimate LOG",
        "# --spec TUNED.yaml), extend it (extends: TUNED.yaml) or pass the values with --set:",
        f"#   {sets}",
        f"extends: {extends}",
    ]
    patch: dict = {}
    for item in overrides:
        key, value = parse_override(item)
        set_dotted(patch, key, value, where=f"--set {item}")
    tuned = {k: t for t in result.values for k in t.knob.keys}
    for key, t in tuned.items():
        set_dotted(patch, key, float(f"{t.after:.8g}"), where="diffobs tune")
    body = yaml.safe_dump(patch, sort_keys=False, allow_unicode=True).splitlines()
    return "\n".join(head + _comment(body, tuned)) + "\n"


def _comment(lines: list[str], tuned: dict) -> list[str]:
    """The dumped patch with ``# tuned, was …`` on the line of each tuned value."""
    out: list[str] = []
    path: list[str] = []
    for line in lines:
        indent = (len(line) - len(line.lstrip())) // 2
        key = line.strip().split(":", 1)[0]
        path = path[:indent] + [key]
        dotted = ".".join(path)
        if dotted in tuned:
            line = f"{line:<36}# tuned; was {_g(tuned[dotted].before, 8)}"
        out.append(line)
    return out


def write_tuned(result: Tuning, plan, out: Path) -> None:
    """TUNED.yaml at ``out``, whole or not at all (:func:`~..runs.frame.run_file`)."""
    loaded = plan.loaded
    text = tuned_yaml(result, extends_path(loaded.path, out), plan.estimate_entry["recording"],
                      tuple(loaded.overrides))  # fmt: skip
    with run_file(out) as stream:
        stream.write(text.encode("utf-8"))

"""The Foxglove plots an observer's declaration may name (``plots`` of
``core/sim/observers/base.py``), by key, and the User Scripts that feed them (:mod:`.layout`).

A Plot path can apply only a one-argument function to one field (``.@negative``,
``.@abs``: Lichtblick's panels/Plot/mathFunctions.ts), so v̂ ± 2σ is no path: a User Script
of the layout (its ``userNodes``: name and TypeScript source) reads the run's own
``/observer/estimate`` and publishes v̂ ± 2σ_v, ω̂ ± 2σ_ω and the NIS's 95 % band, another
the NEES's band from ``/observer/error``, under ``/studio_script/`` (where the apps run
scripts). Nothing is added to the run's file.
"""

from __future__ import annotations

from collections.abc import Sequence

from diffobs.core import OBSERVERS

from ..read.runfile import RunFile
from ..run_page.estimators import NEES_DOF, NIS_DOF, nis_dof
from ..run_page.notes import chi2_band, declared_plots

Series = tuple[str, str, str]  # (topic, field, label)
EST, ERR = "/observer/estimate", "/observer/error"
# The User Scripts' topics: ``/studio_script/diffobs<prefix><channel>``, one for each channel
# they read (the apps run a script only under /studio_script/). A field a script derives →
# the field of its channel it needs.
SCRIPT_ROOT = "/studio_script/diffobs"
DERIVED = {
    "v_lo": "sigma_v", "v_hi": "sigma_v", "omega_lo": "sigma_omega", "omega_hi": "sigma_omega",
    "nis_lo": "nis", "nis_hi": "nis", "nees_lo": "nees", "nees_hi": "nees",
}  # fmt: skip
Panels = tuple[tuple[str, str, tuple[Series, ...]], ...]
# The plots an observer's declaration may name (``plots``), by key.
OBSERVER_PLOTS: dict[str, Panels] = {
    "filter_sigma": (
        ("Plot!filter_v", "A filter's v̂ with ±2σ_v, over the truth v",
         ((EST, "v_hat", "v̂ [m/s]"), (EST, "v_lo", "v̂ − 2σ_v"), (EST, "v_hi", "v̂ + 2σ_v"),
          ("/robot/state", "v", "v [m/s]"))),
        ("Plot!filter_omega", "A filter's ω̂ with ±2σ_ω, over the truth ω",
         ((EST, "omega_hat", "ω̂ [rad/s]"), (EST, "omega_lo", "ω̂ − 2σ_ω"),
          (EST, "omega_hi", "ω̂ + 2σ_ω"), ("/robot/state", "omega", "ω [rad/s]"))),
    ),
    "nis": (
        ("Plot!nis", "NIS over the 95 % band of one χ² sample",
         ((EST, "nis", "NIS"), (EST, "nis_lo", "95 % band, low"),
          (EST, "nis_hi", "95 % band, high"))),
    ),
    "nees": (
        ("Plot!nees", "NEES of (v, ω) over the 95 % band of one χ²₂ sample",
         ((ERR, "nees", "NEES"), (ERR, "nees_lo", "95 % band, low"),
          (ERR, "nees_hi", "95 % band, high"))),
    ),
}  # fmt: skip


def observer_panels(runs: Sequence[RunFile]) -> Panels:
    """The panels the runs' observers declare (every registered observer's, with no run),
    each once, in the order declared."""
    if runs:
        keys = [key for run in runs for key in declared_plots(run)]
    else:
        keys = [key for observer in OBSERVERS.values() for key in observer.plots]
    unknown = sorted(set(keys) - set(OBSERVER_PLOTS))
    if unknown:
        raise ValueError(
            f"an observer declares the plots {unknown}, which no layout draws; the plots "
            f"are {sorted(OBSERVER_PLOTS)}"
        )
    return tuple(panel for key in dict.fromkeys(keys) for panel in OBSERVER_PLOTS[key])


def plot_path(prefix: str, topic: str, field: str) -> str:
    """The message path of ``topic.field`` of the run under ``prefix``; a derived field is
    its User Script's."""
    if field in DERIVED:
        return f"{SCRIPT_ROOT}{prefix}{topic}.{field}"
    return f"{prefix}{topic}.{field}"


def script(prefix: str, topic: str, run: RunFile | None) -> dict:
    """The User Script that publishes the derived fields of ``topic`` (of the run under
    ``prefix``): v̂ ± 2σ_v, ω̂ ± 2σ_ω and the NIS's band, or the NEES's band."""
    if topic == EST:
        dof = nis_dof(run.spec) if run is not None else NIS_DOF
        nis_lo, nis_hi = chi2_band(dof)
        fields = {
            "v_lo": "m.v_hat - 2 * m.sigma_v", "v_hi": "m.v_hat + 2 * m.sigma_v",
            "omega_lo": "m.omega_hat - 2 * m.sigma_omega",
            "omega_hi": "m.omega_hat + 2 * m.sigma_omega",
            "nis_lo": f"{nis_lo:.6g}", "nis_hi": f"{nis_hi:.6g}",
        }  # fmt: skip
        reads = ("v_hat", "omega_hat", "sigma_v", "sigma_omega")
        what = f"v̂ ± 2σ_v, ω̂ ± 2σ_ω and the 95 % band of one χ²_{dof} sample (the NIS's)"
    else:
        nees_lo, nees_hi = chi2_band(NEES_DOF)
        fields = {"nees_lo": f"{nees_lo:.6g}", "nees_hi": f"{nees_hi:.6g}"}
        reads, what = ("nees",), f"the 95 % band of one χ²_{NEES_DOF} sample (the NEES's)"
    source = "\n".join(
        [
            f"// diffobs layout: from {prefix}{topic}, {what},",
            "// for the layout's plots; the run's file holds none of it.",
            f'export const inputs = ["{prefix}{topic}"];',
            f'export const output = "{SCRIPT_ROOT}{prefix}{topic}";',
            f"type Input = {{ message: {{ {'; '.join(f'{r}: number' for r in reads)} }} }};",
            f"type Output = {{ {'; '.join(f'{f}: number' for f in fields)} }};",
            "export default function script(event: Input): Output {",
            *(["  const m = event.message;"] if topic == EST else []),
            f"  return {{ {', '.join(f'{f}: {e}' for f, e in fields.items())} }};",
            "}",
            "",
        ]
    )
    return {"name": f"diffobs{prefix}{topic}", "sourceCode": source}

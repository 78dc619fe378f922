"""R from the recording: what a filter's ``auto`` standard deviations mean over a log
(docs/design.md §Estimate, docs/recordings.md).

On a recording, ``auto`` is the recording's own noise, never the simulator's:

- the pose's R (``observer.measurement_noise: auto``): a diffobs run's recorded noise (its
  standard deviation on its targets, shared if it was); a PoseWithCovarianceStamped's or an
  Odometry's pose covariance (σ² the median over the messages of its x, y and yaw
  variances; its off-diagonal entries are not used); any other pose, or a covariance that is
  not given, is refused in one line asking for the values;
- the gyro's and the twist's ``std: auto``: the median of the variances the Imu or the
  Odometry gives, refused where they are not given (ROS's −1) or zero.

The estimate then runs, and records, the spec with those values written out.
"""

from __future__ import annotations

import json

import numpy as np
from pydantic import TypeAdapter, ValidationError

from ..errors import InputFileError
from ..sim.observers.continuous_discrete import MeasurementNoise, measurement_sigma
from ..spec.model import Noise, Spec
from .recording import Recording
from .series import Series

# Where the pose's R came from when the recording has none and diffobs tune searches it.
TUNED_R = "none in the recording: diffobs tune searches it"
R_START = MeasurementNoise(x=0.01, y=0.01, theta=0.01)  # chosen: where that search starts


def resolve_noise(
    spec: Spec, rec: Recording, pose_topic: str | None, variances: np.ndarray | None,
    read: dict[str, Series], tune_r: bool = False,
) -> tuple[Spec, dict[str, str]]:  # fmt: skip
    """``spec`` with its observer's ``auto`` standard deviations taken from the recording,
    and where each came from (by measurement kind); ``tune_r``: a pose R the recording
    does not give starts at :data:`R_START` (from :data:`TUNED_R`) instead of being refused."""
    o = spec.observer
    if not hasattr(o, "measurements"):
        return spec, {}
    update: dict = {}
    sources: dict[str, str] = {}
    path = str(rec.path)
    if o.measurements.pose and o.measurement_noise == "auto":  # type: ignore[attr-defined]  # a filter: it has both
        try:
            update["measurement_noise"], sources["pose"] = _pose_noise(
                spec, rec, pose_topic, variances
            )
        except InputFileError:
            if not tune_r:
                raise
            update["measurement_noise"], sources["pose"] = R_START, TUNED_R
    elif o.measurements.pose:
        sources["pose"] = "the spec's observer.measurement_noise"
    changed = {}
    for kind, keys in (("gyro", ("std",)), ("twist", ("v_std", "omega_std"))):
        given = getattr(o.measurements, kind)
        if given is None:
            continue
        values = {}
        for key, column in zip(keys, ("var_omega",) if kind == "gyro" else ("var_v", "var_omega"),
                               strict=True):  # fmt: skip
            if getattr(given, key) != "auto":
                continue
            recorded = _recorded_gyro_std(rec) if kind == "gyro" else None
            if recorded is not None:
                values[key] = recorded
                sources[kind] = "the recorded run's sensors.gyro"
                continue
            var = read[kind].column(column)
            if not (var > 0).all():
                raise InputFileError(
                    path,
                    f"{read[kind].topic} gives no {column[4:]} variance (−1: not provided, or 0) "
                    f"for observer.measurements.{kind}.{key}: auto; give the value "
                    f"(--set observer.measurements.{kind}.{key}=…)",
                )
            values[key] = float(np.sqrt(np.median(var)))
        sources.setdefault(kind, f"{read[kind].topic}'s covariance" if values else "the spec")
        if values:
            changed[kind] = given.model_copy(update=values)
    if "wheel_speeds" in read:
        sources["wheel_speeds"] = "the spec"
    if changed:
        update["measurements"] = o.measurements.model_copy(update=changed)
    if not update:
        return spec, sources
    return spec.model_copy(update={"observer": o.model_copy(update=update)}), sources


def _pose_noise(spec: Spec, rec: Recording, topic: str | None, variances) -> tuple:
    path = str(rec.path)
    ask = (
        "give observer.measurement_noise: {x: σ_x, y: σ_y, theta: σ_θ} [m, m, rad] "
        "(--set 'observer.measurement_noise={x: 0.01, y: 0.01, theta: 0.01}')"
    )
    if rec.is_diffobs_run:
        noise = _recorded_noise(rec)
        if noise is None or noise.kind == "none":
            raise InputFileError(
                path,
                f"a noise-free run: measurement_noise 'auto' has no noise to take R from; {ask}",
            )
        sigma, shared = measurement_sigma(spec.model_copy(update={"noise": noise}))
        x, y, th = sigma
        return MeasurementNoise(x=x, y=y, theta=th, shared=shared), "the recorded run's noise"
    if variances is None:
        kind = rec.topics[topic.partition(":")[0]].type if topic else "no pose"
        raise InputFileError(
            path,
            f"the pose {topic} ({kind}) carries no covariance, so measurement_noise 'auto' "
            f"cannot be taken from the recording; {ask}",
        )
    if not (variances > 0).all():
        raise InputFileError(
            path,
            f"the pose {topic} gives no covariance of x, y and yaw (entries 0, 7, 35 not "
            f"positive), so measurement_noise 'auto' cannot be taken from it; {ask}",
        )
    x, y, th = (float(v) for v in np.sqrt(np.median(variances, axis=0)))
    return MeasurementNoise(x=x, y=y, theta=th), f"{topic}'s pose covariance (median)"


def _recorded_spec(rec: Recording) -> dict:
    """The spec of the run a diffobs recording holds ({} if there is none)."""
    for part in rec.bag.parts:
        record = part.metadata.get("diffobs.spec")
        if record and "json" in record:
            try:
                data = json.loads(record["json"])
            except ValueError:
                return {}
            return data if isinstance(data, dict) else {}
    return {}


def _recorded_noise(rec: Recording):
    """The noise block of the run a diffobs recording holds (None if it cannot be read)."""
    try:
        return TypeAdapter(Noise).validate_python(_recorded_spec(rec).get("noise"))
    except ValidationError:
        return None


def _recorded_gyro_std(rec: Recording) -> float | None:
    """σ of a diffobs run's simulated gyro (None: not a run, or no gyro)."""
    if not rec.is_diffobs_run:
        return None
    gyro = (_recorded_spec(rec).get("sensors") or {}).get("gyro") or {}
    std = gyro.get("std")
    return float(std) if isinstance(std, int | float) and std > 0 else None

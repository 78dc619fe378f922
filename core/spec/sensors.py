"""The simulated proprioceptive sensors a spec may add (docs/design.md §Simulated sensors):
wheel encoders and a gyro, beside the pose measurement of the paper."""

from __future__ import annotations

from pydantic import Field

from .fields import Model, num


class WheelEncoders(Model):
    """Incremental encoders on both wheels, read at ``rate_hz``."""

    counts_per_rev: int = Field(gt=0, description="encoder counts per wheel revolution [1]")
    rate_hz: float = num("how often the counts are read [Hz]", gt=0)


class GyroSensor(Model):
    """A gyro about the vertical axis: ω plus a constant bias plus white noise."""

    std: float = num("σ of the gyro's white noise [rad/s]", ge=0)
    bias: float = num("its constant bias [rad/s]")
    rate_hz: float = num("its sample rate [Hz]", gt=0)


class Sensors(Model):
    wheel_encoders: WheelEncoders | None = Field(
        None, description="wheel encoders (JointState-like on /sensors/wheels)"
    )
    gyro: GyroSensor | None = Field(None, description="a gyro (Imu-like on /sensors/gyro)")

    @property
    def kinds(self) -> frozenset[str]:
        """The measurement kinds these sensors give a simulated run, beside the pose."""
        return frozenset(
            k for k, on in (("wheel_speeds", self.wheel_encoders), ("gyro", self.gyro)) if on
        )

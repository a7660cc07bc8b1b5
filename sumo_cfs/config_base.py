"""What every config model shares: strict validation (unknown keys, infinities and bools as
numbers refused, frozen values) and the ranges of the common physical quantities."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator

from .bool_numbers import refuse_bool_number
from .planning.params import finite as _range


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              use_attribute_docstrings=True)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_numbers(cls, value: object, info: ValidationInfo) -> object:
        """A bool is not a number (:mod:`sumo_cfs.bool_numbers`)."""
        kind = cls.model_fields[info.field_name].annotation if info.field_name else None
        return refuse_bool_number(value, kind)


MAX_STEPS = 10_000_000  # duration / T_r at most: a run must end
MAX_SEED = 2**31 - 1  # SUMO's --seed is a signed 32-bit int

Speed = _range(0, 100)  # [m/s]: 360 km/h
Length = _range(0, 50)  # a vehicle's dimension or a margin [m]
Seconds = _range(0, 3600)  # a time constant [s]
Coord = _range(-1e6, 1e6, open_lo=False)  # a position [m]
Share = _range(0, 1, open_lo=False)

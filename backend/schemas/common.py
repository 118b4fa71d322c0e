"""Base class of the response models, and the bounded types every request schema uses.

Every id, number and string a request carries is bounded here, so that the database never sees
a value it cannot hold (a 64-bit integer, a string without NUL) and arithmetic on it stays
finite."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from sim_worker.simulation.metrics import MAX_WEIGHT, Weight
from sim_worker.worker.contract import (
    ID_BOUND,
    JSON_INTEGER,
    LINE_PATTERN,
    TEXT_PATTERN,
    Id,
    Line,
    Text,
)

# Ids, lines, text and weights come from the worker contract and the simulator (one definition).
__all__ = [
    "ID_BOUND",
    "JSON_INTEGER",
    "LINE_PATTERN",
    "MAX_WEIGHT",
    "TEXT_PATTERN",
    "Id",
    "Index",
    "Line",
    "OrmModel",
    "Text",
    "Weight",
]


# A count or index in a request body: a JSON integer, 0 .. 2^53 - 1 (ID_BOUND).
Index = Annotated[int, Field(ge=0, lt=ID_BOUND), JSON_INTEGER]


class OrmModel(BaseModel):
    """A response read from ORM rows; every field is always sent (required in the OpenAPI)."""

    model_config = ConfigDict(
        from_attributes=True, json_schema_serialization_defaults_required=True
    )

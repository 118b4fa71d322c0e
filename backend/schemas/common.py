"""Base class of the response models, and the bounded types every request schema uses.

Every id, number and string a request carries is bounded here, so that the database never sees
a value it cannot hold (a 64-bit integer, a string without NUL) and arithmetic on it stays
finite."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

MAX_ID = 2**63 - 1  # the largest value a BIGINT (and SQLite's INTEGER) holds
MAX_WEIGHT = 1e6  # fitness weights: large enough for any sane scale, small enough to stay finite

# A database id: 1 .. 2^63 - 1.
Id = Annotated[int, Field(ge=1, le=MAX_ID)]
# A count or index stored in a 64-bit column: 0 .. 2^63 - 1.
Index = Annotated[int, Field(ge=0, le=MAX_ID)]
# One line of text: no control characters (NUL included).
LINE_PATTERN = r"^[^\x00-\x1f\x7f]*$"
Line = Annotated[str, Field(pattern=LINE_PATTERN)]
# Free text: tabs and line breaks, but no other control characters (NUL included).
TEXT_PATTERN = r"^[^\x00-\x08\x0b\x0c\x0e-\x1f\x7f]*$"
Text = Annotated[str, Field(pattern=TEXT_PATTERN)]
# A fitness weight: finite, 0 .. MAX_WEIGHT.
Weight = Annotated[float, Field(ge=0, le=MAX_WEIGHT, allow_inf_nan=False)]


class OrmModel(BaseModel):
    """A response read from ORM rows; every field is always sent (required in the OpenAPI)."""

    model_config = ConfigDict(
        from_attributes=True, json_schema_serialization_defaults_required=True
    )

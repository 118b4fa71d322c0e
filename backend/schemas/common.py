"""Base class of the response models: read from ORM rows."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class OrmModel(BaseModel):
    model_config = ConfigDict(from_attributes=True)

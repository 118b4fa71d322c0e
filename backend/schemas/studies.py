"""Studies: groups of campaigns read together, as the API takes and returns them."""

from __future__ import annotations

from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field

from backend.schemas.campaigns import CampaignOut
from backend.schemas.common import Line, OrmModel, Text


class StudyIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: Line = Field(min_length=1, max_length=200)
    description: Text = Field(default="", max_length=10_000)


class StudyOut(OrmModel):
    id: int
    name: str
    description: str
    owner_id: int
    created_at: datetime
    campaign_ids: list[int] = Field(description="its campaigns, oldest first")


class StudyDetail(StudyOut):
    campaigns: list[CampaignOut]

"""The example campaign specs (``examples/*.yaml``) that the create-campaign form starts from."""

from __future__ import annotations

import logging
from pathlib import Path

import yaml
from fastapi import APIRouter
from pydantic import BaseModel, ValidationError

from backend.api.deps import SettingsDep, Viewer
from backend.schemas.spec import CampaignSpec

router = APIRouter(prefix="/api/examples", tags=["campaigns"])
log = logging.getLogger(__name__)


class ExampleOut(BaseModel):
    """One example: its spec's name, the file it came from, and the spec, defaults filled in."""

    name: str
    file: str
    spec: CampaignSpec


def read_example(path: Path) -> ExampleOut | None:
    """The example in ``path``; None (and a logged warning) if it is not a valid spec."""
    try:
        spec = CampaignSpec.model_validate(yaml.safe_load(path.read_text()))
    except (OSError, yaml.YAMLError, ValidationError) as error:
        log.warning("example %s is left out: it is not a valid campaign spec: %s", path, error)
        return None
    return ExampleOut(name=spec.name, file=path.name, spec=spec)


@router.get("")
def list_examples(settings: SettingsDep, _: Viewer) -> list[ExampleOut]:
    """Every valid ``*.yaml`` in ``examples_dir``, by file name; read at each request, so an
    edited example shows at once. An invalid file is left out and logged."""
    paths = sorted(settings.examples_dir.glob("*.yaml"))
    return [example for example in map(read_example, paths) if example is not None]

"""docs/api-guide.md lists every route of the server: a route added without its line fails here."""

from __future__ import annotations

from pathlib import Path

from backend.core.config import Settings
from backend.main import create_app

GUIDE = Path(__file__).resolve().parents[2] / "docs" / "api-guide.md"


def listed(path: str, lines: list[str]) -> bool:
    """The path in full, or its last segment (`/runs`) on a line that names the path above it
    (the table's `GET /api/campaigns/{campaign_id}/runs`, `/iterations`, ...)."""
    parent, _, last = path.rpartition("/")
    return any(f"`{path}" in line or f" {path}" in line for line in lines) or any(
        parent in line and f"/{last}`" in line for line in lines
    )


def test_every_route_of_the_openapi_schema_is_in_the_api_guide() -> None:
    paths = create_app(Settings(migrate_on_start=False)).openapi()["paths"]
    lines = [line for line in GUIDE.read_text().splitlines() if line.startswith("|")]
    missing = sorted(path for path in paths if not listed(path, lines))
    assert len(paths) > 40 and missing == []

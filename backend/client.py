"""The Python client of the StrideLab REST API for the CLI and scripts (the worker has its own,
sim_worker.worker.queue_client, on the same HTTP base)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any, Literal, TypeVar

from pydantic import BaseModel

from backend.schemas.campaigns import CampaignOut, IterationOut, RunOut, TrialOut
from backend.schemas.operator import (
    InvalidIn,
    ParameterFile,
    RobotQueueOut,
    ScoreIn,
    ScoreOut,
    SubmissionOut,
)
from backend.schemas.robots import HandoffIn
from backend.schemas.studies import StudyDetail, StudyOut
from sim_worker.worker.http_api import ApiError, HttpApi

__all__ = ["ApiError", "Client"]

M = TypeVar("M", bound=BaseModel)


def _parse(model: type[M], data: Any) -> M:
    """An answer as the server's schema; fields with a validation alias (an ORM column's name,
    such as CampaignOut.best_fitness) are read by their name, as the server wrote them."""
    return model.model_validate(data, by_name=True)


class Client(HttpApi):
    """``Client(server, token)``; ``Client.login(server, user, password)`` for a password."""

    @classmethod
    def login(cls, server: str, username: str, password: str) -> Client:
        client = cls(server)
        answer = client._call(
            "POST", "/api/auth/login", json={"username": username, "password": password}
        )
        client.http.headers["Authorization"] = f"Bearer {answer['access_token']}"
        return client

    # -- your account --------------------------------------------------------------------------

    def change_password(self, current: str, new: str) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST",
            "/api/auth/password",
            json={"current_password": current, "new_password": new},
        )
        return result

    def logout(self) -> dict[str, Any]:
        result: dict[str, Any] = self._call("POST", "/api/auth/logout")
        return result

    # -- campaigns -----------------------------------------------------------------------------

    def create_campaign(self, spec: dict[str, Any], *, start: bool = False) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST", "/api/campaigns", json=spec, params={"start": str(start).lower()}
        )
        return result

    def campaigns(self) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call("GET", "/api/campaigns")
        return result

    def campaign(self, campaign_id: int) -> dict[str, Any]:
        result: dict[str, Any] = self._call("GET", f"/api/campaigns/{campaign_id}")
        return result

    def control(
        self, campaign_id: int, action: Literal["start", "pause", "resume", "cancel"]
    ) -> dict[str, Any]:
        result: dict[str, Any] = self._call("POST", f"/api/campaigns/{campaign_id}/{action}")
        return result

    def eta(self, campaign_id: int) -> dict[str, Any]:
        result: dict[str, Any] = self._call("GET", f"/api/campaigns/{campaign_id}/eta")
        return result

    def iterations(self, campaign_id: int) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call("GET", f"/api/campaigns/{campaign_id}/iterations")
        return result

    def iterations_and_cursor(self, campaign_id: int) -> tuple[list[dict[str, Any]], int]:
        """The iterations and the last event id before they were read (X-Last-Event-Id)."""
        response = self.http.get(f"/api/campaigns/{campaign_id}/iterations")
        rows: list[dict[str, Any]] = self._answer(response)
        return rows, int(response.headers["X-Last-Event-Id"])

    def runs(self, campaign_id: int) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call("GET", f"/api/campaigns/{campaign_id}/runs")
        return result

    def trials(self, campaign_id: int, **filters: Any) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call(
            "GET", f"/api/campaigns/{campaign_id}/trials", params=filters
        )
        return result

    def export(self, campaign_id: int, kind: Literal["csv", "json"]) -> bytes:
        response = self.http.get(f"/api/campaigns/{campaign_id}/export.{kind}")
        if response.status_code >= 400:
            raise ApiError(response.status_code, response.text)
        return response.content

    def recording(self, trial_id: int) -> bytes:
        data: bytes = self._call("GET", f"/api/trials/{trial_id}/recording")
        return data

    def events(
        self, campaign_id: int | None = None, after: int | None = None
    ) -> Iterator[dict[str, Any]]:
        """Server-sent events as dicts (``kind``, ``campaign_id``, ...), until the caller stops."""
        path = "/api/events" if campaign_id is None else f"/api/campaigns/{campaign_id}/events"
        params = {} if after is None else {"after": after}
        with self.http.stream("GET", path, params=params, timeout=None) as response:
            if response.status_code >= 400:
                raise ApiError(response.status_code, response.read().decode())
            for line in response.iter_lines():
                if line.startswith("data: "):
                    yield json.loads(line[len("data: ") :])

    # -- typed calls (the server's own schemas): robots, studies, the operator's routes ----------

    def campaign_out(self, campaign_id: int) -> CampaignOut:
        return _parse(CampaignOut, self.campaign(campaign_id))

    def patch_campaign(self, campaign_id: int, **fields: Any) -> CampaignOut:
        answer = self._call("PATCH", f"/api/campaigns/{campaign_id}", json=fields)
        return _parse(CampaignOut, answer)

    def runs_out(self, campaign_id: int) -> list[RunOut]:
        return [_parse(RunOut, row) for row in self.runs(campaign_id)]

    def iterations_out(self, campaign_id: int) -> list[IterationOut]:
        return [_parse(IterationOut, row) for row in self.iterations(campaign_id)]

    def trials_out(self, campaign_id: int, **filters: Any) -> list[TrialOut]:
        return [_parse(TrialOut, row) for row in self.trials(campaign_id, **filters)]

    def studies(self) -> list[StudyOut]:
        return [_parse(StudyOut, row) for row in self._call("GET", "/api/studies")]

    def study(self, study_id: int) -> StudyDetail:
        return _parse(StudyDetail, self._call("GET", f"/api/studies/{study_id}"))

    def create_study(self, name: str, description: str = "") -> StudyOut:
        answer = self._call("POST", "/api/studies", json={"name": name, "description": description})
        return _parse(StudyOut, answer)

    def robots(self) -> list[dict[str, Any]]:
        """Every robot as the server answers it (``twin`` where the lab knows twins)."""
        result: list[dict[str, Any]] = self._call("GET", "/api/robots")
        return result

    def create_robot(self, body: dict[str, Any]) -> dict[str, Any]:
        """``{"name": ..., "notes": ..., "twin": {"seed": 34, "asymmetric": true}}``."""
        result: dict[str, Any] = self._call("POST", "/api/robots", json=body)
        return result

    def robot_twin(self, robot_id: int) -> dict[str, Any]:
        """The twin profile of a simulated robot (operator role): TwinProfile's JSON."""
        result: dict[str, Any] = self._call("GET", f"/api/robots/{robot_id}/twin")
        return result

    def hand_off(self, robot_id: int, body: HandoffIn) -> CampaignOut:
        answer = self._call(
            "POST", f"/api/robots/{robot_id}/handoff", json=body.model_dump(mode="json")
        )
        return _parse(CampaignOut, answer)

    def operator_robots(self) -> list[RobotQueueOut]:
        return [_parse(RobotQueueOut, r) for r in self._call("GET", "/api/operator/robots")]

    def operator_queue(self, robot_id: int) -> RobotQueueOut:
        answer = self._call("GET", f"/api/operator/robots/{robot_id}/next")
        return _parse(RobotQueueOut, answer)

    def parameter_file(self, trial_id: int) -> ParameterFile:
        answer = self._call("GET", f"/api/operator/trials/{trial_id}/parameters.json")
        return _parse(ParameterFile, answer)

    def score(self, robot_id: int, trial_id: int, entry: ScoreIn) -> SubmissionOut:
        return self._submit(robot_id, trial_id, "score", entry.model_dump(mode="json"))

    def correct(self, robot_id: int, trial_id: int, entry: ScoreIn) -> SubmissionOut:
        return self._submit(robot_id, trial_id, "correct", entry.model_dump(mode="json"))

    def invalidate(self, robot_id: int, trial_id: int, body: InvalidIn) -> SubmissionOut:
        return self._submit(robot_id, trial_id, "invalidate", body.model_dump(mode="json"))

    def _submit(
        self, robot_id: int, trial_id: int, action: str, body: dict[str, Any]
    ) -> SubmissionOut:
        path = f"/api/operator/robots/{robot_id}/trials/{trial_id}/{action}"
        return _parse(SubmissionOut, self._call("POST", path, json=body))

    def trial_scores(self, trial_id: int) -> list[ScoreOut]:
        """A real trial's audit trail, oldest first."""
        return [_parse(ScoreOut, r) for r in self._call("GET", f"/api/trials/{trial_id}/scores")]

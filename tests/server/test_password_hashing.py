"""Password hashes: argon2id with the production cost by default; the test session sets a cheap
cost through the same settings (tests/conftest.py), which the hash itself records."""

from __future__ import annotations

import pytest

from backend.core.config import Settings
from backend.services import auth

COST_VARIABLES = (
    "STRIDELAB_ARGON2_TIME_COST",
    "STRIDELAB_ARGON2_MEMORY_KIB",
    "STRIDELAB_ARGON2_PARALLELISM",
)


def test_the_production_cost_is_rfc_9106s_low_memory_argon2id(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    cheap = auth.hash_password("correct horse")  # this process's hasher: the tests' cost
    assert cheap.startswith("$argon2id$v=19$m=8,t=1,p=1$"), cheap
    for variable in COST_VARIABLES:
        monkeypatch.delenv(variable, raising=False)
    hasher = auth.password_hasher(Settings())
    hashed = hasher.hash("correct horse")
    assert hashed.startswith("$argon2id$v=19$m=65536,t=3,p=4$"), hashed
    assert hasher.verify(hashed, "correct horse") and auth.verify_password(hashed, "correct horse")
    # A cheap hash still verifies (the cost is read from the hash), and is due for a rehash.
    assert hasher.verify(cheap, "correct horse") and hasher.check_needs_rehash(cheap)


def test_the_cost_comes_from_the_settings() -> None:
    settings = Settings(argon2_time_cost=2, argon2_memory_kib=64, argon2_parallelism=2)
    hashed = auth.password_hasher(settings).hash("x")
    assert hashed.startswith("$argon2id$v=19$m=64,t=2,p=2$"), hashed
    assert not auth.verify_password(hashed, "y") and auth.verify_password(hashed, "x")

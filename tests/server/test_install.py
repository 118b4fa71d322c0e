"""scripts/uv_index_args.py: `make install` gives uv the package indexes that pip is set to."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "uv_index_args.py"


def script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("uv_index_args", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pips_indexes_and_wheel_folders_become_uv_options_once_each() -> None:
    listed = "\n".join(
        [
            ":env:.default-timeout='180'",
            ":env:.find-links='/opt/wheels'",
            "global.cert='/etc/ssl/certs/ca-certificates.crt'",
            "global.extra-index-url='file:///opt/pypi/simple file:///opt/more/simple'",
            "global.find-links='/opt/wheels'",
            "user.index-url='https://mirror.example/simple'",
        ]
    )
    assert script().uv_arguments(listed) == [
        *("--index-strategy", "unsafe-best-match"),
        *("--find-links", "/opt/wheels"),
        *("--extra-index-url", "file:///opt/pypi/simple"),
        *("--extra-index-url", "file:///opt/more/simple"),
        *("--index-url", "https://mirror.example/simple"),
    ]


def test_without_pip_settings_only_the_strategy_is_given() -> None:
    assert script().uv_arguments("") == ["--index-strategy", "unsafe-best-match"]

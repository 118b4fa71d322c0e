"""Print uv's index options for the package indexes that pip is configured with here.

uv reads neither pip's configuration files nor its ``PIP_*`` variables, so a machine whose pip
looks in local mirrors (``extra-index-url``, ``find-links``) would send uv to PyPI alone. This
reads ``pip config list`` (files and environment) and prints the same places as uv options, with
``--index-strategy unsafe-best-match``: like pip, take a pinned version from whichever index has
it. Run by the Makefile's install; prints nothing but the strategy where pip has no such setting.
"""

from __future__ import annotations

import ast
import subprocess
import sys

# pip's option name (the part after "global." or ":env:.") -> uv's option
UV_OPTIONS = {
    "index-url": "--index-url",
    "extra-index-url": "--extra-index-url",
    "find-links": "--find-links",
}


def uv_arguments(pip_config_list: str) -> list[str]:
    """uv's options for the lines of ``pip config list`` (``section.name='value'``), each
    place once, in pip's order."""
    arguments = ["--index-strategy", "unsafe-best-match"]
    seen: set[tuple[str, str]] = set()
    for line in pip_config_list.splitlines():
        key, _, quoted = line.partition("=")
        option = UV_OPTIONS.get(key.rpartition(".")[2])
        if option is None or not quoted:
            continue
        for place in str(ast.literal_eval(quoted)).split():
            if (option, place) not in seen:
                seen.add((option, place))
                arguments += [option, place]
    return arguments


def main() -> None:
    listed = subprocess.run(
        [sys.executable, "-m", "pip", "config", "list"], capture_output=True, text=True, check=False
    )
    print(" ".join(uv_arguments(listed.stdout)))


if __name__ == "__main__":
    main()

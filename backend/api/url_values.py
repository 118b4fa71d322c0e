"""A number or a boolean in a URL (path or query) is written one way, as JSON writes it.

Pydantic's lax parsing of the string would read ``7 ``, ``+7`` or ``7_0`` as 7, `` 0.5`` as
0.5 and ``yes``, ``on`` or ``1`` as true: a URL the schema calls invalid would name a row. An
integer is a JSON number without a fraction, as JSON Schema counts them (``7``, ``7.0``,
``7e0``). Each check goes after the parameter's ``Path``/``Query`` (a bound after a validator
falls out of the OpenAPI schema) and refuses with a 422 at the parameter, naming the rule.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from decimal import Decimal

from pydantic import BeforeValidator

_JSON_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")
_JSON_BOOLEAN = re.compile(r"true|false")
# More digits than any of the API's integers (all below 2^53) can have: refused before int()
# would spell out a number such as 1e999999999.
_MAX_INTEGER_DIGITS = 20


def _checked(pattern: re.Pattern[str], rule: str) -> Callable[[object], object]:
    def check(value: object) -> object:
        if isinstance(value, str) and pattern.fullmatch(value) is None:
            raise ValueError(f"must be {rule}")
        return value

    return check


_written_as_json_number = _checked(
    _JSON_NUMBER, "an integer written as a JSON number (no sign +, space or separator)"
)


def _integer(value: object) -> object:
    """A JSON number without a fraction, as an int; anything else left to pydantic."""
    number = _written_as_json_number(value)
    if not isinstance(number, str):
        return number
    exact = Decimal(number)
    if exact != exact.to_integral_value():
        raise ValueError("must be an integer (no fraction)")
    if exact.adjusted() >= _MAX_INTEGER_DIGITS:
        raise ValueError(f"must have at most {_MAX_INTEGER_DIGITS} digits")
    return int(exact)


URL_INTEGER = BeforeValidator(_integer)
URL_NUMBER = BeforeValidator(
    _checked(_JSON_NUMBER, "a JSON number (no sign +, space or separator)")
)
URL_BOOLEAN = BeforeValidator(_checked(_JSON_BOOLEAN, "true or false"))

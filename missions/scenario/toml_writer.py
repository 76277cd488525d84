"""Writing TOML: a resolved scene is stored as text in every dataset, and
``missions show`` prints it.  ``tomllib.loads(dumps_toml(data)) == data``.

The writing is :mod:`tomli_w`'s (the writer paired with the standard library's
``tomllib`` reader, by the author of ``tomli``, from which ``tomllib`` came); this module
adds the ``#`` comment header and the key syntax that ``--set`` shares.
"""

from __future__ import annotations

import re
from typing import Any

import tomli_w

from missions.scenario.errors import escape_controls

#: A bare TOML key (written without quotes), as ``--set KEY=VALUE`` accepts one part of KEY.
BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def dumps_toml(data: dict[str, Any], comment: str | None = None) -> str:
    """Serialise a dict of TOML values (as :mod:`tomllib` returns them) to TOML text.

    ``comment`` lines go first, as ``#`` comments, their control characters written as
    escapes (a TOML comment may hold none but a tab). ``tomllib.loads`` of the result
    gives ``data`` back.
    """
    lines = [f"# {line}" for line in escape_controls(comment or "").splitlines()]
    header = "\n".join(lines) + "\n\n" if lines else ""
    return header + tomli_w.dumps(data)

"""Write the parameter table of docs/formats.md from mtshapelets._params.PARAMS.

Usage::

    PYTHONPATH=src python scripts/params_doc.py          # rewrite the table
    PYTHONPATH=src python scripts/params_doc.py --check  # exit 1 if it is stale

The table is the one after ``<!-- model-keys: params -->``; tests/test_params.py
checks that it equals :func:`mtshapelets._params.params_markdown`.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from mtshapelets._params import params_markdown

FORMATS = Path(__file__).resolve().parents[1] / "docs" / "formats.md"
MARKER = "<!-- model-keys: params -->\n"
BLOCK = re.compile(re.escape(MARKER) + r"(.*?)(?=\n\n|\Z)", flags=re.S)


def documented_table(text: str) -> str:
    """Return the table that follows the marker in ``text``."""
    m = BLOCK.search(text)
    if m is None:
        raise SystemExit(f"{FORMATS}: no table after {MARKER.strip()}")
    return m.group(1)


def main(argv: list[str]) -> int:
    """Rewrite (or with ``--check`` compare) the table; return the exit status."""
    text = FORMATS.read_text(encoding="utf-8")
    want = params_markdown()
    if documented_table(text) == want:
        print("parameter table up to date")
        return 0
    if "--check" in argv:
        print(f"{FORMATS}: parameter table is stale; run scripts/params_doc.py")
        return 1
    FORMATS.write_text(BLOCK.sub(lambda _: MARKER + want, text, count=1), encoding="utf-8")
    print(f"wrote the parameter table of {FORMATS}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

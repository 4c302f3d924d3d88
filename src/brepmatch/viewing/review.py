from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from brepmatch.errors import BadInputError
from brepmatch.matching.result import write_json_atomic
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

FORMAT = "brepmatch.review"
VERSION = 1
VERDICTS = ("correct", "wrong", "extraneous", "missed")


def new_review(original: Part, updated: Part, matches_path: str | None, method: str | None) -> dict[Any, Any]:
    return {
        "format": FORMAT,
        "version": VERSION,
        "original": {"path": str(original.path), "sha256": original.sha256},
        "updated": {"path": str(updated.path), "sha256": updated.sha256},
        "matches": matches_path,
        "method": method,
        "judgements": {k: {} for k in KINDS},
    }


def load_review(path: str | Path, original: Part | None = None, updated: Part | None = None) -> dict[Any, Any]:
    """Read a review file; with parts given, refuse one made for other parts."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise BadInputError("review file not found", str(p)) from None
    except (OSError, ValueError, UnicodeDecodeError):
        raise BadInputError("not a review file (unreadable JSON)", str(p)) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise BadInputError("not a brepmatch review file", str(p))
    for side, part in (("original", original), ("updated", updated)):
        if part is not None and data.get(side, {}).get("sha256") != part.sha256:
            raise BadInputError(f"review file is for another {side} part (sha256 differs)", str(p))
    data.setdefault("judgements", {})
    for k in KINDS:
        data["judgements"].setdefault(k, {})
    return data


def judge(
    review: dict[Any, Any], kind: str, updated: int, verdict: str | None, original: int | None, counts: dict[Any, Any]
) -> None:
    """Record (or with ``verdict`` None, clear) one judgement; checks kinds and index ranges."""
    if kind not in KINDS:
        raise ValueError(f"unknown entity type {kind!r}")
    if not 0 <= updated < counts["updated"][kind]:
        raise ValueError(f"updated {kind} index {updated} out of range")
    if verdict is None:
        review["judgements"][kind].pop(str(updated), None)
        return
    if verdict not in VERDICTS:
        raise ValueError(f"unknown verdict {verdict!r}")
    if original is not None and not 0 <= original < counts["original"][kind]:
        raise ValueError(f"original {kind} index {original} out of range")
    if verdict == "missed" and original is None:
        raise ValueError("'missed' needs the original entity it should match")
    review["judgements"][kind][str(updated)] = {"verdict": verdict, "original": original}


def save_review(review: dict[Any, Any], path: str | Path) -> None:
    write_json_atomic(review, path)


def summary(review: dict[Any, Any]) -> dict[str, dict[str, int]]:
    """Per entity type: judged, and counts per verdict."""
    out: dict[str, dict[str, int]] = {}
    for k in KINDS:
        js = review["judgements"].get(k, {}).values()
        row = {v: 0 for v in VERDICTS}
        for j in js:
            row[j["verdict"]] = row.get(j["verdict"], 0) + 1
        out[k] = {"judged": sum(row.values()), **row}
    return out

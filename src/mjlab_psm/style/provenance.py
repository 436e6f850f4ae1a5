"""Which predictor a PSM run trains on, kept in its checkpoints.

The style rewards are the frozen predictor's forecasts, so a run resumed on
another predictor file would go on under another reward without notice. PSM's
runner saves the predictor's file name and SHA-256 in every checkpoint's
`infos` and refuses to continue a checkpoint on a predictor with other
contents (a copy under another path is the same predictor).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

from mjlab_psm.constants import LAFAN1_PREDICTOR, bundled_predictor_path

RECORD = "psm_predictor"
"""Key of the predictor's record in an rsl-rl checkpoint's `infos`."""


def predictor_record(path: str) -> dict[str, str]:
  """File name and SHA-256 of the predictor at `path` (empty: the bundled one)."""
  file = Path(path) if path else bundled_predictor_path()
  digest = hashlib.sha256(file.read_bytes()).hexdigest()
  return {"file": file.name, "sha256": digest}


def check_resumed_predictor(
  infos: dict[str, Any] | None, path: str, checkpoint: str | Path
) -> None:
  """Refuse to continue `checkpoint` (its saved `infos`) on the predictor at
  `path` (empty: the bundled one) unless it is the one the run trained on. A
  checkpoint that records none predates the record: it continues only on a
  predictor named explicitly."""
  saved = (infos or {}).get(RECORD)
  if saved is None:
    if path:
      return
    raise ValueError(
      f"{checkpoint} does not record its predictor (saved by mjlab-psm 0.1, "
      f"whose bundled predictor was assets/{LAFAN1_PREDICTOR}): name the "
      "file it was trained on with --predictor (mjlab train: "
      "--env.commands.psm.predictor-path)"
    )
  record = predictor_record(path)
  if saved["sha256"] != record["sha256"]:
    raise ValueError(
      f"{checkpoint} was trained on predictor {saved['file']} (sha256 "
      f"{saved['sha256'][:12]}{packaged_copy(saved)}), this run loads "
      f"{record['file']} ({record['sha256'][:12]}): a run continues on the "
      "predictor it started with, so name that file with --predictor "
      "(mjlab train: --env.commands.psm.predictor-path)"
    )


def packaged_copy(saved: dict[str, str]) -> str:
  """', packaged as PATH' where the package ships the recorded predictor."""
  path = bundled_predictor_path(saved["file"])
  if path.is_file() and predictor_record(str(path))["sha256"] == saved["sha256"]:
    return f", packaged as {path}"
  return ""

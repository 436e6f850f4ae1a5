"""Numeric CSV tables with errors that point at the offending line and column.

`np.loadtxt` would do the parsing, but its errors do not say which file, and it
accepts NaN; motion files are hand-edited and exported by many tools, so every
reader goes through here instead.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from mjlab_psm.motion.clip import ClipError


def read_numeric_csv(
  path: str | os.PathLike, header: bool, columns: int | None = None
) -> tuple[list[str], np.ndarray]:
  """(header names or [], (rows, columns) float64 table) of a comma-separated file.

  Blank lines are skipped. Every row must have `columns` cells (default: as many
  as the header, or as the first row) and every cell must be a finite number.
  Line numbers in errors are 1-based, as an editor shows them.
  """
  try:
    text = Path(path).read_text(encoding="utf-8-sig")
  except UnicodeDecodeError:
    raise ClipError(f"{path}: not a UTF-8 text file") from None
  lines = [(i + 1, line) for i, line in enumerate(text.splitlines()) if line.strip()]
  if not lines:
    raise ClipError(f"{path}: file is empty")
  names: list[str] = []
  if header:
    names = [c.strip() for c in lines[0][1].split(",")]
    lines = lines[1:]
    if not lines:
      raise ClipError(f"{path}: header but no data rows")
  rows = [line.split(",") for _, line in lines]
  width = columns or (len(names) if header else len(rows[0]))
  for (lineno, _), cells in zip(lines, rows, strict=True):
    if len(cells) != width:
      raise ClipError(
        f"{path}: line {lineno} has {len(cells)} columns, expected {width}"
      )
  try:
    table = np.array(rows, dtype=np.float64)
  except ValueError:
    raise ClipError(_first_bad_cell(path, names, lines, rows)) from None
  bad = ~np.isfinite(table)
  if bad.any():
    r, c = np.argwhere(bad)[0]
    raise ClipError(
      f"{path}: line {lines[r][0]}, column {c + 1}{_name(names, c)} is "
      f"{rows[r][c].strip()!r} (NaN or inf)"
    )
  return names, table


def _name(names: list[str], col: int) -> str:
  return f" ({names[col]})" if col < len(names) else ""


def _first_bad_cell(
  path: str | os.PathLike,
  names: list[str],
  lines: list[tuple[int, str]],
  rows: list[list[str]],
) -> str:
  for (lineno, _), cells in zip(lines, rows, strict=True):
    for c, cell in enumerate(cells):
      try:
        float(cell)
      except ValueError:
        return (
          f"{path}: line {lineno}, column {c + 1}{_name(names, c)} is not a "
          f"number: {cell.strip()!r}"
        )
  raise AssertionError("unreachable: numpy rejected a table of numbers")

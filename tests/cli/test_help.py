"""Every command's `--help` reads: wrapped to the terminal, no hard line break
mid-sentence, each default said once, no timing."""

import re

import pytest

from mjlab_psm.cli import COMMANDS, main


def _help(name: str, columns: int, monkeypatch, capsys) -> str:
  monkeypatch.setenv("COLUMNS", str(columns))
  with pytest.raises(SystemExit) as exit_info:
    main([*name.split(), "--help"])
  assert exit_info.value.code == 0
  return capsys.readouterr().out


def _option_rows(text: str) -> list[str]:
  """The rows of the option tables, without their margin (tyro's plain
  layout off a terminal: a section title, a rule, then rows until a blank)."""
  rows, inside = [], False
  for line in text.splitlines():
    if re.fullmatch(r" +-{10,} *", line):
      inside = True
    elif not line.strip():
      inside = False
    elif inside:
      rows.append(line[2:].rstrip())
  return rows


def _hard_breaks(text: str, columns: int) -> list[str]:
  """Help rows followed by a row whose first word would have fitted on them: a
  line break the docstring made, not the wrapping."""
  rows = [r for r in _option_rows(text) if not r.startswith("-" * 10)]
  assert rows, "no option table found"
  indents = [len(r) - len(r.lstrip()) for r in rows if r.startswith(" ")]
  if not indents:
    return []  # no row wraps, so none breaks
  col = max(set(indents), key=indents.count)
  width = columns - 3 - col  # a one-space margin each side, 2 before the rows
  found = []
  for row, after in zip(rows, rows[1:], strict=False):
    head, help_text, rest = row[:col], row[col:].strip(), after[col:].strip()
    bears_help = not head.strip() or head.endswith("  ")  # not a long flag alone
    continued = after[:col].strip() == "" and rest
    fits = help_text and continued and len(help_text) + 1 + len(rest.split()[0])
    if bears_help and fits and fits < width:
      found.append(f"{help_text!r} / {rest!r}")
  return found


@pytest.mark.parametrize("columns", [80, 200])
@pytest.mark.parametrize("name", list(COMMANDS))
def test_help_reads(name, columns, monkeypatch, capsys):
  text = _help(name, columns, monkeypatch, capsys)
  assert "--help" in text
  lines = [line for line in text.splitlines() if not line.startswith("usage:")]
  long = [line for line in lines if len(line) > columns]
  assert not long, long
  breaks = _hard_breaks(text, columns)
  assert not breaks, breaks
  assert "(default: )" not in text
  entries = re.split(r"\n  (?=-)", text)
  doubled = [e for e in entries if e.count("(default:") > 1]
  assert not doubled, doubled
  assert not re.search(r"\b(hour|minutes?)\b", text), "no timings in help"


def test_the_check_finds_a_hard_break(monkeypatch, capsys):
  """The detector itself: a docstring broken mid-sentence is reported."""
  import dataclasses

  import tyro

  @dataclasses.dataclass
  class Broken:
    clips: str = ""
    """A directory of clips, searched
    recursively, or one clip file."""

  monkeypatch.setenv("COLUMNS", "200")
  with pytest.raises(SystemExit):
    tyro.cli(Broken, args=["--help"])
  assert _hard_breaks(capsys.readouterr().out, 200)

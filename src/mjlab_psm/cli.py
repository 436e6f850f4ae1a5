"""`mjlab-psm COMMAND`: the command table and the one place that reports bad input.

Each command is a module of `mjlab_psm.scripts` with a config dataclass and
`run(cfg)`. Bad user input (a ValueError or a missing file, raised by the checks
of `mjlab_psm.inputs` and by the library) ends the command with one line,
`error: ...`, on stderr and exit status 1.
"""

from __future__ import annotations

import os
import sys
import textwrap
from collections.abc import Callable
from importlib import import_module

import tyro

from mjlab_psm.notices import torchscript_notices_hidden

COMMANDS: dict[str, tuple[str, str]] = {
  "train": ("train", "Train"),
  "export": ("export", "Export"),
  "data build": ("data_build", "DataBuild"),
  "data clear-contacts": ("data_clear_contacts", "DataClearContacts"),
  "predictor train": ("predictor_train", "PredictorTrain"),
  "predictor eval": ("predictor_eval", "PredictorEval"),
  "predictor posture": ("predictor_posture", "PredictorPosture"),
  "eval": ("eval", "Eval"),
  "reward-balance": ("reward_balance", "RewardBalance"),
  "goals": ("goals", "Goals"),
  "render": ("render", "Render"),
  "sim2sim": ("sim2sim", "Sim2Sim"),
}
"""Command name -> (its module in `mjlab_psm.scripts`, the module's config class),
imported when the command runs."""

USAGE_COLUMNS = 88
"""Width `mjlab-psm --help` wraps the command summaries to."""


def command(name: str) -> tuple[type, Callable[..., None]]:
  """(config class, run) of a command."""
  module_name, cfg_name = COMMANDS[name]
  module = import_module(f"mjlab_psm.scripts.{module_name}")
  return getattr(module, cfg_name), module.run


def summary(cfg: type) -> str:
  """The first paragraph of a config's docstring, on one line."""
  return " ".join((cfg.__doc__ or "").split("\n\n")[0].split())


def usage(group: str = "") -> str:
  """The command list of `mjlab-psm --help`, or of one group (`data --help`)."""
  prog = " ".join(["mjlab-psm", group]).strip()
  names = [n for n in COMMANDS if not group or n.split()[0] == group]
  labels = [n.removeprefix(f"{group} ") for n in names]
  lines = [f"usage: {prog} COMMAND [OPTIONS]", "", "commands:"]
  width = max(map(len, labels)) + 4
  for name, label in zip(names, labels, strict=True):
    lines.append(
      textwrap.fill(
        summary(command(name)[0]),
        USAGE_COLUMNS,
        initial_indent=f"  {label:<{width - 2}}",
        subsequent_indent=" " * width,
      )
    )
  lines.append(f"\nRun '{prog} COMMAND --help' for its options.")
  return "\n".join(lines)


def _fail(message: object) -> None:
  print(f"error: {message}", file=sys.stderr)
  sys.exit(1)


def main(argv: list[str] | None = None) -> None:
  argv = sys.argv[1:] if argv is None else argv
  for name in COMMANDS:
    words = name.split()
    if argv[: len(words)] == words:
      cfg, run = command(name)
      try:
        # Configs check themselves as tyro builds them (e.g. `RenderCfg`).
        args = tyro.cli(
          cfg,
          args=argv[len(words) :],
          prog=f"mjlab-psm {name}",
          description=summary(cfg),
        )
        with torchscript_notices_hidden():
          run(args)
      except (FileNotFoundError, ValueError) as e:
        _fail(e)
      return
  groups = {name.split()[0] for name in COMMANDS if " " in name}
  help_asked = any(a in ("-h", "--help") for a in argv[:2])
  if argv and argv[0] in groups and (len(argv) == 1 or help_asked):
    print(usage(argv[0]), file=sys.stdout if help_asked else sys.stderr)
    sys.exit(0 if help_asked else 2)
  asked = not argv or argv[0] in ("-h", "--help")
  if not asked:
    given = " ".join(argv[:2] if argv[0] in groups else argv[:1])
    print(f"error: unknown command {given!r}\n", file=sys.stderr)
  print(usage(), file=sys.stdout if asked else sys.stderr)
  sys.exit(0 if asked else 2)


if __name__ == "__main__":
  os.environ.setdefault("MJLAB_WARP_QUIET", "1")
  main()

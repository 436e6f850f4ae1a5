"""`mjlab train|play|list-envs ...`: one command in front of mjlab's own scripts.

mjlab 1.6 installs separate `train`, `play` and `list-envs` scripts; this
forwards `mjlab <script> ARGS` to the same function with the same arguments,
so `mjlab train G1-Velocity-PSM` works once mjlab-psm is installed.
"""

from __future__ import annotations

import importlib
import sys

SCRIPTS = {
  "train": "mjlab.scripts.train",
  "play": "mjlab.scripts.play",
  "list-envs": "mjlab.scripts.list_envs",
}


def main(argv: list[str] | None = None) -> None:
  argv = sys.argv[1:] if argv is None else argv
  if not argv or argv[0] in ("-h", "--help") or argv[0] not in SCRIPTS:
    print("usage: mjlab {train,play,list-envs} [ARGS...]")
    print("Forwards to mjlab's own scripts; e.g. `mjlab train G1-Velocity-PSM`.")
    sys.exit(0 if not argv or argv[0] in ("-h", "--help") else 2)
  name, rest = argv[0], argv[1:]
  module = importlib.import_module(SCRIPTS[name])
  sys.argv = [f"mjlab {name}", *rest]
  module.main()


if __name__ == "__main__":
  main()

"""Import order never breaks task registration; the predictor stays standalone.

mjlab imports the packages registered under `mjlab.tasks` when it first loads,
so whichever of our modules is imported first, mjlab may re-enter our package
half-way; it must still register the tasks (mjlab only prints a warning).
"""

import os
import subprocess
import sys

import pytest

FIRST_IMPORTS = [
  "mjlab",
  "mjlab_psm.motion",
  "mjlab_psm.features",
  "mjlab_psm.style",
  "mjlab_psm.style.state",
  "mjlab_psm.tasks.tracking.mdp",
  "mjlab_psm.eval",
  "mjlab_psm.eval.run",
  "mjlab_psm.eval.render",
  "mjlab_psm.cli",
]
ENV = {**os.environ, "CUDA_VISIBLE_DEVICES": "", "MJLAB_WARP_QUIET": "1"}


@pytest.mark.parametrize("module", FIRST_IMPORTS)
def test_tasks_register_whatever_is_imported_first(module):
  code = (
    f"import {module}\n"
    "from mjlab.tasks.registry import list_tasks\n"
    "print(sorted(t for t in list_tasks() if t.startswith('G1-')))"
  )
  out = subprocess.run(
    [sys.executable, "-c", code], env=ENV, capture_output=True, text=True
  )
  assert out.returncode == 0, out.stderr[-2000:]
  assert "Failed to load task package" not in out.stderr, out.stderr[-2000:]
  tasks = (
    "['G1-Tracking', 'G1-Tracking-FullBody', 'G1-Velocity-PSM', 'G1-Velocity-Vanilla']"
  )
  assert tasks in out.stdout


def test_predictor_imports_no_mjlab():
  code = "import sys, mjlab_psm.predictor; assert 'mjlab' not in sys.modules, 'mjlab imported'"
  out = subprocess.run(
    [sys.executable, "-c", code], env=ENV, capture_output=True, text=True
  )
  assert out.returncode == 0, out.stderr[-2000:]


def test_the_cli_and_its_commands_import_no_mjlab():
  """`--help` and the input checks answer before mjlab's slow import."""
  code = (
    "import sys, mjlab_psm.cli\n"
    "from mjlab_psm.cli import COMMANDS, command\n"
    "for name in COMMANDS: command(name)\n"
    "assert 'mjlab' not in sys.modules, 'mjlab imported'"
  )
  out = subprocess.run(
    [sys.executable, "-c", code], env=ENV, capture_output=True, text=True
  )
  assert out.returncode == 0, out.stderr[-2000:]

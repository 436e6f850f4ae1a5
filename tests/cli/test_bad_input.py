"""Bad input ends every command in one line, `error: ...`, naming the flag or the
file, with no traceback, before mjlab is imported (so before any env is built)
and before anything is written."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from mjlab_psm.robots import G1

RUN = """
import sys
from mjlab_psm.cli import main
try:
  main(sys.argv[1:])
finally:
  print("mjlab imported" if "mjlab" in sys.modules else "mjlab not imported")
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
  root = tmp_path_factory.mktemp("inputs")
  text = root / "notes.pt"
  text.write_text("not a checkpoint\n")
  clips = root / "clips"
  clips.mkdir()
  row = ",".join(["0"] * (7 + len(G1.joint_names)))
  (clips / "walk.csv").write_text(row + "\n" + row + "\n")
  garbage = root / "garbage.csv"
  garbage.write_text("hello\nworld,foo\n")
  narrow = root / "narrow.csv"
  narrow.write_text("0.1,0.2\n0.3,0.4\n")
  return {
    "text": text,
    "clips": clips,
    "garbage": garbage,
    "narrow": narrow,
    "out": root / "out",
    "missing": root / "missing",
  }


def _run(*args: str) -> subprocess.CompletedProcess:
  env = {**os.environ, "CUDA_VISIBLE_DEVICES": "", "MJLAB_WARP_QUIET": "1"}
  return subprocess.run(
    [sys.executable, "-c", RUN, *args],
    env=env,
    capture_output=True,
    text=True,
    timeout=300,
  )


CASES = {
  "export a text file": (
    "export --checkpoint {text} --out {out}/p.onnx",
    "--checkpoint {text}: not a torch checkpoint",
  ),
  "resume from a text file": (
    "train --resume-from {text} --log-root {out}",
    "--resume-from {text}: not a torch checkpoint",
  ),
  "fork from a text file": (
    "train --fork-from {text} --log-root {out}",
    "--fork-from {text}: not a torch checkpoint",
  ),
  "eval a text file": (
    "eval --policy a={text} --clips {clips} --out {out}",
    "--policy a={text}: not a torch checkpoint",
  ),
  "reward-balance a text file": (
    "reward-balance --policy {text} --clips {clips} --out {out}/b.json",
    "--policy {text}: not a torch checkpoint",
  ),
  "render a text file": (
    "render --policy a={text} --clips {clips} --out {out}",
    "--policy a={text}: not a torch checkpoint",
  ),
  "sim2sim a checkpoint": (
    "sim2sim --policy {text} --out {out}",
    "--policy {text}: not an .onnx file",
  ),
  "no envs": ("train --num-envs 0 --log-root {out}", "--num-envs 0: must be >= 1"),
  "negative envs": (
    "train --num-envs -4 --log-root {out}",
    "--num-envs -4: must be >= 1",
  ),
  "negative iterations": (
    "train --iterations -1 --log-root {out}",
    "--iterations -1: must be >= 1",
  ),
  "a garbage csv": (
    "data build --clips {garbage} --out {out}/w.npz",
    "{garbage}: not a clip: a LAFAN1-G1 CSV has 36 columns (root xyz, quat xyzw, "
    "29 joints)",
  ),
  "a csv of two columns": (
    "data build --clips {narrow} --out {out}/w.npz",
    "{narrow}: not a clip: a LAFAN1-G1 CSV has 36 columns",
  ),
  "a missing motion file": (
    "train --task G1-Tracking --motion-file {missing}.csv --log-root {out}",
    "--motion-file {missing}.csv: no such file or directory",
  ),
  "missing clips to build from": (
    "data build --clips {missing} --out {out}/w.npz",
    "--clips {missing}: no such file or directory",
  ),
  "missing clips to clear": (
    "data clear-contacts --clips {missing} --out {out}",
    "--clips {missing}: no such file or directory",
  ),
  "missing clips to evaluate on": (
    "eval --policy a=zero --clips {missing} --out {out}",
    "--clips {missing}: no such file or directory",
  ),
  "missing clips to balance": (
    "reward-balance --clips {missing} --out {out}/b.json",
    "--clips {missing}: no such file or directory",
  ),
  "missing clips to render": (
    "render --policy a=zero --clips {missing} --out {out}",
    "--clips {missing}: no such file or directory",
  ),
  "missing predictor data": (
    "predictor train --data {missing}.npz --out {out}",
    "--data {missing}.npz: no such windows file",
  ),
  "missing clips to score a predictor on": (
    "predictor eval --clips {missing}",
    "--clips {missing}: no such windows file",
  ),
  "missing windows to fit a posture head on": (
    "predictor posture --data {missing} --out {out}/p.pt",
    "--data {missing}: no such windows file",
  ),
  "a predictor that is a text file": (
    "train --predictor {text} --log-root {out}",
    "{text}: not a readable predictor file",
  ),
  "an odd panel width": (
    "render --policy a=zero --clips {clips} --out {out} --width 33",
    "panel size 33x480",
  ),
  "no replicas": (
    "eval --policy a=zero --clips {clips} --out {out} --seeds 0",
    "--seeds 0: must be >= 1",
  ),
  "goals of a text file": (
    "goals --metrics {text} --pair psm:vanilla",
    "--metrics {text}: not a metrics.json of `mjlab-psm eval`",
  ),
  "goals of a missing file": (
    "goals --metrics {missing}.json --pair psm:vanilla",
    "--metrics {missing}.json: no such file",
  ),
  "goals of half a pair": (
    "goals --metrics {missing}.json --pair psm",
    "--pair 'psm': expected PSM:VANILLA",
  ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_is_refused_in_one_line(case, files):
  args, message = (s.format(**files) for s in CASES[case])
  out = _run(*args.split())
  assert out.returncode == 1, out.stderr[-2000:]
  assert out.stderr.startswith(f"error: {message}"), out.stderr[-2000:]
  assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
  assert out.stdout.splitlines()[-1] == "mjlab not imported"
  assert not files["out"].exists()

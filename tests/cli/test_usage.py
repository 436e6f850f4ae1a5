"""`mjlab-psm --help` lists every command with its summary, wrapped; `--device`."""

from dataclasses import fields

import pytest

from mjlab_psm.cli import COMMANDS, USAGE_COLUMNS, main


def test_usage_lists_each_command_beside_its_summary(capsys):
  with pytest.raises(SystemExit) as exit_info:
    main(["--help"])
  assert exit_info.value.code == 0
  text = capsys.readouterr().out
  assert max(map(len, text.splitlines())) <= USAGE_COLUMNS
  rows = text.split("commands:\n")[1].split("\n\n")[0].splitlines()
  width = max(map(len, COMMANDS)) + 4
  for name, (cfg, _) in COMMANDS.items():
    (first,) = [i for i, row in enumerate(rows) if row[:width].strip() == name]
    last = first + 1
    while last < len(rows) and not rows[last][:width].strip():
      last += 1  # a wrapped summary's continuation lines
    summary = " ".join(cfg.__doc__.split("\n\n")[0].split())
    assert " ".join(row[width:] for row in rows[first:last]) == summary


def test_unknown_command_prints_usage_and_fails(capsys):
  with pytest.raises(SystemExit) as exit_info:
    main(["nope"])
  assert exit_info.value.code == 2
  err = capsys.readouterr().err
  assert "unknown command 'nope'" in err and "data clear-contacts" in err
  with pytest.raises(SystemExit):
    main(["data", "nope", "--clips", "x"])
  assert "unknown command 'data nope'" in capsys.readouterr().err


def test_cuda_without_a_gpu_is_refused_before_anything_is_written(capsys, tmp_path):
  """conftest hides the GPUs: every `--device cuda` says so in one line, and
  neither runs on the CPU nor leaves an output behind."""
  clips, out = str(tmp_path / "clips"), tmp_path / "out"
  commands = {
    "train": ["--log-root", str(out)],
    "predictor train": ["--data", clips, "--out", str(out)],
    "eval": ["--policy", "a=zero", "--clips", clips, "--out", str(out)],
    "reward-balance": ["--clips", clips, "--out", str(out / "b.json")],
    "render": ["--policy", "a=zero", "--clips", clips, "--out", str(out)],
  }
  with_device = [
    n for n, (cfg, _) in COMMANDS.items() if "device" in {f.name for f in fields(cfg)}
  ]
  assert sorted(commands) == sorted(with_device)
  for name, args in commands.items():
    with pytest.raises(SystemExit) as exit_info:
      main([*name.split(), *args, "--device", "cuda"])
    assert exit_info.value.code == 1
    err = capsys.readouterr().err
    assert (
      err == "error: --device cuda: torch sees no CUDA GPU here; use --device cpu\n"
    )
    assert not out.exists(), name


def test_old_flag_names_still_parse():
  """Renamed for consistency across commands; the old spellings stay aliases."""
  import tyro

  from mjlab_psm.cli import PredictorEval, PredictorTrain

  old = tyro.cli(PredictorEval, args=["--clips", "c", "--names", "a", "b"])
  new = tyro.cli(PredictorEval, args=["--clips", "c", "--clip-names", "a", "b"])
  assert old.clip_names == new.clip_names == ("a", "b")
  args = ["--data", "d", "--out", "o", "--resume"]
  assert tyro.cli(PredictorTrain, args=[*args, "ck.pt"]).resume_from.name == "ck.pt"

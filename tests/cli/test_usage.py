"""`mjlab-psm --help` lists every command with its summary, wrapped; `--device`."""

from dataclasses import fields

import pytest

from mjlab_psm.cli import COMMANDS, USAGE_COLUMNS, command, main, summary


def _rows(text: str) -> list[str]:
  return text.split("commands:\n")[1].split("\n\n")[0].splitlines()


def test_usage_lists_each_command_beside_its_summary(capsys):
  with pytest.raises(SystemExit) as exit_info:
    main(["--help"])
  assert exit_info.value.code == 0
  text = capsys.readouterr().out
  assert max(map(len, text.splitlines())) <= USAGE_COLUMNS
  rows = _rows(text)
  width = max(map(len, COMMANDS)) + 4
  for name in COMMANDS:
    (first,) = [i for i, row in enumerate(rows) if row[:width].strip() == name]
    last = first + 1
    while last < len(rows) and not rows[last][:width].strip():
      last += 1  # a wrapped summary's continuation lines
    wanted = summary(command(name)[0])
    assert " ".join(row[width:] for row in rows[first:last]) == wanted


@pytest.mark.parametrize("group", ["data", "predictor"])
def test_a_group_lists_its_subcommands(group, capsys):
  with pytest.raises(SystemExit) as exit_info:
    main([group, "--help"])
  assert exit_info.value.code == 0
  rows = _rows(capsys.readouterr().out)
  listed = [row.split()[0] for row in rows if not row.startswith("   ")]
  assert listed == [n.split()[1] for n in COMMANDS if n.split()[0] == group]
  with pytest.raises(SystemExit) as exit_info:
    main([group])
  assert exit_info.value.code == 2
  assert "commands:" in capsys.readouterr().err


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
    n for n in COMMANDS if "device" in {f.name for f in fields(command(n)[0])}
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

  from mjlab_psm.scripts.predictor_eval import PredictorEval
  from mjlab_psm.scripts.predictor_train import PredictorTrain

  old = tyro.cli(PredictorEval, args=["--clips", "c", "--names", "a", "b"])
  new = tyro.cli(PredictorEval, args=["--clips", "c", "--clip-names", "a", "b"])
  assert old.clip_names == new.clip_names == ("a", "b")
  args = ["--data", "d", "--out", "o", "--resume"]
  assert tyro.cli(PredictorTrain, args=[*args, "ck.pt"]).resume_from.name == "ck.pt"


def test_nested_configs_keep_the_flat_flags():
  """`eval` and `render` nest the library's configs (`ProtocolCfg`,
  `RenderCfg`) under the flags they always had."""
  import tyro

  from mjlab_psm.scripts.eval import Eval
  from mjlab_psm.scripts.render import Render

  base = ["--policy", "a=zero", "--clips", "c", "--out", "o"]
  args = tyro.cli(Eval, args=[*base, "--seeds", "3", "--envelope", "small"])
  assert (args.protocol.seeds, args.protocol.envelope) == (3, "small")
  args = tyro.cli(Render, args=[*base, "--width", "96", "--gif"])
  assert (args.render.width, args.render.gif) == (96, True)

"""`mjlab train` where torch sees no CUDA device (conftest hides the GPUs)."""

import pytest

from mjlab_psm.mjlab_cli import gpu_ids_given, main, train_args

TASK = ["G1-Velocity-PSM", "--env.scene.num-envs", "8"]


def test_train_runs_on_the_cpu_without_cuda(capsys):
  assert train_args(TASK, cuda=False) == [*TASK, "--gpu-ids", "None"]
  assert capsys.readouterr().out == (
    "mjlab train: torch sees no CUDA device; training on the CPU\n"
  )
  assert train_args(TASK, cuda=True) == TASK
  on_cpu = [*TASK, "--gpu-ids", "None"]
  assert train_args(on_cpu, cuda=False) == on_cpu


def test_gpus_asked_for_without_cuda_are_refused_in_one_line():
  for given in (["--gpu-ids", "0", "1"], ["--gpu-ids=0"], ["--gpu_ids", "all"]):
    with pytest.raises(SystemExit) as exit_info:
      main(["train", *TASK, *given])
    message = str(exit_info.value.code)
    assert message.startswith("error: --gpu-ids ") and "no CUDA device" in message
    assert "\n" not in message
  with_gpu = [*TASK, "--gpu-ids", "0"]
  assert train_args(with_gpu, cuda=True) == with_gpu


def test_gpu_ids_are_read_in_each_spelling():
  assert gpu_ids_given(["T", "--gpu-ids", "0", "1", "--x", "y"]) == ["0", "1"]
  assert gpu_ids_given(["T", "--gpu-ids=all"]) == ["all"]
  assert gpu_ids_given(["T", "--gpu_ids", "None"]) == ["None"]
  assert gpu_ids_given(["T", "--x", "0"]) is None

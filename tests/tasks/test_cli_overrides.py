"""PSM's hyper-parameters are overridable from mjlab's train CLI (tyro)."""

import mjlab
import pytest
import tyro
from mjlab.scripts.train import TrainConfig


def test_style_weights_sigmas_curriculum_and_predictor_from_the_cli():
  args = tyro.cli(
    TrainConfig,
    default=TrainConfig.from_task("G1-Velocity-PSM"),
    config=mjlab.TYRO_FLAGS,
    args=[
      "--env.rewards.style_upper_body.weight", "2.0",
      "--env.rewards.style_step_length.params.sigma", "0.2",
      "--env.curriculum.style.params.upper_iters", "(100, 200)",
      "--env.commands.psm.predictor-path", "my_predictor.pt",
      "--env.commands.psm.compile", "True",
      "--env.commands.psm.predictor-dtype", "float16",
      "--env.commands.psm.cuda-graph", "True",
    ],
  )  # fmt: skip
  env = args.env
  assert env.rewards["style_upper_body"].weight == 2.0
  assert env.rewards["style_step_length"].params["sigma"] == 0.2
  assert tuple(env.curriculum["style"].params["upper_iters"]) == (100, 200)
  assert env.commands["psm"].predictor_path == "my_predictor.pt"
  assert env.commands["psm"].compile is True
  assert env.commands["psm"].predictor_dtype == "float16"
  assert env.commands["psm"].cuda_graph is True


def test_reward_weight_flag_of_the_train_command():
  from mjlab_psm.scripts.train import Train, train_config
  from mjlab_psm.style.config import PsmStyleCfg

  args = tyro.cli(
    Train, args=["--reward-weight", "style_step_length", "1.0", "pose", "0.2"]
  )
  env = train_config(args).env
  assert env.rewards["style_step_length"].weight == 1.0
  assert env.rewards["pose"].weight == 0.2
  # The others as configured.
  assert env.rewards["style_step_width"].weight == PsmStyleCfg().gait_weight
  vanilla = Train(task="G1-Velocity-Vanilla", reward_weight={"style_step_length": 1.0})
  with pytest.raises(ValueError, match="no reward term"):
    train_config(vanilla)


@pytest.mark.parametrize("task", ["G1-Velocity-PSM", "G1-Tracking"])
def test_a_curriculum_on_another_iteration_length_is_refused(task):
  """Thresholds are in PPO iterations: the runner refuses an env whose
  curriculum converts them with another step count, and the flag the error
  names fixes it."""
  from mjlab_psm.tasks.velocity.rl import check_curriculum_clock

  def parse(*extra):
    return tyro.cli(
      TrainConfig,
      default=TrainConfig.from_task(task),
      config=mjlab.TYRO_FLAGS,
      args=["--agent.num-steps-per-env", "48", *extra],
    )

  args = parse()
  with pytest.raises(ValueError, match="counts 24 env steps") as err:
    check_curriculum_clock(args.env, args.agent.num_steps_per_env)
  fix = str(err.value).split("set ")[-1].split()
  args = parse(*fix)
  check_curriculum_clock(args.env, args.agent.num_steps_per_env)
  steps = [t.params.get("steps_per_iteration") for t in args.env.curriculum.values()]
  assert 48 in steps

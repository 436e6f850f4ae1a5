"""The tracking tasks' runner."""

from __future__ import annotations

from rsl_rl.env import VecEnv

from mjlab_psm.tasks.velocity.rl import SavesWhenStopped


class TrackingOnPolicyRunner(SavesWhenStopped):
  """The velocity tasks' runner (checkpoints, ONNX, no W&B needed), taking the
  `registry_name` mjlab's train script passes to every tracking task.

  mjlab's tracking runner uses that name only to mark the W&B motion artifact
  as used by the run; the script itself downloads the motion, so it is dropped.
  """

  def __init__(
    self,
    env: VecEnv,
    train_cfg: dict,
    log_dir: str | None = None,
    device: str = "cpu",
    registry_name: str | None = None,
  ):
    del registry_name
    super().__init__(env, train_cfg, log_dir, device)

"""One control step of PSM's buffers, as pure functions (so they may be compiled).

`advance` turns the pose and the buffers before a step into the new history,
measurement, contact window and command cues; the predictor is queried on
those (by `StyleState`, never compiled); `finish_step` checks its output and
scores the last forecast. `match_now` is the gait match the rewards read.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import NamedTuple

import torch

from mjlab_psm.constants import CONTROL_FPS, HISTORY_LEN
from mjlab_psm.features.command import command_cues, constant_twist
from mjlab_psm.features.frames import yaw_frame_twist
from mjlab_psm.features.gait import ContactRule, foot_contact
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.vectors import history_step, target_step


class FeatureUpdate(NamedTuple):
  """A step's new features, before the predictor query (`advance`): history,
  measurement, contact window and command cues, named as in `StyleBuffers`."""

  history: torch.Tensor
  measured: torch.Tensor
  contacts: torch.Tensor
  cues: torch.Tensor


class ForecastUpdate(NamedTuple):
  """The checked forecast and the last one's score, after the predictor query
  (`finish_step`)."""

  steps: torch.Tensor
  """Steps recorded after this one."""
  forecast: torch.Tensor
  forecast_valid: torch.Tensor
  error_row: torch.Tensor
  """(N, 9) upper-body RMSE and each gait descriptor's absolute error of the
  measurement against the last forecast (zero where not counted)."""
  error_seen: torch.Tensor
  """(N,) 1 where the error row counts."""
  nonfinite: torch.Tensor
  """() forecasts discarded as not finite."""


@dataclass
class StepFunctions:
  """The step functions bound to a layout and contact rule, compiled or not.

  Static shapes: compiled code runs on the all-env batch only. Each function
  is compiled on its own, not through a shared `partial` (dynamo would see
  one frame, recompiled per function with dynamic shapes).
  """

  advance: Callable[..., FeatureUpdate]
  measure: Callable[..., tuple[torch.Tensor, torch.Tensor]]
  match: Callable[..., tuple[torch.Tensor, torch.Tensor]]
  finish: Callable[..., ForecastUpdate]

  @staticmethod
  def bind(layout: FeatureLayout, rule: ContactRule, compile: bool) -> StepFunctions:
    return StepFunctions(
      advance=partial(compiled(advance, compile), layout, rule),
      measure=partial(compiled(measure_now, compile), layout, rule),
      match=partial(compiled(match_now, compile), layout, rule),
      finish=partial(compiled(finish_step, compile), layout.num_upper),
    )


def compiled(fn: Callable, enabled: bool = True) -> Callable:
  """`fn` through `torch.compile` (the all-env batch's static shapes) if
  `enabled`, else `fn` itself."""
  return torch.compile(fn, dynamic=False) if enabled else fn


def measure_now(
  layout: FeatureLayout,
  rule: ContactRule,
  pose: BodyPose,
  contacts: torch.Tensor,
  prev_foot_pos: torch.Tensor,
  steps: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
  """(target vector, contact window ending now) of `pose` (`PoseReads`).

  `contacts`, `prev_foot_pos` and `steps` are the state before this step; at
  a sequence's first step (steps 0) the foot counts as not moving.
  """
  foot = pose.foot_pos_w
  prev = torch.where((steps == 0)[:, None, None], foot, prev_foot_pos)
  contact = foot_contact(torch.stack([prev, foot], dim=1), CONTROL_FPS, rule)[:, -1]
  window = torch.cat([contacts[:, 1:], contact[:, None]], dim=1)
  # Double-support share of the recorded part of the window.
  double = (window[..., 0] & window[..., 1]).float().sum(-1)
  duty = double / torch.clamp(steps + 1, max=window.shape[1])
  return target_step(layout, pose, duty), window


def match_now(
  layout: FeatureLayout,
  rule: ContactRule,
  measure_args: tuple,
  target: torch.Tensor,
  valid: torch.Tensor,
  sigma: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
  """(gait kernels (N, 25), NaN count) of a pose against `target`.

  `measure_now(layout, rule, *measure_args)` (one tuple, so that the two share
  one signature), then exp(-((b - target) / sigma)^2) per column,
  zero where `valid` (N,) is False or the error is NaN; the count covers the
  columns with a finite sigma (those a reward reads).
  """
  err = measure_now(layout, rule, *measure_args)[0] - target
  nan = torch.isnan(err)
  kernel = torch.exp(-(err / sigma).square())
  rewards = torch.where(valid[:, None] & ~nan, kernel, 0.0)
  return rewards, (nan & torch.isfinite(sigma)).sum()


def advance(
  layout: FeatureLayout,
  rule: ContactRule,
  pose: BodyPose,
  lin_vel_w: torch.Tensor,
  ang_vel_w: torch.Tensor,
  cmd: torch.Tensor,
  history: torch.Tensor,
  contacts: torch.Tensor,
  prev_foot_pos: torch.Tensor,
  steps: torch.Tensor,
) -> tuple[torch.Tensor, ...]:
  """One control step of the buffers before the predictor query.

  A pure function of `pose`, the root velocity, the twist command
  (N, 3) and the state before the step, so that it may be compiled.
  """
  twist = yaw_frame_twist(pose.root_quat, lin_vel_w, ang_vel_w)
  step = history_step(layout, pose, twist)
  history = torch.cat([history[:, 1:], step[:, None]], dim=1)
  measured, window = measure_now(layout, rule, pose, contacts, prev_foot_pos, steps)
  cues = command_cues(constant_twist(cmd), 1.0 / CONTROL_FPS)
  return FeatureUpdate(history, measured, window, cues)


def finish_step(
  num_upper: int,
  measured: torch.Tensor,
  target: torch.Tensor,
  valid: torch.Tensor,
  steps: torch.Tensor,
  out: torch.Tensor,
  history: torch.Tensor,
  cues: torch.Tensor,
) -> tuple[torch.Tensor, ...]:
  """What follows the predictor query `out` (any float dtype) on `history`
  and `cues`.

  The error row is the upper-body RMSE and each gait descriptor's absolute
  error of `measured` against the last forecast `target`, zero (and not
  counted) where that was not `valid` or the error is not finite. The
  forecast is zero, and not valid, where the query's input or output is not
  finite, or before 25 steps of history exist.
  """
  steps = steps + 1
  err = measured - target
  rmse = err[:, :num_upper].square().mean(-1, keepdim=True).sqrt()
  row = torch.cat([rmse, err[:, num_upper:].abs()], dim=-1)
  # x * 0 is 0 exactly where x is finite: one product and one sum check all.
  # A NaN measurement drops its env from this step's error means, so that a
  # logged error never turns NaN until the env resets.
  seen = valid & ((row * 0).sum(-1) == 0)
  row = torch.where(seen[:, None], row, 0.0)
  out = out.float()
  both = torch.cat([out.flatten(1), history.flatten(1), cues], dim=-1)
  finite = (both * 0).sum(-1) == 0
  forecast_valid = finite & (steps >= HISTORY_LEN)
  # Zero, not the forecast of a zero-padded history: the critic may read it.
  forecast = torch.where(forecast_valid[:, None, None], out, 0.0)
  return ForecastUpdate(
    steps, forecast, forecast_valid, row, seen.float(), (~finite).sum()
  )

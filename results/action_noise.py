"""What PPO's action noise is paid: each reward term's rate on a policy's
nominal trials of the held-out windows with its mean actions and with actions
sampled from its Gaussian (the checkpoint's std), as training's rollouts are.

A term that pays more under noise than without it is in the convex tail of
its kernel, exp(-(e / sigma)^2) past |e| = sigma / sqrt(2), and rewards the
policy's std; one that pays less rewards moving its mean (results/README.md,
"What training's action noise costs").

  python results/action_noise.py ../shared/data/lafan1_g1_walk \
    N=results/policies/in_progress/psm_next_1500.pt ... [--json OUT] \
    [--reward-weight TERM W ...] [--std-of CHECKPOINT] [--seed S]

`--std-of` samples every policy at that checkpoint's std instead of its own,
so that two gaits are priced under the same noise.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
import torch

from mjlab_psm.eval import PolicySpec
from mjlab_psm.eval.balance import balance_windows, policy_rates
from mjlab_psm.scripts.eval import HELD_OUT

TASK = "G1-Velocity-PSM"
SHOWN = (
  "style_step_period",
  "style_stride",
  "style_upper_body",
  "style_arm_swing",
  "track_linear_velocity",
  "track_angular_velocity",
  "track_turn_rate",
)
"""Terms printed (the JSON has them all)."""


def rates(spec: PolicySpec, schedules, weights, stochastic: bool, seed: int) -> dict:
  """{term: rate per second} over the windows the policy did not fall in."""
  r = policy_rates(
    spec, schedules, reward_weights=weights, stochastic=stochastic, seed=seed
  )
  kept = r.rates[~r.fell]
  return {
    "fell": int(r.fell.sum()),
    "rates": {t: float(np.nanmean(kept[:, j])) for j, t in enumerate(r.terms)},
  }


def trained_std(path: Path) -> torch.Tensor:
  ckpt = torch.load(path, map_location="cpu", weights_only=False)
  return ckpt["actor_state_dict"]["distribution.std_param"]


def with_std(path: Path, std: torch.Tensor, folder: Path) -> Path:
  """A copy of checkpoint `path` whose actions are sampled at `std`."""
  ckpt = torch.load(path, map_location="cpu", weights_only=False)
  ckpt["actor_state_dict"]["distribution.std_param"] = std.clone()
  out = folder / path.name
  torch.save(ckpt, out)
  return out


def main() -> None:
  p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
  p.add_argument("clips", type=Path)
  p.add_argument("policies", nargs="+", help="NAME=CHECKPOINT.pt of G1-Velocity-PSM")
  p.add_argument("--json", type=Path)
  p.add_argument("--reward-weight", nargs=2, action="append", default=[])
  p.add_argument("--std-of", type=Path, help="sample every policy at this one's std")
  p.add_argument("--seed", type=int, default=0, help="of the sampled actions")
  args = p.parse_args()
  with tempfile.TemporaryDirectory() as folder:
    price(args, Path(folder))


def price(args: argparse.Namespace, folder: Path) -> None:
  """Every policy both ways; `folder` holds the copies at `--std-of`'s std."""
  fixed = None if args.std_of is None else trained_std(args.std_of)
  weights = {t: float(w) for t, w in args.reward_weight}
  _, schedules = balance_windows(args.clips, HELD_OUT, 10.0, None)
  out = {
    "task": TASK,
    "reward_weights": weights,
    "windows": len(schedules),
    "seed": args.seed,
  }
  for arg in args.policies:
    name, path = arg.split("=", 1)
    spec = PolicySpec.parse(f"{name}={TASK}:{path}")
    std = trained_std(spec.path) if fixed is None else fixed
    mean = rates(spec, schedules, weights, False, args.seed)
    if fixed is not None:
      spec = PolicySpec(name, TASK, with_std(spec.path, fixed, folder))
    noisy = rates(spec, schedules, weights, True, args.seed)
    out[name] = {
      "checkpoint": path,
      "std_of": str(args.std_of or path),
      "std_legs": float(std[:12].mean()),
      "std_all": float(std.mean()),
      "mean_actions": mean,
      "sampled_actions": noisy,
    }
    print(
      f"\n{name}: std {std.mean():.3f} (legs {std[:12].mean():.3f}), falls "
      f"{mean['fell']} / {noisy['fell']} of {len(schedules)}"
    )
    print(f"{'term':24s} {'mean':>8s} {'sampled':>8s} {'noise pays':>10s}")
    for t in SHOWN:
      if t in mean["rates"]:
        a, b = mean["rates"][t], noisy["rates"][t]
        print(f"{t:24s} {a:8.3f} {b:8.3f} {b - a:+10.3f}")
    a, b = (sum(x["rates"].values()) for x in (mean, noisy))
    print(f"{'total':24s} {a:8.3f} {b:8.3f} {b - a:+10.3f}")
  if args.json:
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
  main()

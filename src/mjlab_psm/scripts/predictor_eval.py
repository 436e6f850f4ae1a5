"""`mjlab-psm predictor eval`: a predictor against mean-pose and linear baselines."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import tyro

from mjlab_psm.inputs import check_windows_or_clips


@dataclass
class PredictorEval:
  """Evaluate a predictor on clips against mean-pose and linear baselines."""

  clips: Path
  """Directory of clips, one .csv clip or an .npz of windows to evaluate on."""
  clip_names: Annotated[
    tuple[str, ...],
    tyro.conf.arg(aliases=("--names",), help_behavior_hint="(default: none)"),
  ] = ()
  """Only these clips (file stems) of --clips, as in `eval --clip-names`; empty: all, the predictor's training clips included, which flatters the figures: name the held-out ones."""
  predictor: Path | None = None
  """Predictor file (`predictor train`'s predictor.pt); default: the bundled one."""
  train_data: Path | None = None
  """Where the linear baseline is fitted: windows .npz, or a clips directory (only the predictor's training clips in it are used); default: --clips."""
  json: Path | None = None
  """Write the results here as JSON."""
  card: Path | None = None
  """Append the results as a section to this model card (markdown)."""


def run(args: PredictorEval) -> None:
  check_windows_or_clips("--clips", args.clips)
  if args.train_data is not None:
    check_windows_or_clips("--train-data", args.train_data)
  from mjlab_psm.constants import bundled_predictor_path
  from mjlab_psm.predictor import evaluate_predictor, format_table, load_predictor

  loaded = load_predictor(args.predictor or bundled_predictor_path())
  from mjlab_psm.features.dataset import training_windows, windows_source

  train_source = args.train_data
  if train_source is None and args.clips.is_dir():
    train_source = args.clips
  train_data = None
  if train_source is not None:
    train_data = training_windows(train_source, loaded.metadata)
  results = evaluate_predictor(
    loaded, windows_source(args.clips, names=args.clip_names), train_data=train_data
  )
  print(format_table(results))
  if args.json:
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=2))
    print(f"wrote {args.json}")
  if args.card:
    from mjlab_psm.predictor.card import evaluation_section

    clips = list(args.clip_names) or [args.clips.name]
    with args.card.open("a") as f:
      f.write("\n" + evaluation_section(results, clips))
    print(f"appended the results to {args.card}")

"""`mjlab-psm predictor posture`: fit a predictor's posture head on several sources."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

from mjlab_psm.constants import PredictorFormat
from mjlab_psm.inputs import check_at_least, check_file, check_windows_or_clips
from mjlab_psm.scripts import EMPTY_BY_DEFAULT


@dataclass
class PredictorPosture:
  """Fit a predictor's posture head on raw windows of several sources; export it.

  The head forecasts a source's arm posture from its legs (`predictor/posture.py`); the network (the swing) is kept as it is."""

  data: Path
  """Raw windows (.npz from `data build` without --upper-highpass-s) or clips: a folder of source folders (docs/data.md); evaluation-only sources are left out."""
  out: Path
  """The predictor file to write; its model card (.md) goes beside it."""
  predictor: Path | None = None
  """The predictor whose network is kept; default: the bundled one."""
  exclude: Annotated[tuple[str, ...], EMPTY_BY_DEFAULT] = ()
  """Clip or source names to leave out when --data is a directory (held-out clips)."""
  ridge: float = 1.0
  """Ridge penalty, in units of the weighted mean squared error: larger keeps the posture nearer the balanced mean of the sources (`posture.fit_posture`)."""
  source_balance: float = 1.0
  """Weight of a window: (windows of its source)^-this; 1 weighs every source alike."""
  file_format: PredictorFormat = "torchscript"
  """The written file's format, as `predictor train --file-format`."""


def run(args: PredictorPosture) -> None:
  check_windows_or_clips("--data", args.data)
  if args.predictor is not None:
    check_file("--predictor", args.predictor)
  check_at_least("--source-balance", args.source_balance, 0.0)
  if args.ridge <= 0:
    raise ValueError(f"--ridge must be positive, got {args.ridge}")
  from mjlab_psm.constants import bundled_predictor_path
  from mjlab_psm.features.dataset import windows_source
  from mjlab_psm.predictor import export_predictor, load_dataset, load_predictor
  from mjlab_psm.predictor.card import write_model_card
  from mjlab_psm.predictor.loading import eager_model
  from mjlab_psm.predictor.posture import fit_posture

  loaded = load_predictor(args.predictor or bundled_predictor_path())
  ds = load_dataset(windows_source(args.data, exclude=args.exclude))
  left_out = [s for s in ds.present_sources if s in ds.evaluation_only]
  if left_out:
    ds = ds.select_sources(s for s in ds.present_sources if s not in left_out)
  model = eager_model(loaded)
  posture = fit_posture(model, ds, args.ridge, args.source_balance)
  posture["licences"] = {s: ds.source_licences.get(s, "") for s in posture["sources"]}
  posture["left_out_sources"] = left_out
  posture["network_from"] = str(args.predictor or bundled_predictor_path().name)
  metadata = {**loaded.metadata, "posture": posture}
  path = export_predictor(model, args.out, metadata, args.file_format)
  card = write_model_card(args.out.with_suffix(".md"), metadata)
  print(f"posture head fitted on {', '.join(posture['sources'])}")
  print(f"wrote {path} and {card}")

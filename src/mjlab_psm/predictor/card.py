"""Markdown model card written next to an exported predictor.

People choose and audit predictors from the card, so it restates what the
metadata records: data, schedule, validation metrics, date and code version.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mjlab_psm.constants import GAIT_UNITS


def model_card(metadata: Mapping[str, Any]) -> str:
  training = metadata.get("training", {})
  data = training.get("data", {})
  cfg = training.get("config", {})
  metrics = training.get("metrics")
  net = metadata.get("model_config", {})
  highpass = metadata.get("upper_highpass_s")
  lines = [
    f"# PSM motion predictor ({metadata['robot']})",
    "",
    f"- created: {metadata.get('created', '?')}",
    f"- code version: mjlab_psm {metadata['code_version']}, "
    f"file format {metadata['format_version']}",
    f"- features: {metadata['feature_version']}, {metadata['fps']:g} Hz, "
    f"history {metadata['history_len']} steps, horizon {metadata['horizon']} steps",
    "",
    "## Data",
    "",
    f"- source: {data.get('source', '?')}",
    *_sources(data),
    "- upper-body targets: "
    + (
      "raw joint angles"
      if highpass is None
      else f"swing only, mean pose + (angle - its centred {highpass:g} s moving "
      "average)"
    ),
    f"- training clips ({len(data.get('train_clips', []))}): "
    f"{', '.join(data.get('train_clips', [])) or '-'}",
    f"- validation clips (split by clip, never trained on): "
    f"{', '.join(data.get('val_clips', [])) or 'none'}",
    f"- windows: {data.get('train_windows', '?')} train, "
    f"{data.get('val_windows', 0)} validation",
    f"- minutes: {data.get('train_minutes', 0):.1f} train, "
    f"{data.get('val_minutes', 0):.1f} validation",
    "",
    "## Schedule",
    "",
    f"- updates: {training.get('final_step', '?')} (configured {cfg.get('updates', '?')}), "
    f"batch {cfg.get('batch_size', '?')}, Adam lr {cfg.get('lr', '?')}, "
    f"weight decay {cfg.get('weight_decay', '?')}, grad clip {cfg.get('grad_clip', '?')}",
    _selected(training),
    f"- lambda_body {cfg.get('lambda_body', '?')}, lambda_sym {cfg.get('lambda_sym_max', '?')} "
    f"(ramped over {cfg.get('sym_ramp_updates', '?')} updates), "
    f"input noise {cfg.get('input_noise_std', '?')}",
    f"- smoothness weights: waist {cfg.get('smooth_waist', '?')}, "
    f"foot {cfg.get('smooth_foot', '?')}, duty {cfg.get('smooth_duty', '?')}; "
    f"seed {cfg.get('seed', '?')}",
    f"- network: GRU {net.get('gru_hidden', '?')} x {net.get('gru_layers', '?')} "
    f"layer(s), MLP {list(net.get('mlp_hidden', []))}, centred history "
    f"{net.get('center_history', '?')}",
    "",
  ]
  lines += _calibration(metadata.get("calibration"), metadata["target_names"])
  lines += _posture(metadata.get("posture"))
  lines += _metrics(metrics, f"{training.get('metrics_split', '?')} split")
  if highpass is not None and metrics:
    lines += [
      "The upper-body figures above are against the swing-only targets it was "
      "trained on; `mjlab-psm predictor eval --clips DIR` scores raw joint angles.",
      "",
    ]
  return "\n".join(lines) + "\n"


def _posture(p: Mapping[str, Any] | None) -> list[str]:
  """The posture head's section (`posture.fit_posture`), where fitted."""
  if not p:
    return []
  lines = [
    "## Posture head",
    "",
    "The forecast's upper body is its swing plus a posture forecast from the "
    "window-mean lower-body history (`predictor/posture.py`): ridge "
    f"{p['ridge']:g}, windows weighted by (windows of their source)^-"
    f"{p['source_balance']:g}, fitted on raw windows of:",
    "",
  ]
  licences = p.get("licences", {})
  for name, s in p["sources"].items():
    lines.append(
      f"- `{name}`: {s['windows']} windows; licence: {licences.get(name) or 'not stated'}"
    )
  if p.get("left_out_sources"):
    lines.append(f"- left out (evaluation-only): {', '.join(p['left_out_sources'])}")
  return [*lines, ""]


def _sources(data: Mapping[str, Any]) -> list[str]:
  """One line per training source with its licence, and the left-out ones."""
  lines = [
    f"- trained on `{name}`: {len(s['train_clips'])} clips, {s['train_windows']} "
    f"windows; licence: {s['licence'] or 'not stated'}"
    for name, s in data.get("sources", {}).items()
  ]
  if data.get("left_out_sources"):
    lines.append(
      f"- left out (evaluation-only sources): {', '.join(data['left_out_sources'])}"
    )
  return lines


def _selected(training: Mapping[str, Any]) -> str:
  selected = training.get("selected")
  if selected is None or selected["rule"] == "last":
    return "- exported weights: the last update's"
  return (
    f"- exported weights: update {selected['step']}, the {selected['rule']} "
    f"({selected['val_loss']:.4f}, checked every {training['config']['select_every']} "
    "updates)"
  )


def write_model_card(path: str | Path, metadata: Mapping[str, Any]) -> Path:
  path = Path(path)
  path.write_text(model_card(metadata))
  return path


def evaluation_section(results: Mapping[str, Any], clips: list[str]) -> str:
  """Markdown for `evaluate_predictor` results on `clips`, to append to a card."""
  return "\n".join(_metrics(results, f"evaluation on {', '.join(clips)}")) + "\n"


def _calibration(c: Mapping[str, Any] | None, names: list[str]) -> list[str]:
  if not c:
    return ["## Calibration", "", "none: the forecast is the network's output", ""]
  lines = [
    "## Calibration",
    "",
    f"forecast = {c['toward']} + a * (network output - {c['toward']}), a per "
    f"channel (shared by mirror pairs), fitted by least squares on "
    f"{', '.join(c['clips'])}.",
  ]
  before = c.get("uncalibrated_metrics")
  if before:
    lines.append(
      f"Upper-body RMSE there without calibration: "
      f"{before['upper_body_rmse']['predictor']:.4f} rad (the metrics below "
      "are calibrated on the same clips, so they flatter it)."
    )
  lines += ["", "| channel | a |", "|---|---|"]
  scale = c["output_scale"]
  lines += [f"| {n} | {a:.3f} |" for n, a in zip(names, scale, strict=True)]
  return lines + [""]


def _metrics(m: Mapping[str, Any] | None, split: str) -> list[str]:
  if not m:
    return ["## Metrics", "", "not recorded"]
  base = m["baselines"]
  linear = base.get("linear")
  lines = [
    f"## Metrics ({split}, {m['windows']} windows)",
    "",
    "| | predictor | mean pose | linear |",
    "|---|---|---|---|",
    f"| upper-body RMSE (rad) | {_num(m['upper_body_rmse']['predictor'])} "
    f"| {_num(base['mean_pose']['upper_body_rmse'])} "
    f"| {_num(linear and linear['upper_body_rmse'])} |",
  ]
  for name, err in m["gait_error"].items():
    lines.append(
      f"| {name} ({GAIT_UNITS.get(name, '?')}) | {_num(err)} "
      f"| {_num(base['mean_pose']['gait_error'][name])} "
      f"| {_num(linear and linear['gait_error'][name])} |"
    )
  lines += _swing(m)
  lines += [
    "",
    f"Symmetry error (mean L2 of f(mirror x) - mirror f(x), raw units): "
    f"{m['symmetry_error']:.4f}",
    "",
    "| upper-body joint | RMSE (rad) | swing error (rad) | zero swing (rad) |",
    "|---|---|---|---|",
  ]
  swing = m.get("swing_error") or {}
  sp, zero = swing.get("predictor") or {}, swing.get("zero_swing") or {}
  lines += [
    f"| {n} | {_num(e)} | {_num(sp.get('per_joint', {}).get(n))} "
    f"| {_num(zero.get('per_joint', {}).get(n))} |"
    for n, e in m["upper_body_rmse"]["per_joint"].items()
  ]
  sources = m.get("sources", {})
  if len(sources) > 1:
    lines += ["", *_per_source(sources)]
  return lines


def _swing(m: Mapping[str, Any]) -> list[str]:
  """Rows of the posture-free figures (`posture_free`), where recorded."""
  swing = m.get("swing_error")
  if not swing:
    return []
  lin = swing["linear"]
  lines = [
    f"| swing error (rad; baseline: zero swing) | {_num(swing['predictor']['upper_body'])} "
    f"| {_num(swing['zero_swing']['upper_body'])} | {_num(lin and lin['upper_body'])} |",
  ]
  for key, v in m.get("arm_swing", {}).items():
    unit = "deg" if "phase" in key else "rad"
    lines.append(
      f"| {key} ({unit}; clip: {_num(v['clip'], 1 if unit == 'deg' else 4)}) "
      f"| {_num(v['predictor'], 1 if unit == 'deg' else 4)} | - "
      f"| {_num(v.get('linear'), 1 if unit == 'deg' else 4)} |"
    )
  return lines


def _per_source(sources: Mapping[str, Any]) -> list[str]:
  """One row per source: upper-body RMSE and swing error against their
  baselines, step length, arm swing of forecast and clip."""
  lines = [
    "Per source (predictor / mean pose / linear; swing: predictor / zero swing "
    "/ linear; arm swing and phase: predictor / clip):",
    "",
    "| source | windows | upper-body RMSE (rad) | swing error (rad) "
    "| step_length (m) | shoulder swing L (rad) | arm-leg phase L (deg) |",
    "|---|---|---|---|---|---|---|",
  ]
  for name, s in sources.items():
    base, swing, arm = s["baselines"], s["swing_error"], s["arm_swing"]
    lin, slin = base["linear"], swing["linear"]
    lines.append(
      f"| {name} | {s['windows']} "
      f"| {_num(s['upper_body_rmse']['predictor'])} / "
      f"{_num(base['mean_pose']['upper_body_rmse'])} / "
      f"{_num(lin and lin['upper_body_rmse'])} "
      f"| {_num(swing['predictor']['upper_body'])} / "
      f"{_num(swing['zero_swing']['upper_body'])} / {_num(slin and slin['upper_body'])} "
      f"| {_num(s['gait_error']['step_length'])} / "
      f"{_num(base['mean_pose']['gait_error']['step_length'])} / "
      f"{_num(lin and lin['gait_error']['step_length'])} "
      f"| {_num(arm['shoulder_swing_left']['predictor'])} / "
      f"{_num(arm['shoulder_swing_left']['clip'])} "
      f"| {_num(arm['arm_leg_phase_left']['predictor'], 1)} / "
      f"{_num(arm['arm_leg_phase_left']['clip'], 1)} |"
    )
  return lines


def _num(x: float | None, digits: int = 4) -> str:
  return "-" if x is None or x != x else f"{x:.{digits}f}"

"""How often the retargeted clips put the G1's body through itself.

Each clip's walking frames are written into G1-Velocity-PSM's robot
(`ClipReplay`) and MuJoCo's collision detection runs on that pose (on the
CPU, with the task's own model: its collision geoms and filters); the table
gives the share of frames where two of the robot's bodies interpenetrate
(contact distance < 0; MuJoCo also lists pairs within their margin) and the
body pairs doing so most often. A clip pose in contact is one that
r_loco's `self_collisions` term charges, and the simulator pushes apart, so a
policy cannot reproduce it: it bounds how close any policy's upper body can
get to the clip.

  python results/clip_self_contacts.py ../shared/data/lafan1_g1_walk --every 5
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import mujoco

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.env import EvalEnv
from mjlab_psm.eval.replay import ClipReplay
from mjlab_psm.motion import WalkingFilterCfg, load_clips
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import located_walking_segments
from mjlab_psm.robots import G1


def self_contacts(env: EvalEnv, clip, every: int) -> tuple[int, int, Counter]:
  """(frames checked, frames in self-contact, penetrations per body pair)."""
  mj = env.env
  model = mj.sim.mj_model
  data = mujoco.MjData(model)
  robot_bodies = {
    i for i in range(model.nbody) if model.body(i).name.startswith("robot/")
  }
  frames, touching, pairs = 0, 0, Counter()
  for _, seg in located_walking_segments(
    resample(clip, CONTROL_FPS), WalkingFilterCfg(), G1
  ):
    replay = ClipReplay(mj, seg, G1)
    for t in range(0, seg.num_frames, every):
      replay.write(t)
      data.qpos[:] = mj.sim.data.qpos.numpy()[0]
      mujoco.mj_forward(model, data)
      found = False
      for c in data.contact[: data.ncon]:
        bodies = (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2])
        if c.dist < 0 and all(b in robot_bodies for b in bodies):
          names = sorted(model.body(b).name.removeprefix("robot/") for b in bodies)
          pairs[" - ".join(names)] += 1
          found = True
      frames += 1
      touching += found
  return frames, touching, pairs


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--every", type=int, default=5, help="check every n-th frame")
  args = ap.parse_args()

  env = EvalEnv("G1-Velocity-PSM", 1, "cpu", 0)
  try:
    env.env.reset()
    print("| clip | frames checked | bodies interpenetrating | most frequent pairs |")
    print("| --- | --- | --- | --- |")
    for clip in load_clips(args.clips):
      frames, touching, pairs = self_contacts(env, clip, args.every)
      top = ", ".join(f"{p} ({n})" for p, n in pairs.most_common(3))
      share = 100 * touching / max(frames, 1)
      print(f"| {clip.name} | {frames} | {touching} ({share:.0f} %) | {top} |")
  finally:
    env.close()


if __name__ == "__main__":
  main()

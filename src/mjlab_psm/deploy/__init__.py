"""The deploy check: an exported ONNX policy in plain MuJoCo (sim2sim).

`contract` reads what the ONNX metadata promises (joints, gains, default pose,
action scale, observation terms), `plant` builds the task's G1 scene in
MuJoCo's C engine with those gains, `observations` builds the actor's
observation from MjData term by term, `rollout` runs eval's trials through
`mj_step`, `run` measures them with eval's metrics, `report` writes them
beside `mjlab-psm eval`'s, `video` renders them. The CLI is `mjlab-psm
sim2sim` (`mjlab_psm.scripts.sim2sim`); docs/deploy.md is the contract for a
real robot. Submodules are imported by name: this package's own import stays
light, for the CLI's help.
"""

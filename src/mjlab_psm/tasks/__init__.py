"""mjlab task registration (loaded through the `mjlab.tasks` entry point).

Each task lives in its folder as mjlab's do: `<task>/mdp.py` its own terms,
`<task>/config/g1/` the G1 configs and their registration, `<task>/rl.py` its
runner. `export` and `fork` work on any task's checkpoints.
"""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


import mjlab_psm.tasks.tracking.config.g1  # noqa: F401
import mjlab_psm.tasks.velocity.config.g1  # noqa: F401

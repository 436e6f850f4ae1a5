"""PSM's evaluation protocol: schedules, rollouts, disturbances, metrics, report."""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001

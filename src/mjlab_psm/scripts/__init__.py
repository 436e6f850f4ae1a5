"""`mjlab-psm`'s commands, one module each, as mjlab keeps its scripts.

`scripts/<command>.py` holds a tyro config dataclass (its docstring is the
command's one-line description, each field's docstring one paragraph of help) and
`run(cfg) -> None`; `mjlab_psm.cli` maps command names to them. A module imports
nothing slow at the top (mjlab's import takes many seconds), so that `--help` and
the checks of `mjlab_psm.inputs` answer at once.
"""

import tyro

EMPTY_BY_DEFAULT = tyro.conf.arg(help_behavior_hint="(default: none)")
"""For a field whose default is empty (`()`, `{}`), which tyro would show as
"(default: )"."""

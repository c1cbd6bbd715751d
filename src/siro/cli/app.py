"""The ``siro`` command line: the typer app and its commands, one module each.

Every command is a plain function ``command`` in its module, registered here the same
way and wrapped by :func:`siro.cli.common.interruptible`, so Ctrl-C is one line and exit
code 130 everywhere. Angles are in degrees at this boundary and radians beneath. Bad
input exits with code 2 and one line naming the field, the value and the rule; nothing
is written in that case.
"""

from __future__ import annotations

import atexit
import gc

import typer

from siro.cli import animate, control, paper, params, plan, plot, render, simulate, sweep
from siro.cli.common import interruptible

app = typer.Typer(
    add_completion=False,
    # plain help text: rich markup would swallow "[default: ...]" and "[operation]"
    rich_markup_mode=None,
    no_args_is_help=True,
    help="siro: model, simulate and analyse SIRO, the suspended silo-cleaning robot.",
)

# At exit Python collects the whole heap before it frees the modules, and numba's objects
# alone are some 10^5: 0.15 s of a 20 s `siro simulate`. Frozen, they are skipped and
# their memory goes back with the process; an object left in a cycle then sees no
# finaliser, which an exit does not promise anyway (siro's files are closed by `with`).
atexit.register(gc.freeze)

for _module in (params, simulate, plot, paper, animate, render, sweep, plan, control):
    # the command's name is its module's: siro.cli.plan is `siro plan`
    app.command(_module.__name__.rpartition(".")[2], context_settings=getattr(_module, "CONTEXT_SETTINGS", None))(
        interruptible(_module.command))


if __name__ == "__main__":  # python -m siro.cli.app
    app()

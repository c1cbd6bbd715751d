"""Command groups registered on the ``siro`` typer app by :mod:`siro.cli`."""

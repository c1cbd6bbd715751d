"""The ``siro`` command line: :mod:`siro.cli.app` and one module per command."""

"""``python -m chuteline``: the ``chuteline`` command."""

from chuteline.cli import main

main()

"""``python -m hexagait``: the command line."""

from hexagait.cli import main

main()

"""``python -m pendula``: the command line."""

from pendula.cli import main

main()

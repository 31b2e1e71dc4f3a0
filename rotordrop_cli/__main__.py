"""``python -m rotordrop_cli``: the ``rotordrop`` command line."""

import sys

from rotordrop_cli.entry import main

sys.exit(main(prog_name="rotordrop"))

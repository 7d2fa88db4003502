"""``python -m simreg_drake``: the command line (:func:`simreg_drake.cli.main`)."""
import sys

from .cli import main

sys.exit(main())

"""``python -m simreg_drake``: the command line (:func:`simreg_drake.cli.main`)."""
import os
import sys

from .cli import main
from .cli.commands import EXIT_INTERRUPTED

code = main()
if code == EXIT_INTERRUPTED:
    # A KeyboardInterrupt that crossed code run by PyRun_String (pybind11's exec, while a Diagram is
    # built) leaves CPython's "unhandled KeyboardInterrupt" flag set, and `python -m` then ends by
    # SIGINT instead of with 130; the console script does not.  Exit with 130 without that check.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
sys.exit(code)

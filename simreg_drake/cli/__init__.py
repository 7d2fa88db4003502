"""The command line, ``simreg-drake`` (``python -m simreg_drake``): :func:`main`.

:mod:`~simreg_drake.cli.parser` parses; :mod:`~simreg_drake.cli.commands`
runs each command.  Exit codes: 0 done, 1 the robot fell, 2 bad input (a
message naming the option or field and its accepted range), 130 Ctrl-C.
"""

import os
import sys

from ..core.command import attach_option_values
from ..errors import SimregError
from .commands import COMMANDS, EXIT_INTERRUPTED
from .parser import build_parser


def main(argv=None) -> int:
    # ``--goal -0.5,0``: joined into ``--goal=-0.5,0`` first, or argparse takes the value for an option.
    args = build_parser().parse_args(attach_option_values(sys.argv[1:] if argv is None else argv))
    try:
        return COMMANDS[args.command](args)
    except SimregError as e:
        print(f"simreg-drake: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("simreg-drake: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # stdout closed early (`simreg-drake config | head`): stop quietly, without the
        # "Exception ignored" message Python prints when it flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())

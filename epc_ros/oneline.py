"""Bad input reported as one line: ``PROG: error: ...`` on stderr and exit status 2, for the
offline tools (:mod:`epc_ros.cli.common`) and the nodes' start-up (:mod:`epc_ros.nodes.process`)
alike. No ROS import: the offline tools do not load rclpy."""

from __future__ import annotations

import sys

EXIT_USAGE = 2
"""Exit status for bad input (as argparse's usage errors)."""

MAX_MESSAGE = 1000
"""Longest message printed [characters] (an input may be quoted in its error)."""


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines, form feeds, U+2028...) one space,
    cut to MAX_MESSAGE characters."""
    line = " ".join(text[:2 * MAX_MESSAGE].split())
    return line if len(line) <= MAX_MESSAGE else line[:MAX_MESSAGE - 3] + "..."


def fail(prog: str, message: object) -> int:
    """Print ``prog: error: message`` (one line) on stderr and return exit status 2."""
    text = one_line(str(message)) or type(message).__name__
    print(f"{prog}: error: {text}", file=sys.stderr)
    return EXIT_USAGE

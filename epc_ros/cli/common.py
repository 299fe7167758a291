"""Shared pieces of the command-line tools: one-line errors with exit status 2."""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr, exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def fail(prog: str, message: object) -> int:
    """Print ``prog: error: message`` on stderr and return exit status 2."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    return 2

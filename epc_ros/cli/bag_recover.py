"""``epc-bag-recover BAG_DIR``: make a bag left by a killed recorder readable again.

Rebuilds, in place, the MCAP file of a bag whose writer died (SIGKILL, power loss) from
every message that reached the disk in a chunk whose CRC holds, and its metadata.yaml
(counts, the recorder's ``custom_data``); prints how many messages it kept. An intact bag is left unchanged (exit
0); a directory that is not a bag: one line on stderr, exit 2. The recovery itself writes
a new file and renames it (interrupted, run it again).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..io.bag_meta import BagError
from ..io.bag_recover import recover_bag
from ..oneline import fail
from .common import OneLineParser


def run(argv: list[str] | None = None) -> int:
    ap = OneLineParser(prog="epc-bag-recover", description=__doc__.splitlines()[0])
    ap.add_argument("bag", type=Path, metavar="BAG_DIR", help="rosbag2 bag directory (metadata.yaml + .mcap)")
    args = ap.parse_args(argv)
    try:
        result = recover_bag(args.bag)
    except (BagError, OSError) as exc:
        return fail("epc-bag-recover", exc)
    print(result)
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()

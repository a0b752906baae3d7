"""The bed a profile's runs drive through when drag.tiles asks for a larger footprint: the built
periodic bed repeated nx x ny in x and y (dragcore.bedfile.tile; the same packing, so a footprint
knob, not another realisation of the bed).

    python -m analysis.tilebed SRC DST NX NY
"""
import os
import sys

from dragcore.bedfile import BedFileError, tile_file


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 4:
        sys.exit("usage: python -m analysis.tilebed SRC DST NX NY")
    src, dst = argv[0], argv[1]
    try:
        nx, ny = int(argv[2]), int(argv[3])
        tile_file(src, dst + ".part", nx, ny)
    except (ValueError, BedFileError, OSError) as e:
        sys.exit(f"error: cannot tile {src!r} {argv[2]} x {argv[3]}: {e}")
    os.replace(dst + ".part", dst)      # make's target appears complete or not at all
    print(f"[bed] {dst}: {src} tiled {nx} x {ny}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

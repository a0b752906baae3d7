"""analysis.tilebed: the runs' bed when a profile sets drag.tiles (the built bed repeated)."""
import pytest

from analysis import tilebed
from dragcore.bedfile import read_bed, write_bed


def test_a_tiled_bed_repeats_every_sphere_in_the_larger_cell(tmp_path):
    src, dst = str(tmp_path / "bed.txt"), str(tmp_path / "tiled" / "bed.txt")
    write_bed(src, (1.0, 2.0, 0.0, 3.0), [(0.25, 0.5, 1.0, 0.1, 0), (0.75, 1.5, 2.0, 0.1, 1)])
    assert tilebed.main([src, dst, "2", "3"]) == 0
    cell, spheres = read_bed(dst)
    assert cell == (2.0, 6.0, 0.0, 3.0) and len(spheres) == 12
    assert sorted({(x, y) for x, y, *_ in spheres})[:3] == [(0.25, 0.5), (0.25, 2.5), (0.25, 4.5)]
    assert sum(f for *_, f in spheres) == 6                  # the fixed flags go with their spheres


@pytest.mark.parametrize("args", [["2", "0"], ["2", "x"]])
def test_bad_tile_counts_are_refused_and_nothing_is_written(tmp_path, args):
    src, dst = str(tmp_path / "bed.txt"), str(tmp_path / "tiled.txt")
    write_bed(src, (1.0, 2.0, 0.0, 3.0), [(0.25, 0.5, 1.0, 0.1, 0)])
    with pytest.raises(SystemExit) as e:
        tilebed.main([src, dst] + args)
    assert "cannot tile" in str(e.value) and not (tmp_path / "tiled.txt").exists() and not (tmp_path / "tiled.txt.part").exists()

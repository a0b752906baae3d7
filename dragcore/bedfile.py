"""The solver-neutral bed file (stdlib only: read by YADE, LIGGGHTS deck generation and analysis).

Format, plain text, SI units:

    # intruder-drag bed file, version 1
    # profile <name>
    cell <Lx> <Ly> <z_bottom> <z_top>      periodic in x and y; the bed spans z_bottom..z_top
    columns x y z radius fixed
    <x> <y> <z> <r> <0|1>                  one line per sphere, x in [0, Lx), y in [0, Ly)
    ...
    end <count> <sha1 of the sphere lines>

Floats are written with repr(), so a write/read round trip is exact. A file
without a matching `end` line (truncated, edited) is refused by read_bed().
write_bed() writes to a temporary name, reads it back, then renames.
"""
import hashlib
import math
import os

VERSION = 1


class BedFileError(ValueError):
    """A bed file that is missing, truncated or malformed."""


# the code that builds a bed (the Makefile's bed rule depends on these files): a kept bed is used
# only by the code that built it, compared by code_fingerprint
BED_CODE = ("yade_scripts/bed.py", "yade_scripts/common.py", "dragcore/bedfile.py")


def code_fingerprint(texts):
    """sha1 (10 hex) of Python sources as code: each parsed, its docstrings dropped, its AST dumped,
    so that comments, docstrings and layout do not count and every statement does."""
    import ast
    h = hashlib.sha1()
    for text in texts:
        tree = ast.parse(text)
        for node in ast.walk(tree):
            body = getattr(node, "body", None)
            if (isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and body
                    and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                node.body = body[1:] or [ast.Pass()]
        h.update(ast.dump(tree).encode())
    return h.hexdigest()[:10]


def bed_code_fingerprint(root):
    """The fingerprint of the bed code (BED_CODE) in the checkout at root."""
    texts = []
    for rel in BED_CODE:
        with open(os.path.join(root, rel)) as fh:
            texts.append(fh.read())
    return code_fingerprint(texts)


def sphere_count(phi, volume, d_p, halfwidth):
    """Spheres that fill `volume` at solid fraction phi, diameters uniform in d_p [1 - w, 1 + w]
    (<d^3> = d_p^3 (1 + w^2)): the pour's count and the config's estimate, one formula."""
    return int(round(phi * volume / (math.pi / 6 * d_p ** 3 * (1 + halfwidth * halfwidth))))


def _lines(spheres):
    return ["%r %r %r %r %d" % (float(x), float(y), float(z), float(r), int(bool(f))) for x, y, z, r, f in spheres]


def write_bed(path, cell, spheres, profile="?"):
    """cell = (Lx, Ly, z_bottom, z_top); spheres = iterable of (x, y, z, r, fixed)."""
    body = _lines(spheres)
    digest = hashlib.sha1("\n".join(body).encode()).hexdigest()
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(f"# intruder-drag bed file, version {VERSION}\n# profile {profile}\n")
        fh.write("cell %r %r %r %r\n" % tuple(float(c) for c in cell))
        fh.write("columns x y z radius fixed\n")
        fh.write("\n".join(body) + "\n")
        fh.write(f"end {len(body)} {digest}\n")
    read_bed(tmp)  # refuse to publish a file we cannot read back
    os.replace(tmp, path)


def read_cell(path):
    """(Lx, Ly, z_bottom, z_top) from a bed file's header alone (the spheres not read nor checked)."""
    with open(path) as fh:
        head = [fh.readline() for _ in range(3)]
    if not (head[0].startswith("# intruder-drag bed file") and head[2].startswith("cell ")):
        raise BedFileError(f"bed file {path!r} has no header with a cell line")
    return tuple(float(v) for v in head[2].split()[1:5])


def read_bed(path):
    """Return (cell, spheres) with spheres a list of (x, y, z, r, fixed)."""
    if not os.path.isfile(path):
        raise BedFileError(f"bed file {path!r} does not exist (build it with `make bed`)")
    with open(path) as fh:
        lines = fh.read().splitlines()
    try:
        head = [l for l in lines[:4]]
        if not head[0].startswith("# intruder-drag bed file"):
            raise BedFileError("missing header line")
        cell = tuple(float(v) for v in head[2].split()[1:5])
        if not head[2].startswith("cell") or len(cell) != 4 or head[3].split() != ["columns", "x", "y", "z", "radius", "fixed"]:
            raise BedFileError("malformed cell/columns lines")
        end = lines[-1].split()
        if len(end) != 3 or end[0] != "end":
            raise BedFileError("no 'end' line: the file is truncated")
        body = lines[4:-1]
        if int(end[1]) != len(body):
            raise BedFileError(f"'end' says {end[1]} spheres, the file holds {len(body)}")
        if hashlib.sha1("\n".join(body).encode()).hexdigest() != end[2]:
            raise BedFileError("checksum mismatch: the sphere lines were altered")
        spheres = []
        for l in body:
            x, y, z, r, f = l.split()
            spheres.append((float(x), float(y), float(z), float(r), f == "1"))
    except BedFileError as e:
        raise BedFileError(f"bed file {path!r} is not valid: {e}") from None
    except (IndexError, ValueError) as e:
        raise BedFileError(f"bed file {path!r} is not valid: {e}") from None
    Lx, Ly, z0, z1 = cell
    if not (Lx > 0 and Ly > 0 and z1 > z0):
        raise BedFileError(f"bed file {path!r}: bad cell {cell}")
    return cell, spheres


def tile(cell, spheres, nx, ny):
    """The bed repeated nx times along x and ny times along y: (cell, spheres) of a periodic bed
    nx*Lx by ny*Ly. Every contact across the old periodic boundary is a contact between tiles,
    so the tiled bed is in the same equilibrium (a bed with period Lx, Ly inside a larger cell:
    for benchmarks and the box study, never a substitute for an independently built bed)."""
    if not (isinstance(nx, int) and isinstance(ny, int) and nx >= 1 and ny >= 1):
        raise ValueError(f"tile counts {nx!r}, {ny!r}: allowed integers >= 1")
    Lx, Ly, z0, z1 = cell
    out = [(x + i * Lx, y + j * Ly, z, r, f) for j in range(ny) for i in range(nx) for x, y, z, r, f in spheres]
    return (nx * Lx, ny * Ly, z0, z1), out


def tile_file(src, dst, nx, ny):
    """Bed file dst = bed file src tiled nx by ny (tile()), written as write_bed() writes."""
    cell, spheres = tile(*read_bed(src), nx, ny)
    os.makedirs(os.path.dirname(dst) or ".", exist_ok=True)
    write_bed(dst, cell, spheres, profile=f"tiled {nx}x{ny} of {src}")
    return dst

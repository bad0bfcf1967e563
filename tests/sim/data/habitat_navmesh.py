#!/usr/bin/env python3
"""Writes a navmesh in habitat-sim's own .navmesh layout, for the tests (our code, not habitat's).

Input: a SmartWay navmesh cache (magic "SWNM", version, 13 build settings as doubles, tile size,
Detour tile). Output: the same Detour tile in the layout habitat-sim's PathFinder::saveNavMesh
writes (esp/nav/PathFinder.cpp), little-endian:
  {int32 magic 'MSET', int32 version, int32 tile count, dtNavMeshParams (3 floats origin, float
   tile width, float tile height, int32 max tiles, int32 max polygons)}
  version 2 only: NavMeshSettings (13 floats, 3 bools, one byte of padding)
  per tile: {uint32 tile ref, int32 data size} and the tile's bytes.
The parameters and the tile ref are what dtNavMesh::init(data, ...) derives for one tile (habitat's
build path), so the file is what habitat-sim would have saved for this tile.

  habitat_navmesh.py SRC.navmesh OUT.navmesh [--version 1|2] [--tiles N] [--trailing N]
--tiles and --trailing write malformed files (a tile count other than 1, bytes after the tile).
"""
import argparse
import struct

SET_MAGIC = ord("M") << 24 | ord("S") << 16 | ord("E") << 8 | ord("T")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("out")
    ap.add_argument("--version", type=int, default=1)
    ap.add_argument("--tiles", type=int, default=1)
    ap.add_argument("--trailing", type=int, default=0)
    a = ap.parse_args()

    raw = open(a.src, "rb").read()
    assert raw[:4] == b"SWNM", "not a SmartWay navmesh cache"
    nfields = struct.unpack_from("<I", raw, 8)[0]
    settings = struct.unpack_from("<%dd" % nfields, raw, 12)
    at = 12 + 8 * nfields
    size = struct.unpack_from("<I", raw, at)[0]
    tile = raw[at + 4:at + 4 + size]
    assert len(tile) == size

    # dtMeshHeader: 5 ints, userId, 9 ints (polyCount first), 3 floats, bmin, bmax, bvQuantFactor.
    poly_count = struct.unpack_from("<i", tile, 24)[0]
    bmin = struct.unpack_from("<3f", tile, 72)
    bmax = struct.unpack_from("<3f", tile, 84)
    # dtNavMesh::init for one tile: 1 tile, poly bits = log2(next power of two of polyCount),
    # salt 1, so the tile's ref is 1 << poly bits.
    poly_bits = (poly_count - 1).bit_length()
    tile_ref = 1 << poly_bits

    out = struct.pack("<iii", SET_MAGIC, a.version, a.tiles)
    out += struct.pack("<3fffii", bmin[0], bmin[1], bmin[2], bmax[0] - bmin[0],
                       bmax[2] - bmin[2], 1, poly_count)
    if a.version == 2:
        out += struct.pack("<13f3?x", *settings, True, True, True)
    out += struct.pack("<Ii", tile_ref, size) + tile
    out += b"\0" * a.trailing
    open(a.out, "wb").write(out)


if __name__ == "__main__":
    main()

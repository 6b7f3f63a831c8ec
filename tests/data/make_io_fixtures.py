#!/usr/bin/env python3
"""Writes the I/O test fixtures (tests/data/ply/, tests/data/hostile/) and the fuzz seed corpus
(fuzz/corpus/<reader>/). Independent of rgnf's writers: binary PLY and STL are packed here with
struct, so the readers are tested against files that rgnf did not write. Re-run after editing;
the outputs are committed (all tiny).

    /usr/bin/python3 tests/data/make_io_fixtures.py
"""
import os
import struct
import shutil

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PLY_DIR = os.path.join(HERE, "ply")
HOSTILE_DIR = os.path.join(HERE, "hostile")
CORPUS_DIR = os.path.join(ROOT, "fuzz", "corpus")

# A unit cube: 8 vertices, 6 quads (outward), as every PLY fixture stores it. Coordinates are exact
# in float32 so every property type holds them exactly.
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_V = [(x * 2.5 - 1.25, y * 0.5 + 0.125, z * -3.0) for x, y, z in CUBE_V]
CUBE_Q = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
# (z is mirrored, so flip the winding to keep the quads outward)
CUBE_Q = [tuple(reversed(q)) for q in CUBE_Q]

PLY_TYPES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
             "float": "f", "double": "d"}


def ply_file(encoding, elements, comment="rgnf test fixture"):
    """elements: list of (name, props, records); props: list of (name, type) or (name, ('list', ct, it));
    records: list of tuples (lists given as python lists)."""
    head = ["ply", "format %s 1.0" % encoding, "comment " + comment, "obj_info written by make_io_fixtures.py"]
    for name, props, records in elements:
        head.append("element %s %d" % (name, len(records)))
        for pname, ptype in props:
            if isinstance(ptype, tuple):
                head.append("property list %s %s %s" % (ptype[1], ptype[2], pname))
            else:
                head.append("property %s %s" % (ptype, pname))
    head.append("end_header")
    out = ("\n".join(head) + "\n").encode()
    end = "<" if encoding == "binary_little_endian" else ">"
    for name, props, records in elements:
        for rec in records:
            if encoding == "ascii":
                vals = []
                for (pname, ptype), v in zip(props, rec):
                    if isinstance(ptype, tuple):
                        vals.append(str(len(v)))
                        vals.extend(str(i) for i in v)
                    else:
                        vals.append(repr(float(v)) if ptype in ("float", "double") else str(int(v)))
                out += (" ".join(vals) + "\n").encode()
            else:
                for (pname, ptype), v in zip(props, rec):
                    if isinstance(ptype, tuple):
                        out += struct.pack(end + PLY_TYPES[ptype[1]], len(v))
                        out += struct.pack(end + PLY_TYPES[ptype[2]] * len(v), *v)
                    else:
                        out += struct.pack(end + PLY_TYPES[ptype], v)
    return out


def cube_elements(index_name="vertex_indices", count_type="uchar", index_type="int"):
    vprops = [("x", "float"), ("nx", "float"), ("y", "double"), ("z", "float"), ("red", "uchar"),
              ("quality", "short")]
    vrecs = [(x, 0.5, y, z, 200, -7) for (x, y, z) in CUBE_V]
    # A skipped element with a list before the faces, and one after.
    mprops = [("name_chars", ("list", "uchar", "char")), ("shininess", "float")]
    mrecs = [([65, 66, 67], 0.25), ([], 1.0)]
    fprops = [("flags", "uchar"), (index_name, ("list", count_type, index_type)), ("weight", "double")]
    frecs = [(i, list(q), 0.5 * i) for i, q in enumerate(CUBE_Q)]
    eprops = [("vertex1", "int"), ("vertex2", "int")]
    erecs = [(0, 1), (2, 3)]
    return [("vertex", vprops, vrecs), ("material", mprops, mrecs), ("face", fprops, frecs), ("edge", eprops, erecs)]


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def stl_binary(tris, count=None, header=b"binary stl fixture"):
    out = header.ljust(80, b" ")[:80]
    out += struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0)
        for p in t:
            out += struct.pack("<3f", *p)
        out += b"\0\0"
    return out


def stl_ascii(tris, name="fixture"):
    s = "solid %s\n" % name
    for t in tris:
        s += "  facet normal 0 0 0\n    outer loop\n"
        for p in t:
            s += "      vertex %r %r %r\n" % tuple(float(c) for c in p)
        s += "    endloop\n  endfacet\n"
    return s + "endsolid %s\n" % name


def cube_triangles():
    tris = []
    for q in CUBE_Q:
        tris.append((CUBE_V[q[0]], CUBE_V[q[1]], CUBE_V[q[2]]))
        tris.append((CUBE_V[q[0]], CUBE_V[q[2]], CUBE_V[q[3]]))
    return tris


def main():
    # ---- well-formed PLY fixtures ----
    for enc, tag in (("ascii", "ascii"), ("binary_little_endian", "le"), ("binary_big_endian", "be")):
        write(os.path.join(PLY_DIR, "cube_%s.ply" % tag), ply_file(enc, cube_elements()))
    # vertex_index with other list types
    write(os.path.join(PLY_DIR, "cube_vertex_index_le.ply"),
          ply_file("binary_little_endian", cube_elements("vertex_index", "uint", "ushort")))
    write(os.path.join(PLY_DIR, "cube_vertex_index_be.ply"),
          ply_file("binary_big_endian", cube_elements("vertex_index", "ushort", "uint")))
    # Triangle strips: 0 1 2 3 | restart | 4 5 6, plus a stitch (repeated vertex) that is dropped.
    strip_v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1)]
    strips = [[0, 1, 2, 3, -1, 4, 5, 6, 6]]
    for enc, tag in (("ascii", "ascii"), ("binary_little_endian", "le")):
        write(os.path.join(PLY_DIR, "strips_%s.ply" % tag),
              ply_file(enc, [("vertex", [("x", "float"), ("y", "float"), ("z", "float")], strip_v),
                             ("tristrips", [("vertex_indices", ("list", "int", "int"))], [(s,) for s in strips])]))
    # Binary STL whose header starts with "solid" (common in the wild) and an ascii STL.
    write(os.path.join(PLY_DIR, "cube_solid_header.stl"), stl_binary(cube_triangles(), header=b"solid but binary"))
    write(os.path.join(PLY_DIR, "cube_ascii.stl"), stl_ascii(cube_triangles()))

    # ---- hostile corpus: (file name, content, expected message substring) ----
    tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    ply_ok_v = "0 0 0\n1 0 0\n0 1 0\n"
    face_prop = "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    le = "binary_little_endian"
    vxyz = [("x", "float"), ("y", "float"), ("z", "float")]
    tri_v = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    fl = [("vertex_indices", ("list", "uchar", "int"))]
    good_bin = ply_file(le, [("vertex", vxyz, tri_v), ("face", fl, [([0, 1, 2],)])])
    nan = float("nan")
    cases = [
        # OBJ
        ("obj_index_zero.obj", tri + "f 0 1 2\n", "line 4: face 0: vertex index 0 (OBJ indices start at 1)"),
        ("obj_index_out_of_range.obj", tri + "f 1 2 4\n", "line 4: face 0 references vertex 4, file has 3 vertices"),
        ("obj_forward_out_of_range.obj", tri + "f 1 2 9\nv 1 1 1\n", "line 4: face 0 references vertex 9, file has 4"),
        ("obj_relative_too_far.obj", tri + "f -1 -2 -4\n", "relative index -4 goes before the first vertex"),
        ("obj_nan.obj", "v nan 0 0\n" + tri + "f 1 2 3\n", "line 1: vertex 0 has a non-finite coordinate 'nan'"),
        ("obj_inf.obj", tri + "v 0 -inf 0\nf 1 2 3\n", "line 4: vertex 3 has a non-finite coordinate '-inf'"),
        ("obj_huge_exponent.obj", tri + "v 1e999 0 0\nf 1 2 3\n", "vertex 3 has a non-finite coordinate '1e999'"),
        ("obj_bad_number.obj", "v 0 0 abc\n", "line 1: vertex 0: bad coordinate 'abc'"),
        ("obj_trailing_garbage_number.obj", "v 0 0 1.5x\n", "bad coordinate '1.5x'"),
        ("obj_two_coords.obj", "v 0 0\n", "vertex 0 has 2 coordinates, expected 3"),
        ("obj_face_two_vertices.obj", tri + "f 1 2\n", "face 0 has 2 vertices, needs at least 3"),
        ("obj_bad_face_token.obj", tri + "f 1 2 x\n", "face 0: bad vertex index 'x'"),
        ("obj_bad_face_ref.obj", tri + "f 1/2/3x 2 3\n", "face 0: bad vertex reference '1/2/3x'"),
        ("obj_index_overflow.obj", tri + "f 1 2 99999999999999999999\n", "bad vertex index '99999999999999999999'"),
        ("obj_index_beyond_int32.obj", tri + "f 1 2 3000000000\n", "references vertex 3000000000, beyond 2^31-1"),
        ("obj_unknown_statement.obj", "ply\nformat ascii 1.0\n", "line 1: unknown statement 'ply'"),
        ("obj_nul_byte.obj", tri + "f 1 2 3\0\n", "face 0: bad vertex reference '3\\x00'"),
        ("obj_no_faces.obj", tri, "no faces (3 vertices)"),
        ("obj_only_comments.obj", "# nothing\n# here\n", "no faces (0 vertices)"),
        ("obj_binary_garbage.obj", bytes(range(256)) * 2, "unknown statement"),
        # PLY header
        ("ply_no_magic.ply", "plx\nformat ascii 1.0\nend_header\n", "line 1: not a PLY file"),
        ("ply_no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 0\n", "header has no 'end_header' line"),
        ("ply_no_format.ply", "ply\nelement vertex 0\nend_header\n", "header has no 'format' line"),
        ("ply_unknown_format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n",
         "line 2: unknown PLY format 'binary_middle_endian'"),
        ("ply_bad_version.ply", "ply\nformat ascii 2.0\nend_header\n", "unsupported PLY version '2.0'"),
        ("ply_unknown_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
         "line 4: unknown property type 'float128'"),
        ("ply_float_index.ply", ply_head + "element face 1\nproperty list uchar float vertex_indices\nend_header\n"
         + ply_ok_v + "3 0 1 2\n", "has item type float, not an integer type"),
        ("ply_float_count.ply", ply_head + "element face 1\nproperty list float int vertex_indices\nend_header\n",
         "list count type 'float' is not an integer type"),
        ("ply_huge_vertex_count.ply", "ply\nformat ascii 1.0\nelement vertex 1099511627776\nproperty float x\n"
         "property float y\nproperty float z\nend_header\n0 0 0\n",
         "line 3: vertex count 1099511627776 is more than 2^31-1"),
        ("ply_huge_count_ascii.ply", ply_head + "element face 1099511627776\nproperty list uchar int vertex_indices\n"
         "end_header\n" + ply_ok_v + "3 0 1 2\n",
         "line 13: element 'face' claims 1099511627776 records of at least 2 bytes, but only 8 bytes follow"),
        ("ply_huge_count_binary.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\n"
         "property float x\nproperty float y\nproperty float z\nend_header\n" + "\0" * 12,
         "vertex count 1099511627776 is more than 2^31-1"),
        ("ply_huge_skipped_count_binary.ply", good_bin.replace(b"end_header", b"element junk 1099511627776\nproperty double w\nend_header"),
         "element 'junk' claims 1099511627776 records of at least 8 bytes, but only 0 bytes follow"),
        ("ply_huge_face_count_binary.ply", good_bin.replace(b"element face 1", b"element face 4000000000"),
         "element 'face' claims 4000000000 records"),
        ("ply_count_overflow.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nend_header\n",
         "element 'vertex': bad count '99999999999999999999999'"),
        ("ply_negative_count.ply", "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", "bad count '-3'"),
        ("ply_missing_x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\n"
         "end_header\n0 0\n", "element 'vertex' has no property 'x'"),
        ("ply_x_is_list.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\n"
         "property float y\nproperty float z\nend_header\n", "vertex property 'x' is a list"),
        ("ply_face_no_indices.ply", ply_head + "element face 1\nproperty list uchar int corners\nend_header\n"
         + ply_ok_v + "3 0 1 2\n", "element 'face' has no 'vertex_indices' (or 'vertex_index') property"),
        ("ply_face_indices_not_list.ply", ply_head + "element face 1\nproperty int vertex_indices\nend_header\n",
         "property 'vertex_indices' of element 'face' is not a list"),
        ("ply_face_without_vertex.ply", "ply\nformat ascii 1.0\n" + face_prop + "3 0 1 2\n",
         "element 'face' but no 'vertex' element"),
        ("ply_property_before_element.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
         "line 3: 'property' before any 'element'"),
        ("ply_duplicate_element.ply", "ply\nformat ascii 1.0\nelement vertex 0\nelement vertex 0\nend_header\n",
         "second element named 'vertex'"),
        ("ply_duplicate_property.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
         "property float x\nend_header\n", "element 'vertex' has two properties named 'x'"),
        ("ply_header_garbage.ply", "ply\nformat ascii 1.0\nelephant 3\nend_header\n",
         "line 3: unknown header line 'elephant'"),
        ("ply_index_out_of_range_ascii.ply", ply_head + "element face 2\nproperty list uchar int vertex_indices\n"
         "end_header\n" + ply_ok_v + "3 0 1 2\n3 0 1 9\n", "line 14: face 1 references vertex 9, file has 3 vertices"),
        ("ply_index_out_of_range_binary.ply", ply_file(le, [("vertex", vxyz, tri_v), ("face", fl, [([0, 1, 2],), ([0, 1, 3],)])]),
         "face 1 references vertex 3, file has 3 vertices"),
        ("ply_negative_index_binary.ply", ply_file(le, [("vertex", vxyz, tri_v), ("face", fl, [([0, -1, 2],)])]),
         "face 0 references vertex -1, file has 3 vertices"),
        ("ply_truncated_binary.ply", good_bin[:-18], "element 'vertex' claims 3 records of at least 12 bytes, but only 31 bytes follow"),
        ("ply_truncated_list_binary.ply", good_bin[:-1], "list of 3 items does not fit in the 11 bytes left"),
        ("ply_huge_list_binary.ply", ply_file(le, [("vertex", vxyz, tri_v)]).replace(b"end_header\n", b"element face 1\nproperty list uint int vertex_indices\nend_header\n")
         + struct.pack("<12f", *([0.0] * 12))[:0] + struct.pack("<I", 4000000000) + struct.pack("<3i", 0, 1, 2),
         "list of 4000000000 items does not fit"),
        ("ply_huge_list_ascii.ply", ply_head + face_prop + ply_ok_v + "4000000000 0 1 2\n",
         "list of 4000000000 items does not fit"),
        ("ply_face_one_vertex.ply", ply_head + face_prop + ply_ok_v + "1 0\n", "face 0 has 1 vertices, needs at least 3"),
        ("ply_nan_binary.ply", ply_file(le, [("vertex", vxyz, [(0, 0, 0), (1, nan, 0), (0, 1, 0)]), ("face", fl, [([0, 1, 2],)])]),
         "vertex 1 has a non-finite coordinate"),
        ("ply_inf_double_be.ply", ply_file("binary_big_endian", [("vertex", [("x", "double"), ("y", "double"), ("z", "double")],
                                                                  [(0, 0, 0), (1, 0, 0), (0, 1, float("inf"))]), ("face", fl, [([0, 1, 2],)])]),
         "vertex 2 has a non-finite coordinate"),
        ("ply_nan_ascii.ply", ply_head + face_prop + "0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n",
         "line 11: vertex 1 has a non-finite coordinate 'NaN'"),
        ("ply_bad_token_ascii.ply", ply_head + face_prop + "0 0 0\n1 0x1 0\n0 1 0\n3 0 1 2\n",
         "line 11: vertex 1: bad coordinate '0x1'"),
        ("ply_bad_index_ascii.ply", ply_head + face_prop + ply_ok_v + "3 0 1 2.0\n", "face 0: bad vertex index '2.0'"),
        ("ply_bad_list_count_ascii.ply", ply_head + face_prop + ply_ok_v + "-3 0 1 2\n", "bad list count '-3'"),
        ("ply_truncated_ascii.ply", ply_head + face_prop + "0 0 0\n1 0 0\n0 1" + " " * 12, "unexpected end of file in element 'vertex' record 2"),
        ("ply_strip_bad_index.ply", ply_head + "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
         + ply_ok_v + "4 0 1 2 -2\n", "triangle strip 0 references vertex -2"),
        ("ply_no_faces.ply", ply_head + "end_header\n" + ply_ok_v, "no faces (3 vertices)"),
        ("ply_binary_garbage.ply", b"ply\n" + bytes(range(256)), "line 2: unknown header line '\\x00\\x01"),
        # OFF
        ("off_no_header.off", "garbage\n", "line 1: not an OFF file (no 'OFF' header, got 'garbage')"),
        ("off_4off.off", "4OFF\n1 0 0\n0 0 0 0\n", "OFF variant '4OFF' (not 3-dimensional) is not supported"),
        ("off_unknown_header.off", "XOFF\n", "unknown OFF header 'XOFF'"),
        ("off_binary.off", "OFF BINARY\n", "binary OFF is not supported"),
        ("off_huge_counts.off", "OFF\n1099511627776 1 0\n0 0 0\n",
         "header claims 1099511627776 vertices and 1 faces, but only 6 bytes follow"),
        ("off_negative_count.off", "OFF\n-3 1 0\n", "line 2: bad vertex count '-3'"),
        ("off_bad_count.off", "OFF\n3 x 0\n", "line 2: bad face count 'x'"),
        ("off_missing_counts.off", "OFF\n# only a comment\n", "missing vertex and face counts"),
        ("off_missing_faces.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" + " " * 20,
         "unexpected end of file: 1 of 2 faces"),
        ("off_index_out_of_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
         "line 6: face 0 references vertex 3, file has 3 vertices"),
        ("off_negative_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "face 0 references vertex -1"),
        ("off_face_two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n# padding\n", "face 0 has 2 vertices, needs at least 3"),
        ("off_face_huge_n.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000000 0 1 2\n",
         "face 0 claims 1000000000 vertices, more than the file holds"),
        ("off_face_missing_indices.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n# padding padding\n", "face 0 has 3 of its 4 vertex indices"),
        ("off_nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "line 4: vertex 1 has a non-finite coordinate 'nan'"),
        ("off_bad_coord.off", "OFF\n3 1 0\n0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n", "line 4: vertex 1: bad coordinate 'zero'"),
        ("off_two_coords.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n# padding\n", "line 4: vertex 1 has 2 coordinates, expected 3"),
        ("off_no_faces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no faces (3 vertices)"),
        ("off_binary_garbage.off", bytes(range(1, 256)), "not an OFF file"),
        # STL
        ("stl_too_short.stl", "abc", "not an STL file: 3 bytes, no 'solid' and too short for binary STL"),
        ("stl_binary_count_mismatch.stl", stl_binary(cube_triangles()[:1], count=1000),
         "binary STL header says 1000 facets (50084 bytes), but the file has 134 bytes"),
        ("stl_binary_huge_count.stl", stl_binary(cube_triangles()[:2], count=0xFFFFFFFF),
         "header says 4294967295 facets"),
        ("stl_binary_nan.stl", stl_binary([((0, 0, 0), (1, nan, 0), (0, 1, 0))]),
         "byte 112: facet 0 vertex 1 has a non-finite coordinate"),
        ("stl_binary_zero_facets.stl", stl_binary([]), "no faces (binary STL with 0 facets)"),
        ("stl_solid_header_truncated.stl", stl_binary(cube_triangles(), header=b"solid x")[:-10],
         "binary STL header says 12 facets"),
        ("stl_ascii_truncated.stl", stl_ascii(cube_triangles()[:1])[:60], "expected"),
        ("stl_ascii_bad_keyword.stl", "solid x\nfacet normal 0 0 0\nouter lop\n", "line 3: expected 'loop', got 'lop'"),
        ("stl_ascii_nan.stl", stl_ascii([((0, 0, 0), (1, 0, 0), (0, 1, 0))]).replace("1.0 0.0 0.0", "1.0 nan 0.0"),
         "facet 0 has a non-finite vertex coordinate 'nan'"),
        ("stl_ascii_four_vertices.stl", stl_ascii([((0, 0, 0), (1, 0, 0), (0, 1, 0))]).replace(
            "endloop", "vertex 1 1 0\n    endloop"), "facet 0 has more than 3 vertices"),
        ("stl_ascii_two_vertices.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
         "endloop\nendfacet\nendsolid x\n", "facet 0 has 2 vertices, expected 3"),
        ("stl_ascii_bad_number.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 zero\n",
         "line 4: facet 0: bad vertex coordinate 'zero'"),
        ("stl_ascii_no_facets.stl", "solid x\nendsolid x\n", "no faces (no facets)"),
        ("stl_ascii_garbage_after.stl", stl_ascii(cube_triangles()[:1]) + "hello\n", "expected 'solid', got 'hello'"),
        # Normals text (read with expected_faces = 3)
        ("normals_nan.txt", "0 0 1\n0 nan 1\n1 0 0\n", "line 2: normal 1 has a non-finite value 'nan'"),
        ("normals_two_values.txt", "0 0 1\n0 1\n1 0 0\n", "line 2: normal 1 has 2 values, expected 3"),
        ("normals_four_values.txt", "0 0 1 0\n", "line 1: normal 0: more than 3 values on the line"),
        ("normals_bad_token.txt", "0 0 1\n0 1 x\n", "line 2: normal 1: bad number 'x'"),
        ("normals_too_many.txt", "0 0 1\n0 1 0\n1 0 0\n1 1 1\n", "line 4: more than the 3 normals expected"),
        ("normals_too_few.txt", "# two only\n0 0 1\n\n0 1 0\n", "file has 2 normals, expected 3 (one per face)"),
        ("normals_binary_garbage.txt", bytes(range(256)), "bad number"),
        # Unknown format (read through read_mesh: unknown extension, content not recognised)
        ("unknown_format.xyz", "hello world\n", "unknown mesh format (extension '.xyz'"),
    ]
    if os.path.isdir(HOSTILE_DIR):
        shutil.rmtree(HOSTILE_DIR)
    os.makedirs(HOSTILE_DIR)
    names = set()
    with open(os.path.join(HOSTILE_DIR, "EXPECTED.txt"), "w") as ex:
        ex.write("# file<TAB>substring the error message must contain (tests/unit/test_io_hostile.cpp)\n")
        for name, content, expected in cases:
            assert name not in names, name
            names.add(name)
            write(os.path.join(HOSTILE_DIR, name), content)
            ex.write("%s\t%s\n" % (name, expected))

    # ---- fuzz seed corpus ----
    if os.path.isdir(CORPUS_DIR):
        shutil.rmtree(CORPUS_DIR)
    seeds = {"obj": [], "ply": [], "off": [], "stl": [], "normals": []}
    seeds["obj"] += [("tri.obj", tri + "f 1 2 3\n"),
                     ("features.obj", "# c\nmtllib a.mtl\no thing\nv 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 1 1 0\nv 0 1 0\n"
                      "vt 0 0\nvn 0 0 1\ng grp\ns 1\nusemtl m\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -2//1 -1//1\n"
                      "l 1 2\nf 1 2 \\\n 3\r\n"),
                     ("concave.obj", "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 0.5 0\nv 0 2 0\nf 1 2 3 4 5\n")]
    for f in sorted(os.listdir(PLY_DIR)):
        (seeds["ply"] if f.endswith(".ply") else seeds["stl"]).append((f, open(os.path.join(PLY_DIR, f), "rb").read()))
    seeds["off"] += [("tri.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                     ("quad_colors.off", "COFF\n# c\n4 1 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n1 1 0 1 0 0 1\n"
                      "0 1 0 1 0 0 1\n4 0 1 2 3 255 0 0\n"),
                     ("same_line.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")]
    seeds["stl"] += [("tri_bin.stl", stl_binary(cube_triangles()[:2])), ("tri_ascii.stl", stl_ascii(cube_triangles()[:2]))]
    seeds["normals"] += [("n.txt", "0 0 1\n0 1 0\n# c\n\n1 0 0\n"), ("exp.txt", "1e-300 -0 5e-324\n1.7976931348623157e308 0 0\n")]
    for name, content, _ in cases:
        ext = name.rsplit(".", 1)[-1]
        kind = {"obj": "obj", "ply": "ply", "off": "off", "stl": "stl", "txt": "normals"}.get(ext)
        if kind:
            seeds[kind].append((name, content))
    for kind, files in seeds.items():
        for name, content in files:
            write(os.path.join(CORPUS_DIR, kind, name), content)
    print("wrote %d hostile files, %d fuzz seeds" % (len(cases), sum(len(v) for v in seeds.values())))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Writes the small format-trap meshes of tests/data/mesh (run once; outputs are committed)."""
import struct

def w(name, data):
    mode = 'wb' if isinstance(data, bytes) else 'w'
    with open(name, mode) as f:
        f.write(data)

# Binary STL whose 80-byte header begins with "solid": a tetrahedron (4 triangles).
tet = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
tris = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
body = b''
for t in tris:
    body += struct.pack('<3f', 0, 0, 0)
    for i in t:
        body += struct.pack('<3f', *tet[i])
    body += b'\0\0'
w('binary_solid_header.stl', b'solid exported by a tool that lies'.ljust(80, b' ') + struct.pack('<I', 4) + body)
# Same tetrahedron truncated by 10 bytes, header not "solid".
w('truncated.stl', (b'binary'.ljust(80, b' ') + struct.pack('<I', 4) + body)[:-10])

# PLY: ASCII with int8/uint8/float32 names, an extra property, a uint16 list count, uint32 items.
w('types_ascii.ply', """ply
format ascii 1.0
comment tetrahedron with type-name variants
element vertex 4
property float32 x
property float32 y
property float64 z
property int16 quality
property uint8 red
property uint8 green
property uint8 blue
element face 4
property list uint16 uint32 vertex_indices
property int8 flags
end_header
0 0 0 7 255 0 0
1 0 0 7 0 255 0
0 1 0 7 0 0 255
0 0 1 7 255 255 255
3 0 2 1 1
3 0 1 3 -1
3 0 3 2 0
3 1 2 3 0
""")

def ply_binary(endian):
    fmt = '<' if endian == 'little' else '>'
    head = ("ply\nformat binary_%s_endian 1.0\nelement vertex 4\nproperty double x\nproperty float y\n"
            "property float z\nproperty uchar extra\nproperty float nx\nproperty float ny\nproperty float nz\n"
            "property float texture_u\nproperty float texture_v\n"
            "element material 2\nproperty list int short name_chars\nproperty float shininess\n"
            "element face 4\nproperty list int int vertex_indices\nproperty list uchar float texcoord\n"
            "end_header\n" % endian).encode()
    b = b''
    for i, p in enumerate(tet):
        b += struct.pack(fmt + 'dffB', *p, 9) + struct.pack(fmt + '3f', 0.0, 0.0, 1.0) + struct.pack(fmt + '2f', 0.25 * i, 0.5)
    for k in range(2):  # material elements with variable-length lists, to be skipped
        b += struct.pack(fmt + 'i', 3 + k) + struct.pack(fmt + '%dh' % (3 + k), *range(3 + k)) + struct.pack(fmt + 'f', 2.0)
    for t in tris:
        b += struct.pack(fmt + 'i', 3) + struct.pack(fmt + '3i', *t)
        b += struct.pack(fmt + 'B', 6) + struct.pack(fmt + '6f', 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    return head + b
w('big_endian.ply', ply_binary('big'))
w('little_endian.ply', ply_binary('little'))
# Header claiming billions of vertices.
w('huge_count.ply', b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
  b"property float y\nproperty float z\nend_header\n" + b'\0' * 24)
# ASCII PLY with an out-of-range index on line 12.
w('bad_index.ply', """ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
3 0 1 7
""")

# OBJ with negative (relative) indices, an n-gon, vertices interleaved with faces.
w('negative_ngon.obj', """# a pentagon, then a quad added after more vertices
v 0 0 0
v 1 0 0
v 1.5 1 0
v 0.5 1.8 0
v -0.5 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.5 0.5
f -5/-5 -4/-4 -3/-3 -2/-2 -1/-1
v 0 0 1
v 1 0 1
f 1 2 -1 -2
v 2 2 2
f 7 2 3
""")
w('bad_index.obj', "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n")
w('nan.obj', "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n")
w('zero_index.obj', "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")

w('coff_comments.off', """COFF # colored
# a comment line
4 4 6
0 0 0 255 0 0 255
1 0 0 0 255 0 255 # trailing comment
0 1 0 0 0 255 255

0 0 1 255 255 255 255
3 0 2 1
3 0 1 3 1 0 0
3 0 3 2
3 1 2 3
""")
w('noff.off', """NOFF
4 1 0
0 0 0 0 0 1
1 0 0 0 0 1
1 1 0 0 0 1
0 1 0 0 0 1
4 0 1 2 3
""")
w('truncated.off', "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n")

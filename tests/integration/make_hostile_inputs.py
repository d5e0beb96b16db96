"""Writes the hostile inputs of cli_errors_test.sh into a folder (argv[1]).

Each is small: what makes it hostile is what its header declares. The frame
folders start from a valid synthetic frame (argv[2]).
"""
import json
import os
import shutil
import struct
import sys

from pngfile import png_bytes

out, frame = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)


def write(name, data):
    path = os.path.join(out, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    return path


def pcd(fields, sizes, types, counts, width, height, data, body):
    header = (
        f"VERSION 0.7\nFIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\n"
        f"TYPE {' '.join(types)}\nCOUNT {' '.join(map(str, counts))}\n"
        f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\n"
        f"POINTS {width * height}\nDATA {data}\n"
    )
    return header.encode() + body


# Bytes per point x points = 2^64, which overflowed to 0.
n = 64
fields = ["x", "y", "z"] + [f"f{i}" for i in range(n)]
sizes, types = [4, 4, 4] + [8] * n, ["F"] * (3 + n)
counts = [1, 1, 1] + [100000] * n
write("overflow_binary.pcd", pcd(fields, sizes, types, counts, 2**31 - 1, 2, "binary", b"\0" * 64))
write("overflow_compressed.pcd",
      pcd(fields, sizes, types, counts, 2**31 - 1, 2, "binary_compressed",
          struct.pack("<II", 10, 0) + b"\0" * 10))
# A small point size whose product with the points still overflows 2^32.
write("huge_cloud.pcd", pcd(["x", "y", "z"], [4, 4, 4], ["F"] * 3, [1, 1, 1],
                            2**31 - 1, 2**31 - 1, "binary", b""))
# 203 bytes that declare 4 GB unpacked.
write("bomb.pcd", pcd(["x", "y", "z", "_"], [4, 4, 4, 4], ["F"] * 4, [1] * 4,
                      2**28 - 1, 1, "binary_compressed",
                      struct.pack("<II", 20, 0xFFFFFFF0) + b"\0" * 20))
write("bomb_consistent.pcd", pcd(["x", "y", "z", "_"], [4, 4, 4, 4], ["F"] * 4, [1] * 4,
                                 1 << 24, 1, "binary_compressed",
                                 struct.pack("<II", 20, 1 << 28) + b"\0" * 20))
xyz = (["x", "y", "z"], [4, 4, 4], ["F"] * 3, [1, 1, 1], 1, 1, "ascii")
write("ascii_plus.pcd", pcd(*xyz, b"+ 0 1\n"))
write("ascii_minus.pcd", pcd(*xyz, b"0 - 1\n"))
write("ascii_float_range.pcd", pcd(*xyz, b"1e39 0 1\n"))
write("ascii_double_range.pcd", pcd(*xyz, b"1e400 0 1\n"))
label8 = (["x", "y", "z", "label"], [4, 4, 4, 8], ["F", "F", "F", "U"], [1] * 4, 1, 1, "ascii")
write("ascii_u64_range.pcd", pcd(*label8, b"0 0 1 18446744073709551616\n"))
label1 = (["x", "y", "z", "label"], [4, 4, 4, 1], ["F", "F", "F", "U"], [1] * 4, 1, 1, "ascii")
write("ascii_u8_range.pcd", pcd(*label1, b"0 0 1 300\n"))
# An organized cloud mirrored in x: the camera fit has fx < 0.
points = b"".join(struct.pack("<fff", -(u - 3.5) / 525, (v - 2.5) / 525, 1.0)
                  for v in range(6) for u in range(8))
write("mirrored.pcd", pcd(["x", "y", "z"], [4, 4, 4], ["F"] * 3, [1, 1, 1], 8, 6, "binary", points))


def png_header(width, height):
    """A PNG that declares width x height: a valid IHDR, a short IDAT."""
    return png_bytes(width, height, b"\0" * 1000)


def frame_copy(name, edit=None):
    dest = os.path.join(out, name)
    shutil.rmtree(dest, ignore_errors=True)
    shutil.copytree(frame, dest)
    if edit:
        path = os.path.join(dest, "camera.json")
        with open(path) as f:
            camera = json.load(f)
        text = edit(camera)
        with open(path, "w") as f:
            f.write(text if isinstance(text, str) else json.dumps(camera))
    return dest


frame_copy("json_1e400", lambda c: json.dumps(c).replace('"fx": ', '"fx": 1e400, "fx_": ', 1))
frame_copy("json_version", lambda c: json.dumps(dict(c, version=4294967297)))
frame_copy("json_translation", lambda c: json.dumps(
    dict(c, color_from_depth=[1, 0, 0, 1e300, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])))
for name in ("camera.json", "color.png", "depth.png"):
    dest = frame_copy("loop_" + name.split(".")[0])
    os.remove(os.path.join(dest, name))
    os.symlink(name, os.path.join(dest, name))
dest = frame_copy("huge_png")
write("huge_png/color.png", png_header(18000, 18000))
dest = frame_copy("no_depth")
# depth.png with no valid pixel: same size, all zero (written by the test
# with objrec's own writer is not possible here, so zero the PNG's rows).
with open(os.path.join(frame, "camera.json")) as f:
    camera = json.load(f)
cam = camera.get("depth", camera["color"])
w, h = cam["width"], cam["height"]
raw = b"".join(b"\0" + b"\0\0" * w for _ in range(h))
write("no_depth/depth.png", png_bytes(w, h, raw, bit_depth=16, colour_type=0))
# A frame folder whose name is not UTF-8.
frame_copy(os.fsdecode(b"latin1_caf\xe9"))

# Datasets of crops for eval views.
crop = os.path.join(out, "crop.png")
shutil.copy(os.path.join(frame, "color.png"), crop)
def dataset(name, rows, files=()):
    d = os.path.join(out, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    for f in files:
        shutil.copy(crop, os.path.join(d, f))
    with open(os.path.join(d, "labels.csv"), "wb") as f:
        f.write(b"path,label\n" + b"".join(r + b"\n" for r in rows))
    return d
dataset("ds_outside", [b"../crop.png,a", b"../crop.png,b"])
dataset("ds_absolute", [b"/etc/passwd,a"])
dataset("ds_nul", [b"a.png,a", b"b\0.png,b"], ["a.png"])
dataset("ds_long", [b"a" * 1000000 + b".png,a"])
d = dataset("ds_loop", [b"a.png,a", b"loop.png,b"], ["a.png"])
os.symlink("loop.png", os.path.join(d, "loop.png"))
d = dataset("ds_huge", [b"a.png,a", b"b.png,b"], ["a.png"])
write("ds_huge/b.png", png_header(18000, 18000))

# Config files.
write("config_unknown.toml", "[segment]\nvoxel_size = 0.01\n")
write("config_type.toml", "[segment]\nvoxel_size_m = \"small\"\n")
write("config_array.toml", "[segment]\nvoxel_size_m = [0.01, 0.02]\n")
write("config_config.toml", "config = \"other.toml\"\n")
write("config_twice.toml", "[segment]\nmethod = \"paper\"\nmethod = \"split\"\n")
write("config_threads.toml", "threads = 100000\n")
write("config_random.toml", bytes((i * 37 + 11) % 256 for i in range(3000)))
write("config_good.toml", "log-level = \"warn\"\n[segment]\nmethod = \"organized\"\n")

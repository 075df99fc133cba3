"""tools/heightmap_png.py: the PNG writer of tools/make-heightmap.py and tools/make-valley.py.

A 16-bit grayscale PNG (no filter, zlib level 9) written under PATH.tmp and renamed, so the same
array gives the same bytes. The scripts import it from their own folder (tools/), which Python
puts first on sys.path when it runs a script, whatever the working directory.
"""
import os
import struct
import zlib


def write_png16(path, img):
    """img (rows x columns of uint16, row 0 at the top) as a 16-bit grayscale PNG at path"""
    h, w = img.shape
    raw = b"".join(b"\x00" + img[r].astype(">u2").tobytes() for r in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path + ".tmp", "wb") as f:
        f.write(png)
    os.replace(path + ".tmp", path)

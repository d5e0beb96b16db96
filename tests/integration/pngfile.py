"""PNG files written byte by byte, for the integration tests (which need no
image library): a valid signature, IHDR, one IDAT and IEND."""
import struct
import zlib


def chunk(kind, data):
    """One PNG chunk: length, kind, data, CRC of kind and data."""
    return (struct.pack(">I", len(data)) + kind + data +
            struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def png_bytes(width, height, rows, bit_depth=8, colour_type=2):
    """A PNG that declares width x height (colour type 2 RGB, 0 grey) over
    `rows`, the raw scanlines (each led by its filter byte), compressed here.
    `rows` need not fill the image: a short one makes a truncated PNG."""
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))

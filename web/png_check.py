"""Checks that a screenshot of the web viewer shows a drawn scene, not a blank page.

Usage: python3 web/png_check.py SHOT.png

Decodes the PNG with the standard library only (8-bit greyscale, RGB or RGBA, no
interlacing: what Chromium writes) and requires many distinct colours (egui's antialiased
text and widgets give hundreds; a page whose WebGL canvas drew nothing has one or two) and
no single colour covering all but a sliver of the image, and many colours in the middle of
the window, where the canvas draws the grains (an empty canvas has one).
"""

import struct
import sys
import zlib

MIN_COLOURS = 200  # the whole screenshot: panels, text, grains
MAX_DOMINANT_SHARE = 0.99  # the commonest colour (the background) may not cover more
MIN_CENTRE_COLOURS = 8  # the middle fifth, where the canvas draws the grains (one when empty)
MAX_CENTRE_DOMINANT_SHARE = 0.8  # the background's share of the middle fifth (about half when drawn)


def decode(path):
    """The image as (width, height, rows), each row a bytes object of RGB(A) pixels."""
    with open(path, "rb") as file:
        data = file.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG file")
    position, chunks, header = 8, [], None
    while position < len(data):
        (length,) = struct.unpack(">I", data[position : position + 4])
        kind = data[position + 4 : position + 8]
        body = data[position + 8 : position + 8 + length]
        position += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            chunks.append(body)
    if header is None:
        raise ValueError("no IHDR chunk")
    width, height, depth, colour_type, _, _, interlace = header
    channels = {0: 1, 2: 3, 6: 4}.get(colour_type)
    if depth != 8 or channels is None or interlace != 0:
        raise ValueError(f"unsupported PNG (depth {depth}, colour type {colour_type})")
    raw = zlib.decompress(b"".join(chunks))
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1 : start + 1 + stride])
        for i in range(stride):
            left = line[i - channels] if i >= channels else 0
            up = previous[i]
            corner = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + left) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + up) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 0xFF
            elif kind == 4:
                estimate = left + up - corner
                pa, pb, pc = abs(estimate - left), abs(estimate - up), abs(estimate - corner)
                nearest = left if pa <= pb and pa <= pc else up if pb <= pc else corner
                line[i] = (line[i] + nearest) & 0xFF
        rows.append(bytes(line))
        previous = line
    return width, height, channels, rows


def pixels(rows, channels, x0, x1, y0, y1):
    """The pixels of the rectangle [x0, x1) × [y0, y1) as tuples of bytes."""
    for row in rows[y0:y1]:
        for x in range(x0, x1):
            yield row[x * channels : (x + 1) * channels]


def main(path):
    width, height, channels, rows = decode(path)
    counts = {}
    for pixel in pixels(rows, channels, 0, width, 0, height):
        counts[pixel] = counts.get(pixel, 0) + 1
    dominant = max(counts.values()) / (width * height)
    centre = {}
    for pixel in pixels(rows, channels, 2 * width // 5, 3 * width // 5, 2 * height // 5, 3 * height // 5):
        centre[pixel] = centre.get(pixel, 0) + 1
    centre_dominant = max(centre.values()) / sum(centre.values())
    print(
        f"{path}: {width}×{height}, {len(counts)} colours, the commonest covers "
        f"{dominant:.0%}, {len(centre)} colours in the middle, the commonest covering {centre_dominant:.0%} of it"
    )
    problems = []
    if len(counts) < MIN_COLOURS:
        problems.append(f"fewer than {MIN_COLOURS} colours")
    if dominant > MAX_DOMINANT_SHARE:
        problems.append(f"one colour covers more than {MAX_DOMINANT_SHARE:.0%}")
    if len(centre) < MIN_CENTRE_COLOURS:
        problems.append(f"fewer than {MIN_CENTRE_COLOURS} colours where the grains are drawn")
    if centre_dominant > MAX_CENTRE_DOMINANT_SHARE:
        problems.append(f"one colour covers more than {MAX_CENTRE_DOMINANT_SHARE:.0%} of the middle")
    if problems:
        print("blank or nearly blank: " + "; ".join(problems), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))

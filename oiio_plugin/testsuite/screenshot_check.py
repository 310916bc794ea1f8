#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Checks an Xvfb screen (its -fbdir XWD frame buffer) for an expected image shown 1:1.

    screenshot_check.py <Xvfb_screen0> <expected.ppm> <screenshot.ppm>

Writes the screen as a PPM; exits 0 when the screen is not blank and shows the expected image at
1:1 zoom somewhere: every pixel within 3 levels, as stored or sRGB-decoded (iv samples sRGB-tagged
images through sRGB textures, so on Mesa the screen holds the decoded values). 1 otherwise.
Standard library only.
"""
import struct
import sys


def read_xwd(path):
    """(width, height, rgb bytes) of a 24/32-bit TrueColor XWD file (what Xvfb -fbdir keeps)."""
    with open(path, "rb") as f:
        data = f.read()
    header = struct.unpack(">25I", data[:100])
    header_size, width, height = header[0], header[4], header[5]
    byte_order, bits_per_pixel, bytes_per_line, ncolors = header[7], header[11], header[12], header[19]
    red_mask, green_mask, blue_mask = header[14], header[15], header[16]
    if bits_per_pixel != 32 or (red_mask, green_mask, blue_mask) != (0xFF0000, 0xFF00, 0xFF):
        raise ValueError("unsupported XWD layout: %d bpp, masks %x %x %x" % (bits_per_pixel, red_mask, green_mask,
                                                                                blue_mask))
    pixels = data[header_size + 12 * ncolors:]
    rgb = bytearray(width * height * 3)
    for y in range(height):
        row = pixels[y * bytes_per_line:y * bytes_per_line + 4 * width]
        out = rgb[3 * width * y:3 * width * (y + 1)]
        if byte_order == 0:  # LSBFirst: B G R X
            out[0::3], out[1::3], out[2::3] = row[2::4], row[1::4], row[0::4]
        else:  # MSBFirst: X R G B
            out[0::3], out[1::3], out[2::3] = row[1::4], row[2::4], row[3::4]
        rgb[3 * width * y:3 * width * (y + 1)] = out
    return width, height, bytes(rgb)


def read_ppm(path):
    with open(path, "rb") as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:  # P6 width height maxval, whitespace separated, '#' comments
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    if fields[0] != b"P6" or fields[3] != b"255":
        raise ValueError("%s: not an 8-bit binary PPM" % path)
    width, height = int(fields[1]), int(fields[2])
    return width, height, data[pos + 1:pos + 1 + 3 * width * height]


def srgb_decoded(value):
    """What a viewer shows for an sRGB-tagged 8-bit value when it samples it through an sRGB
    texture into a linear frame buffer (iv does on Mesa): the sRGB decode, as 8 bits."""
    c = value / 255.0
    return round(255 * (c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4))


def find(screen, image, tolerance=3):
    """Top-left (x, y) where `image` is shown 1:1 in `screen` (each channel within `tolerance`,
    as stored or sRGB-decoded), or None."""
    sw, sh, s = screen
    iw, ih, im = image
    for transform in (lambda v: v, srgb_decoded):
        lut = bytes(transform(v) for v in range(256))
        want = im.translate(lut)
        # Candidates: screen pixels close to the image's brightest pixel; then check them all.
        k = max(range(iw * ih), key=lambda i: sum(want[3 * i:3 * i + 3]))
        kx, ky, key = k % iw, k // iw, want[3 * k:3 * k + 3]
        for p in range(sw * sh):
            if all(abs(s[3 * p + c] - key[c]) <= tolerance for c in range(3)):
                x, y = p % sw - kx, p // sw - ky
                if x < 0 or y < 0 or x + iw > sw or y + ih > sh:
                    continue
                if all(max(abs(a - b) for a, b in zip(s[3 * (sw * (y + r) + x):3 * (sw * (y + r) + x + iw)],
                                                       want[3 * iw * r:3 * iw * (r + 1)])) <= tolerance
                       for r in range(ih)):
                    return x, y
    return None


def main():
    screen = read_xwd(sys.argv[1])
    sw, sh, s = screen
    with open(sys.argv[3], "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (sw, sh) + s)
    colours = len(set(s[i:i + 3] for i in range(0, len(s), 3 * 97)))
    if colours < 3:
        print("blank screen (%d colour(s))" % colours)
        return 1
    image = read_ppm(sys.argv[2])
    at = find(screen, image)
    if at is None:
        print("screen has %d+ colours but does not contain the %dx%d image" % (colours, image[0], image[1]))
        return 1
    print("the %dx%d image is on screen at %d,%d" % (image[0], image[1], at[0], at[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())

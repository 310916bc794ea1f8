#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Fits a PTM to a capture folder, relights it and synthesizes a larger tileable texture from it,
with the Python module ptmkit (the same calls run on cv2.ptm in an OpenCV build with the module).

    fit_relight_synthesize.py <capture folder> <output folder> --lights=<file.lp>
    fit_relight_synthesize.py <capture folder> <output folder> --sphere=<chrome folder>

With --lights, the .lp file lists the photos and their lights. With --sphere, the capture folder holds
<name>.<i>.png photos and the chrome folder <name>.<i>.png photos of a mirror sphere under the same
lights plus <name>.mask.png. Writes fitted.ptm, relit_<k>.png for a sweep of lights, normals.png,
texture.ptm and texture.png (the texture under a raking light).
"""

import argparse
import glob
import math
import os
import re
import sys

import cv2
import numpy as np

import ptmkit


def numbered_images(folder):
    """The photos <name>.<i>.png of a folder in the order of i (a mask or other files left out)."""
    found = []
    for path in glob.glob(os.path.join(folder, "*.png")):
        m = re.match(r".*\.(\d+)\.png$", path)
        if m:
            found.append((int(m.group(1)), path))
    return [p for _, p in sorted(found)]


def read_all(paths):
    images = [cv2.imread(p, cv2.IMREAD_UNCHANGED) for p in paths]
    missing = [p for p, im in zip(paths, images) if im is None]
    if missing:
        sys.exit("cannot read " + ", ".join(missing))
    return images


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("captures")
    ap.add_argument("out")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--lights", help=".lp file: the photos and their light directions")
    src.add_argument("--sphere", help="folder of chrome-sphere photos (<name>.<i>.png, <name>.mask.png)")
    ap.add_argument("--format", choices=["lrgb", "rgb"], default="lrgb")
    ap.add_argument("--count", type=int, default=4, help="lights of the relighting sweep")
    ap.add_argument("--size", type=int, default=256, help="side of the synthesized texture")
    ap.add_argument("--block", type=int, default=32, help="synthesis block size")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    if args.lights:
        files, lights = ptmkit.readLightPositions(args.lights)
        images = read_all(files)
    else:
        chrome = numbered_images(args.sphere)
        masks = glob.glob(os.path.join(args.sphere, "*.mask.png"))
        if not chrome or not masks:
            sys.exit("%s: expected <name>.<i>.png photos and a <name>.mask.png" % args.sphere)
        mask = cv2.imread(masks[0], cv2.IMREAD_GRAYSCALE)
        lights = ptmkit.estimateLightsFromSphere(read_all(chrome), mask)
        images = read_all(numbered_images(args.captures))
        if len(images) != len(lights):
            sys.exit("%d photos in %s, %d sphere photos" % (len(images), args.captures, len(lights)))
    print("%d photos of %dx%d, lights:\n%s" % (len(images), images[0].shape[1], images[0].shape[0],
                                              np.array2string(lights, precision=3)))

    fmt = ptmkit.PTM_RGB if args.format == "rgb" else ptmkit.PTM_LRGB
    coeffs = ptmkit.fitPTM(images, lights, format=fmt)
    ptmkit.writePTM(os.path.join(args.out, "fitted.ptm"), coeffs)

    # A sweep of lights around the object, rendered by one prepared Relighter.
    relighter = ptmkit.createRelighter(coeffs)
    for k in range(args.count):
        azim = 2 * math.pi * k / args.count
        light = (0.6 * math.cos(azim), 0.6 * math.sin(azim), 0.8)
        cv2.imwrite(os.path.join(args.out, "relit_%d.png" % k), relighter.relight(light))
    cv2.imwrite(os.path.join(args.out, "normals.png"), relighter.relight((0, 0, 1), mode=ptmkit.RELIGHT_NORMALS))

    params = ptmkit.SynthesisParams()
    params.blockSize = args.block
    params.tileable = True
    side = min(coeffs.shape[:2])
    if side < args.block:
        sys.exit("the fitted PTM (%d px) is smaller than a block (%d px)" % (side, args.block))
    texture, source = ptmkit.synthesizePTM(coeffs, (args.size, args.size), params=params)
    ptmkit.writePTM(os.path.join(args.out, "texture.ptm"), texture)
    cv2.imwrite(os.path.join(args.out, "texture.png"), ptmkit.relight(texture, (0.7, 0.3, 0.65)))
    # The map carries any per-pixel image of the capture into the texture, e.g. the first photo.
    cv2.imwrite(os.path.join(args.out, "texture_photo0.png"), ptmkit.applySynthesisMap(source, images[0]))
    print("wrote fitted.ptm, %d relit images, normals.png, texture.ptm/.png into %s" % (args.count, args.out))


if __name__ == "__main__":
    try:
        main()
    except ptmkit.error as e:
        sys.exit("ptmkit: %s" % e.msg)

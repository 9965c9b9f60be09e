#!/usr/bin/env python3
"""A copy of a dataset of binary PCD views (x y z rgb, as the restaurant
set's) seen through one noisy camera: Gaussian noise of standard deviation
SIGMA (of 255) added to every R, G and B of every view, taught and tested
alike, rounded and clamped to 0-255; seeded by each file's name, so a copy
is repeatable. (`objmem-lab evaluate lighting --change noise` adds the noise to
the test views only: a view taught by one camera and recognized by
another.) docs/RESULTS.md, "A default from more than one dataset".

Usage: tests/benchmarks/noisy_dataset.py SOURCE DESTINATION SIGMA
"""
import os
import sys
import zlib

import numpy as np

POINT = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("b", "u1"),
                  ("g", "u1"), ("r", "u1"), ("a", "u1")])


def noisy_copy(source, destination, sigma):
    for category in sorted(os.listdir(source)):
        if not os.path.isdir(os.path.join(source, category)):
            continue
        os.makedirs(os.path.join(destination, category), exist_ok=True)
        for name in sorted(os.listdir(os.path.join(source, category))):
            with open(os.path.join(source, category, name), "rb") as f:
                data = f.read()
            marker = b"DATA binary\n"
            if marker not in data or b"FIELDS x y z rgb\n" not in data:
                sys.exit("%s/%s: not a binary x y z rgb PCD" % (category, name))
            end = data.index(marker) + len(marker)
            header, body = data[:end], data[end:]
            count = int(header.split(b"\nPOINTS ")[1].split(b"\n")[0])
            points = np.frombuffer(body[:POINT.itemsize * count],
                                   dtype=POINT).copy()
            random = np.random.default_rng(zlib.crc32(name.encode()))
            for channel in "rgb":
                value = points[channel] + random.normal(0, sigma, count)
                points[channel] = np.clip(np.rint(value), 0, 255)
            with open(os.path.join(destination, category, name), "wb") as f:
                f.write(header + points.tobytes() +
                        body[POINT.itemsize * count:])


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    noisy_copy(sys.argv[1], sys.argv[2], float(sys.argv[3]))

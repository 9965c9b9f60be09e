"""An installed objmem Python package against a live server: objmem and its
objmem.v1 stubs must come from below PREFIX; two made-up objects are taught
and each recognized from a fresh view.

Usage: python3 teach_and_recognize.py ADDRESS PREFIX  (run from outside the
checkout, with no PYTHONPATH, so that only the installed package is found)
"""

import os
import random
import sys

import objmem
from objmem.v1 import perceptual_memory_pb2

address, prefix = sys.argv[1], os.path.realpath(sys.argv[2])
for module in (objmem, perceptual_memory_pb2):
    assert os.path.realpath(module.__file__).startswith(prefix), module.__file__


def box(sx, sy, sz, rgb, seed, n=500):
    rng = random.Random(seed)
    xyz = []
    for _ in range(n):
        xyz += [rng.uniform(-sx, sx), rng.uniform(-sy, sy), rng.uniform(-sz, sz)]
    return xyz, bytes(rgb * n)


PLATE = (0.12, 0.12, 0.01, [240, 240, 240])
BOTTLE = (0.03, 0.03, 0.12, [20, 90, 30])
client = objmem.MemoryClient(address, robot_id="installed")
client.teach("plate", *box(*PLATE, 1))
client.teach("bottle", *box(*BOTTLE, 2))
for label, shape, seed in (("plate", PLATE, 3), ("bottle", BOTTLE, 4)):
    answer = client.recognize(*box(*shape, seed))
    assert answer.known and answer.label == label, (label, answer)
assert client.categories() == {"plate": 1, "bottle": 1}, client.categories()
print("ok: objmem from", os.path.dirname(objmem.__file__), "taught 2, recognized 2")

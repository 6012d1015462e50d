"""Shared helpers of the Python package's tests (run by ctest as python.pytest, or by hand:
PYTHONPATH=build/python /usr/bin/python3 -m pytest -q tests/python)."""
import json
import os
import struct
import zlib

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REF = os.path.join(REPO, "tests", "data", "car_racing_v3")


def read_png(path):
    """RGB uint8 [H, W, 3] of an 8-bit non-interlaced PNG (RGB or RGBA), with zlib and struct only."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, w = 8, b"", None
    while pos < len(data):
        (n,), kind = struct.unpack(">I", data[pos:pos + 4]), data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, (path, depth, color, interlace)
            ch = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = w * ch
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(h):
        ft = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        if ft == 0:
            cur = line
        elif ft == 2:
            cur = (line + prev) & 255
        else:  # Sub, Average, Paeth depend on the left neighbour: per byte
            for x in range(stride):
                a = cur[x - ch] if x >= ch else 0
                b = prev[x]
                c = prev[x - ch] if x >= ch else 0
                if ft == 1:
                    p = a
                elif ft == 3:
                    p = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + p) & 255
        out[y] = cur
        prev = cur
    return out.reshape(h, w, ch)[:, :, :3]


def diff_outside_score(a, b):
    """Pixels differing outside the HUD score glyphs (rows 86-93, columns 0-26), as the C++ test."""
    mask = np.ones(a.shape[:2], dtype=bool)
    mask[86:94, 0:27] = False
    return int(np.count_nonzero(np.any(a != b, axis=2) & mask))


def reference(seed):
    with open(os.path.join(REF, f"seed_{seed}", "trajectory.json")) as f:
        return json.load(f)


def schedule_action(traj, k):
    for first, last, steer, gas, brake in traj["action_schedule"]:
        if first <= k <= last:
            return np.array([steer, gas, brake], dtype=np.float32)
    raise KeyError(k)


@pytest.fixture(scope="session")
def il():
    import il as module
    return module


def gymnasium_or_skip():
    try:
        import gymnasium
    except ImportError:
        pytest.skip("gymnasium is not importable (not a Debian package): the Gymnasium adapter checks are skipped; "
                    "run with PYTHONPATH including a Gymnasium source tree to run them")
    return gymnasium

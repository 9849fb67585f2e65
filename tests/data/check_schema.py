#!/usr/bin/python3
"""Independent check of an efference dataset with h5py (not our reader).

usage: check_schema.py FILE.h5 [--samples N] [--hi WxH] [--flow-true] [--flow-direction]
(--flow-true: the file must hold /samples/flow_true and flow_true_valid; without it, it
must not; --flow-direction likewise for /samples/flow_direction)
Exits non-zero with a message on the first mismatch."""
import sys

import h5py
import numpy as np


def fail(msg):
    print("check_schema.py: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    args = sys.argv[1:]
    path = args[0]
    want_n = None
    want_hi = None
    if "--samples" in args:
        want_n = int(args[args.index("--samples") + 1])
    if "--hi" in args:
        w, h = args[args.index("--hi") + 1].split("x")
        want_hi = (int(h), int(w))
    with h5py.File(path, "r") as f:
        a = f.attrs
        for k in ["schema_version", "scenario", "seed", "config", "config_hash",
                  "efference_version", "library_versions", "samples", "episode_samples",
                  "sample_period_s", "flow_scale", "test_only", "first_sample",
                  "collection_samples"]:
            if k not in a:
                fail("missing root attribute " + k)
        if int(a["schema_version"]) != 5:
            fail("schema_version %r" % a["schema_version"])
        first, whole = int(a["first_sample"]), int(a["collection_samples"])
        if int(a["test_only"]) not in (0, 1):
            fail("test_only %r" % a["test_only"])
        if first < 0 or first + int(a["samples"]) > whole:
            fail("first_sample %d + samples %d beyond collection_samples %d"
                 % (first, int(a["samples"]), whole))
        if not int(a["test_only"]) and (first != 0 or whole != int(a["samples"])):
            fail("a whole collection with first_sample %d, collection_samples %d" % (first, whole))
        if a["scenario"] not in ("DS1", "DS2", "DS3"):
            fail("scenario %r" % a["scenario"])
        if not isinstance(a["config"], str) or not a["config"]:
            fail("config is not a non-empty str")
        if len(a["config_hash"]) != 16:
            fail("config_hash %r" % a["config_hash"])
        n = int(a["samples"])
        if want_n is not None and n != want_n:
            fail("samples %d, expected %d" % (n, want_n))
        hi = f["background/image_hi"].shape
        if want_hi is not None and hi != want_hi:
            fail("background/image_hi shape %r, expected %r" % (hi, want_hi))
        expect = {
            "background/image": ((32, 32), np.uint8),
            "background/image_hi": (hi, np.uint8),
            "samples/image": ((n, 32, 32), np.uint8),
            "samples/image_hi": ((n,) + hi, np.uint8),
            "samples/joints": ((n, 16), np.float32),
            "samples/commands": ((n, 16), np.float32),
            "samples/flow": ((n, 32, 32), np.float32),
            "samples/time": ((n,), np.float64),
            "samples/marker_visible": ((n, 9), np.float32),
            "samples/source": ((n, 32, 32), np.uint8),
            "samples/episode": ((n,), np.int32),
        }
        with_true = "--flow-true" in args
        if with_true:
            expect["samples/flow_true"] = ((n, 32, 32, 2), np.float32)
            expect["samples/flow_true_valid"] = ((n, 32, 32), np.uint8)
        else:
            for name in ["samples/flow_true", "samples/flow_true_valid"]:
                if name in f:
                    fail(name + " present without --flow-true")
        with_dir = "--flow-direction" in args
        if with_dir:
            expect["samples/flow_direction"] = ((n, 32, 32), np.float32)
        elif "samples/flow_direction" in f:
            fail("samples/flow_direction present without --flow-direction")
        for name, (shape, dtype) in expect.items():
            if name not in f:
                fail("missing dataset " + name)
            d = f[name]
            if d.shape != shape:
                fail("%s shape %r, expected %r" % (name, d.shape, shape))
            if d.dtype != dtype:
                fail("%s dtype %s, expected %s" % (name, d.dtype, np.dtype(dtype)))
            if name.startswith("samples/"):
                if d.chunks is None or d.compression != "gzip" or not d.shuffle:
                    fail("%s is not chunked with shuffle+deflate" % name)
                if d.maxshape[0] is not None:
                    fail("%s: first dimension is not unlimited" % name)
        for name in ["samples/joints", "samples/commands", "samples/flow", "samples/time",
                     "samples/marker_visible"]:
            if n and not np.all(np.isfinite(f[name][...])):
                fail(name + " holds NaN/Inf")
        if n:
            src = f["samples/source"][...]
            if src.max() > 2:
                fail("source value > 2")
            mv = f["samples/marker_visible"][...]
            if mv.min() < 0 or mv.max() > 1:
                fail("marker_visible outside [0,1]")
            if f["samples/flow"][...].min() < 0:
                fail("negative flow magnitude")
            if with_true:
                ft = f["samples/flow_true"][...]
                valid = f["samples/flow_true_valid"][...]
                if not np.all(np.isfinite(ft)):
                    fail("samples/flow_true holds NaN/Inf")
                if valid.max() > 1:
                    fail("flow_true_valid value > 1")
                if np.any(ft[valid == 0] != 0):
                    fail("non-zero flow_true in an invalid cell")
            if with_dir:
                d = f["samples/flow_direction"][...]
                if not np.all(np.abs(d) <= np.float32(np.pi)):
                    fail("samples/flow_direction outside [-pi, pi] or NaN")
                if np.any(d[f["samples/flow"][...] == 0] != 0):
                    fail("non-zero direction where the magnitude is 0")
    print("check_schema.py: %s ok (%d samples, hi %dx%d)" % (path, n, hi[1], hi[0]))


if __name__ == "__main__":
    main()

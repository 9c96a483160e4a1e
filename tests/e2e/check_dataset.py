"""Checks a dataset NPZ written by bvh-import --dataset (formats/dataset_file.h) and prints
what the summary on stderr must say about it, recounted from the arrays:

  files: N                       clips without augmentation (the imported files, kept)
  clips: A train, B test, D dropped
  frames at FPS fps: X train, Y test, Z more in augmented copies
  windows: W train, V test
  STYLE  train-clips train-frames test-clips test-frames train-windows test-windows
                                 (a row of the summary's per-style table, its format)
  test clips: name name ...      (sorted)

Exits 1 with a message when the arrays contradict each other.
usage: /usr/bin/python3 check_dataset.py DATASET.npz
"""
import json
import sys

import numpy as np


def fail(message):
    print("check_dataset: " + message, file=sys.stderr)
    sys.exit(1)


def main(path):
    z = np.load(path)
    if str(z["format"]) != "stylevr-dataset" or int(z["version"]) != 1:
        fail("format %s version %s" % (z["format"], z["version"]))
    options = json.loads(str(z["options"]))
    window, stride = options["window"], options["stride"]
    names, frames = z["clip_names"], z["clip_frames"].astype(np.int64)
    test, augmentation = z["clip_test"], z["clip_augmentation"]
    first = z["clip_first_frame"].astype(np.int64)
    poses, windows = z["poses"], z["windows"]

    if poses.dtype != np.float32 or poses.ndim != 3 or poses.shape[1:] != (21, 3):
        fail("poses %s %s" % (poses.dtype, poses.shape))
    if poses.shape[0] != frames.sum() or z["displacements"].shape != (poses.shape[0], 3) \
            or z["contacts"].shape != (poses.shape[0], 4):
        fail("poses / displacements / contacts rows do not sum the clip frames")
    if not np.array_equal(first, np.concatenate([[0], np.cumsum(frames)[:-1]])):
        fail("clip_first_frame is not the running sum of clip_frames")
    if np.any(test[augmentation != 0]):
        fail("a test clip has augmented copies")
    if z["mean"].shape != (66,) or z["std"].shape != (66,):
        fail("mean / std are not 66 channels")

    # Windows: starts 0, stride, ... while the window fits, plus one that ends at the clip's
    # end when those do not reach it; a clip no longer than a window is one window.
    for clip in range(len(frames)):
        n = int(frames[clip])
        mine = windows[windows[:, 0] == clip]
        if n <= window:
            expected = [(0, n)]
        else:
            expected = [(s, window) for s in range(0, n - window + 1, stride)]
            if expected[-1][0] + window < n:
                expected.append((n - window, window))
        got = [(int(s), int(l)) for _, s, l in mine]
        if got != expected:
            fail("windows of clip %d (%s, %d frames): %s, expected %s"
                 % (clip, names[clip], n, got[:5], expected[:5]))

    plain = augmentation == 0
    window_test = test[windows[:, 0]]
    print("files: %d" % plain.sum())
    print("clips: %d train, %d test, %d dropped"
          % ((plain & (test == 0)).sum(), (plain & (test == 1)).sum(), len(z["dropped_clips"])))
    print("frames at %g fps: %d train, %d test, %d more in augmented copies"
          % (float(z["fps"]), frames[plain & (test == 0)].sum(), frames[plain & (test == 1)].sum(),
             frames[~plain].sum()))
    print("windows: %d train, %d test" % ((window_test == 0).sum(), (window_test == 1).sum()))
    style = z["clip_style"]
    window_style = style[windows[:, 0]]
    for k, name in enumerate(z["style_names"]):
        mine = style == k
        print("%-14s %11d %12d %10d %11d %13d %12d" % (
            name, (mine & plain & (test == 0)).sum(), frames[mine & plain & (test == 0)].sum(),
            (mine & plain & (test == 1)).sum(), frames[mine & plain & (test == 1)].sum(),
            ((window_style == k) & (window_test == 0)).sum(),
            ((window_style == k) & (window_test == 1)).sum()))
    print("test clips: " + " ".join(sorted(str(n) for n in names[test == 1])))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: check_dataset.py DATASET.npz")
    main(sys.argv[1])

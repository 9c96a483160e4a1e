# Physical quality of generated motion against the real clips it was generated for:
#   python3 check_generation.py REAL GENERATED [REAL GENERATED ...]
# Motion streams (JSON or NPZ) of the 21 joints. Prints one line a pair and the means, as
# JSON on the last line: bone-length deviation (relative to the real clip's bones), jitter
# (mean norm of the third difference of the joint positions, generated over real), and
# the share of frames with a planted foot in each.
import json
import sys

import numpy as np

PARENTS = [-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 10, 13, 14, 15, 10, 17, 18, 19]


def load(path):
    if path.endswith(".npz"):
        d = np.load(path)
        return d["positions"], d["contacts"]
    d = json.load(open(path))
    return np.array(d["positions"]), np.array(d["contacts"]["flags"])


def bones(p):
    return np.stack([np.linalg.norm(p[:, j] - p[:, PARENTS[j]], axis=-1) for j in range(1, 21)], axis=1)


def jitter(p):
    return np.linalg.norm(np.diff(p, n=3, axis=0), axis=-1).mean()


rows = []
for real_path, generated_path in zip(sys.argv[1::2], sys.argv[2::2]):
    real, real_contacts = load(real_path)
    generated, generated_contacts = load(generated_path)
    reference = bones(real)[0]
    row = {
        "clip": real_path.rsplit("/", 1)[-1],
        "bone_deviation": float((np.abs(bones(generated) - reference) / reference).mean()),
        "jitter_ratio": float(jitter(generated) / jitter(real)),
        "planted_real": float(real_contacts.any(axis=1).mean()),
        "planted_generated": float(generated_contacts.any(axis=1).mean()),
    }
    rows.append(row)
    print("%-24s bones %5.1f%%  jitter x%5.2f  planted %3.0f%% (real %3.0f%%)" % (
        row["clip"], 100 * row["bone_deviation"], row["jitter_ratio"], 100 * row["planted_generated"],
        100 * row["planted_real"]))
means = {k: float(np.mean([r[k] for r in rows])) for k in rows[0] if k != "clip"}
print(json.dumps(means))

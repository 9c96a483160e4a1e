#!/usr/bin/python3
"""Writes controller.vrlog: a VR controller log, as traj-draw-import(1) reads it.

A user stands on the floor and draws a path with the controller's ray, as in the StyleVR
paper (sec. IV): samples at 60 Hz of the ray's origin (the controller, held at about
1.2 m, swaying a little with the hand) and direction (aimed at a point that moves along a
curve on the floor, with hand tremor). Halfway through, the user lifts the controller for a
moment and the ray points above the horizon for a few samples; those miss the floor.

    /usr/bin/python3 examples/paths/make_controller_log.py [OUTPUT]   (default: beside this script)

Axes and units: y up, metres, seconds (core/conventions.h). Seeded: the output is the same
every run.
"""
import json
import math
import os
import random
import sys

RATE = 60.0             # samples per second
DURATION = 8.0          # seconds of drawing
HEIGHT = 1.2            # controller height, metres
TREMOR_DEGREES = 0.1    # hand tremor of the ray's direction, standard deviation
TREMOR_SECONDS = 0.03   # its correlation time (physiological tremor is about 8 to 12 Hz)
JITTER_DEGREES = 0.01   # the tracker's own noise, per sample
SWAY = 0.01             # standard deviation of the hand's sway, metres
LIFT_START, LIFT_SAMPLES = 4.5, 5  # the ray points above the horizon for these samples


def target(u):
    """The point drawn on the floor at u in [0, 1]: an S curve 7.0 m long, 1 to 6 m ahead."""
    return 1.2 * math.sin(2.0 * math.pi * u), 1.0 + 5.0 * u  # x, z


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                                  "controller.vrlog")
    rng = random.Random(20230417)
    count = int(DURATION * RATE)
    lift_first = int(LIFT_START * RATE)
    lines = []
    clock = 0.0
    keep = math.exp(-1.0 / (RATE * TREMOR_SECONDS))  # tremor as a first-order autoregression
    tremor = [0.0, 0.0, 0.0]
    for i in range(count):
        # Drawing speeds up and slows down: smoothstep progress along the curve.
        s = i / (count - 1)
        u = s * s * (3.0 - 2.0 * s)
        origin = [0.25 + rng.gauss(0.0, SWAY), HEIGHT + rng.gauss(0.0, SWAY), rng.gauss(0.0, SWAY)]
        x, z = target(u)
        direction = [x - origin[0], -origin[1], z - origin[2]]
        if lift_first <= i < lift_first + LIFT_SAMPLES:
            direction[1] = 0.6 * origin[1] * (1 + i - lift_first) / LIFT_SAMPLES  # above the horizon
        norm = math.sqrt(sum(c * c for c in direction))
        direction = [c / norm for c in direction]
        tremor = [keep * w + math.sqrt(1 - keep * keep) * rng.gauss(0.0, math.radians(TREMOR_DEGREES))
                  for w in tremor]
        direction = [c + w + rng.gauss(0.0, math.radians(JITTER_DEGREES)) for c, w in zip(direction, tremor)]
        norm = math.sqrt(sum(c * c for c in direction))
        direction = [c / norm for c in direction]
        lines.append(json.dumps({"t": round(clock, 4), "origin": [round(c, 4) for c in origin],
                                 "direction": [round(c, 5) for c in direction]}))
        clock += 1.0 / RATE + rng.uniform(-0.0005, 0.0005)  # the headset's clock jitters
    with open(out_path, "w") as out:
        out.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

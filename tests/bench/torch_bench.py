#!/usr/bin/python3
# torch-bench: the speed of FlowSMM in eager PyTorch (tests/torch/flowsmm.py), the counterpart of
# the C++ flow-bench (tests/bench/flow_bench.cpp). For the default and paper presets with random
# parameters: (a) autoregressive generation, frames/s for 1 and for 32 sequences at once, one
# thread, no_grad, frame by frame with a key/value cache; (b) training, frames/s on 2 threads
# (32 windows of 32 frames: NLL + continuity loss through the differentiable inverse, Adam step).
# Medians of a few repeats; not a test (figures depend on the machine and its load).
#   /usr/bin/python3 tests/bench/torch_bench.py [--quick] [--flow-bench PATH/flow-bench]
# --flow-bench also runs `PATH --quick` and prints both side by side, with C++/PyTorch per line.
import argparse
import os
import pathlib
import re
import statistics
import subprocess
import sys
import time

import numpy as np

# Spinning OpenMP workers lose their time slices on a loaded machine, which made training on 2
# threads several times slower than on 1 (measured on the shared 2-core machine); the C++
# threads do not spin either. Read when torch loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
import torch  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "torch"))
import flowsmm  # noqa: E402

GENERATION_APPROACH = ("eager, frame by frame (Flow.inverse_next): per layer a key/value cache of the last "
                       "tau + 1 frames, the inverse matrices computed once per motion")


def bench_flow(name, rng):
    c = flowsmm.FlowConfig.preset(name, num_styles=8, num_contents=6)  # as flow-bench
    flow = flowsmm.Flow(c)
    with torch.no_grad():
        for _, p in flow.named_parameters_canonical():
            scale = 0.1 if p.dim() == 2 and min(p.shape) > 1 else 0.05
            p.add_(torch.from_numpy(scale * rng.standard_normal(tuple(p.shape)).astype(np.float32)))
    return flow


def generation_seconds_per_frame(flow, sequences, frames):
    c = flow.config
    condition = torch.zeros(sequences, c.condition_size)
    styles = torch.zeros(sequences, dtype=torch.long)
    state = flowsmm.GenerationState()
    with torch.no_grad():
        start = time.perf_counter()
        for _ in range(frames):
            x = flow.inverse_next(flow.sample(styles), condition, styles, state)
        elapsed = time.perf_counter() - start
    assert torch.isfinite(x).all()
    return elapsed / frames


def training_batch(c, windows, window_length, rng):
    frames = window_length - c.context_frames
    rows = windows * frames
    styles = np.repeat(rng.integers(0, c.num_styles, windows), frames)
    contents = np.repeat(rng.integers(0, c.num_contents, windows), frames)
    condition = rng.standard_normal((rows, c.condition_size)).astype(np.float32)
    labels = c.condition_size - c.num_styles - c.num_contents
    condition[:, labels:] = 0
    condition[np.arange(rows), labels + styles] = 1
    condition[np.arange(rows), labels + c.num_styles + contents] = 1
    pair_weight = np.ones(rows - 1, np.float32)
    pair_weight[frames - 1::frames] = 0  # no pair across windows
    return (torch.from_numpy(rng.standard_normal((rows, c.pose_size)).astype(np.float32)),
            torch.from_numpy(condition), torch.from_numpy(styles), (windows, frames), torch.from_numpy(pair_weight))


def training_frames_per_second(flow, steps, rng, windows=32, window_length=32, continuity_weight=24.0):
    """The C++ Trainer's step: NLL per frame + weight * L_con (model/training.h), Adam with the
    linear step at a tenth of the rate."""
    linear = [p for n, p in flow.named_parameters_canonical() if n.startswith("linear_step.")]
    others = [p for n, p in flow.named_parameters_canonical() if not n.startswith("linear_step.")]
    optimizer = torch.optim.Adam([{"params": linear, "lr": 5e-5}, {"params": others}], lr=5e-4)
    runs = []
    for _ in range(steps):
        x, condition, styles, layout, pair_weight = training_batch(flow.config, windows, window_length, rng)
        start = time.perf_counter()
        optimizer.zero_grad()
        nll = flow.negative_log_likelihood(x, condition, styles, layout).mean()
        with torch.no_grad():
            z = flow.sample(styles)
        generated = flow.inverse(z, condition, styles, layout)
        per_pair = ((generated[1:] - generated[:-1]) - (x[1:] - x[:-1])).abs().sum(1)
        continuity = (pair_weight * per_pair).sum() / (pair_weight.sum() * x.shape[1])
        loss = nll + continuity_weight * continuity
        loss.backward()
        optimizer.step()
        assert torch.isfinite(loss)
        runs.append(x.shape[0] / (time.perf_counter() - start))
    return statistics.median(runs)


def run_flow_bench(path):
    """{(preset, "generation", sequences) or (preset, "training"): frames/s} from flow-bench --quick."""
    output = subprocess.run([path, "--quick"], check=True, capture_output=True, text=True).stdout
    results, preset = {}, None
    for line in output.splitlines():
        if m := re.match(r"preset (\w+):", line):
            preset = m[1]
        elif m := re.search(r"generation,\s+(\d+) sequence\(s\) at once:\s+([\d.]+) frames/s", line):
            results[(preset, "generation", int(m[1]))] = float(m[2])
        elif m := re.match(r"training, preset (\w+),.*: ([\d.]+) frames/s", line):
            results[(m[1], "training")] = float(m[2])
    return output, results


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="shorter motions and fewer repeats")
    parser.add_argument("--flow-bench", metavar="PATH", help="the C++ flow-bench binary, run with --quick")
    args = parser.parse_args()
    repeats, frames = (3, 100) if args.quick else (5, 200)
    rng = np.random.default_rng(1)
    torch.manual_seed(1)
    print(f"FlowSMM in eager PyTorch {torch.__version__} (medians of {repeats} runs; "
          f"OMP_WAIT_POLICY={os.environ['OMP_WAIT_POLICY']})")
    print(f"generation: {GENERATION_APPROACH}; one thread")
    results = {}
    for name in ("default", "paper"):
        flow = bench_flow(name, rng)
        print(f"preset {name}: {sum(p.numel() for p in flow.parameters())} parameters")
        torch.set_num_threads(1)
        for sequences in (1, 32):
            generation_seconds_per_frame(flow, sequences, 10)  # warm-up
            per_frame = statistics.median(generation_seconds_per_frame(flow, sequences, frames)
                                          for _ in range(repeats))
            results[(name, "generation", sequences)] = sequences / per_frame
            print(f"  generation, {sequences:2d} sequence(s) at once: {sequences / per_frame:8.0f} frames/s "
                  f"({1e3 * per_frame:.3f} ms per frame of all)")
        torch.set_num_threads(2)
        training_frames_per_second(flow, 1, rng)  # warm-up
        fps = training_frames_per_second(flow, repeats, rng)
        results[(name, "training")] = fps
        print(f"training, preset {name}, 2 threads, batch 32 x {32 - flow.config.context_frames} frames: "
              f"{fps:.0f} frames/s")
    if args.flow_bench:
        output, cpp = run_flow_bench(args.flow_bench)
        # A child starts with its parent's peak memory (Linux keeps ru_maxrss across exec), so
        # flow-bench's memory figures mean nothing here: run it alone for those.
        output = "\n".join(line for line in output.splitlines() if "peak memory" not in line)
        print(f"\n{args.flow_bench} --quick (memory figures left out; run it alone for them):\n{output}")
        print(f"{'frames/s':46s} {'C++':>9s} {'PyTorch':>9s} {'C++/PyTorch':>12s}")
        for key, torch_fps in results.items():
            label = f"{key[0]}, generation, {key[2]} sequence(s)" if key[1] == "generation" else \
                f"{key[0]}, training, 2 threads"
            if key in cpp:
                print(f"{label:46s} {cpp[key]:9.0f} {torch_fps:9.0f} {cpp[key] / torch_fps:12.2f}")
            else:
                print(f"{label:46s} {'?':>9s} {torch_fps:9.0f}")


if __name__ == "__main__":
    main()

# The paper's Table I as Markdown, and the data of its plots, from motion-eval --benchmark
# reports (run by `make paper-table`; Python's standard library only).
#   python3 paper_table.py --out DIR [--started UNIX_TIME] [--classifiers FILE]
#       [--dataset-source FOLDER] NAME=REPORT.json[:TRAINING_LOG.jsonl] ...
# The first NAME is the model whose style codes and confusion matrix are plotted. Writes
# DIR/table.md, DIR/nll.dat (train and test NLL by step, one block a series, a model's train
# block before its test block),
# DIR/style-codes.dat (one block a style) and DIR/confusion.dat with DIR/confusion.tics.
import argparse
import datetime
import json
import os
import platform
import time

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True)
parser.add_argument("--started", type=float)
parser.add_argument("--classifiers", default="")
parser.add_argument("--dataset-source", default="")
parser.add_argument("--not-found", default="",
                    help="ablations whose model file was not found, each NAME or NAME:TRAINING_LOG.jsonl")
parser.add_argument("models", nargs="+")
args = parser.parse_args()

NAMES = {
    "FlowSMM": "FlowSMM (default model)",
    "FlowSMM-left-out": "FlowSMM, without the test clips that copy training clips",
    "gaussian-mixture": "Gaussian-mixture latent",
    "single-actnorm": "single actnorm",
    "gaussian": "single Gaussian latent (MoGlow-like)",
    "global-attention": "global attention",
}

models = []
for item in args.models:
    name, _, paths = item.partition("=")
    report_path, _, log_path = paths.partition(":")
    with open(report_path) as f:
        models.append((name, json.load(f), log_path))


def cell(value, pattern="%.2f"):
    return "–" if value is None else pattern % value


def percent(value):
    return "–" if value is None else "%.0f%%" % (100 * value)


def contexts(report):
    """How the model's training contexts were made, from the training record in its file,
    the share of its rollouts started from a standstill, whether its control has the gait
    clock, and the weights of its foot contact and bone length losses and its content
    balance when it was trained with them."""
    training = report["model"].get("training") or {}
    more = ", gait clock" if report["model"].get("config", {}).get("gait_clock") else ""
    if training.get("foot_contact_weight", 0) > 0:
        more += ", foot contact %g" % training["foot_contact_weight"]
    if training.get("bone_length_weight", 0) > 0:
        more += ", bone length %g" % training["bone_length_weight"]
    if training.get("content_balance", 0) > 0:
        more += ", content balance %g" % training["content_balance"]
    if training.get("rollout", 0) > 0:
        standstill = ""
        if training.get("rest_start", 0) > 0:
            standstill = ", %.0f%% from a standstill" % (100 * training["rest_start"])
        return "own rollouts, latent noise %g%s%s" % (training["rollout"], standstill, more)
    if "context_noise" in training:
        return "data's, noise up to %g%s" % (training["context_noise"], more)
    return "–"


def machine():
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s, %d cores" % (model, os.cpu_count() or 0)


first = models[0][1]
now = datetime.datetime.now(datetime.timezone.utc)
lines = ["# Table I of the paper, measured", ""]
elapsed = " (the benchmarks took %.0f s)" % (time.time() - args.started) if args.started else ""
lines.append("Made by `make -C examples paper-table` on %s, %s%s. motion-eval(1) defines every "
             "measure." % (machine(), now.strftime("%Y-%m-%d %H:%M UTC"), elapsed))
lines.append("")
source = args.dataset_source or first["dataset"]
smoothing = first["options"].get("smoothing_hz", 0)
# Reports made before generation had label strengths say none: they generated at 1.
options = first["options"]
# The content's strength: one number (earlier reports), or each content's.
content = options.get("content_strength", 1)
if isinstance(content, dict):
    content = ("%g" % next(iter(content.values())) if len(set(content.values())) == 1
               else ", ".join("%s %g" % item for item in content.items()))
else:
    content = "%g" % content
strengths = ", the labels at strength %g (style) and %s (content)" % (
    options["style_strength"], content) if "style_strength" in options else ""
lines.append("Test clips: the test split of `%s` (%d clips, %d frames at 30 fps; for the Xia data the "
             "official split, `aberman_test_files.txt`). Generation and transfer at temperature %g, "
             "%s%s, %d takes per test control, seed %d." % (
                 source, first["test"]["clips"], first["test"]["frames"], first["options"]["temperature"],
                 "their poses low-passed at %g Hz" % smoothing if smoothing else "not low-passed", strengths,
                 first["options"]["takes"], first["options"]["seed"]))
ablations = [NAMES.get(name, name) for name, _, _ in models[1:] if not name.startswith("FlowSMM")]


def unfinished(item):
    """An ablation without a model file, and what its training log says of it."""
    name, _, log_path = item.partition(":")
    if not log_path or not os.path.exists(log_path):
        return NAMES.get(name, name) + " (not trained yet)"
    with open(log_path) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    tests = [(r["step"], r["test_nll"]) for r in rows if "test_nll" in r]
    if not rows or not tests:
        return NAMES.get(name, name) + " (not trained yet)"
    best = min(tests, key=lambda t: t[1])
    label = NAMES.get(name, name)
    text = f"{label} (no model file; its log stops at step {rows[-1]['step']:,}"
    if best == tests[-1]:
        test_nll = f"test NLL {best[1]:.1f} per frame at step {best[0]:,}, its best"
    else:
        test_nll = (f"test NLL {best[1]:.1f} per frame at its best (step {best[0]:,}), "
                    f"{tests[-1][1]:.1f} at step {tests[-1][0]:,}")
    if rows[-1].get("diverged"):
        text += (f", diverged: flow-train stopped it, its training loss {rows[-1]['loss']:.3g}; "
                 f"{test_nll})")
    elif tests[-1][1] > best[1] + 50:
        text += f", diverged: {test_nll})"
    else:
        text += f", test NLL {tests[-1][1]:.1f})"
    return text


missing = [unfinished(item) for item in args.not_found.split()]
lines.append("")
lines.append("Ablations (`make -C examples ablations`, `make -C examples ablations-more`, each with the "
             "default model's recipe when it was trained; the steps and training contexts columns say "
             "which): %s%s." % (
                 ", ".join(ablations) or "none",
                 "; not measured: " + ", ".join(missing) if missing else ""))
if args.classifiers and os.path.exists(args.classifiers):
    lines.append("")
    lines.append("Recognition by the classifiers `%s` (motion-eval --train-classifiers; trained on the "
                 "training clips only): on the real test clips they recognise %s of the styles and %s "
                 "of the contents (the real line below)." % (
                     os.path.basename(args.classifiers),
                     percent(first["lines"][0].get("style_recognition", {}).get("rate")),
                     percent(first["lines"][0].get("content_recognition", {}).get("rate"))))
lines += ["", "| model | steps | training contexts | SCoeff (higher is better) | SC, cm (lower is better) "
          "| continuity, test windows | continuity, 20 s designed paths | test NLL per frame |",
          "| --- | --- | --- | --- | --- | --- | --- | --- |"]
for name, r, _ in models:
    t = r["table"]
    steps = r["model"].get("steps")
    lines.append("| %s | %s | %s | %s | %s ± %s | %s | %s | %s |" % (
        NAMES.get(name, name), "–" if steps is None else "{:,}".format(steps), contexts(r),
        cell(t["scoeff"]["model"], "%.3f"),
        cell(t["sc_cm"]["mean"]), cell(t["sc_cm"]["std"]), cell(t["continuity"]["test"], "%.4f"),
        cell(t["continuity"]["long"], "%.4f"), cell(t["nll"]["test"])))
t = first["table"]
lines.append("| real data (reference) | | | %s (normalised poses) | %s ± %s (two real takes) | | | |" % (
    cell(t["scoeff"]["reference"], "%.3f"), cell(t["sc_cm"]["reference"]["mean"]),
    cell(t["sc_cm"]["reference"]["std"])))
lines.append("| each test clip restyled with itself (%s) | | | | %s ± %s | | | |" % (
    NAMES.get(models[0][0]), cell(t["sc_cm"]["self"]["mean"]), cell(t["sc_cm"]["self"]["std"])))
lines.append("| FlowSMM in the paper | | | 0.88 | 1.82 ± 1.40 (unit not stated) | | 14.17 (a sum, not our mean) | |")
for name, r, _ in models:
    if r["options"].get("leave_out"):
        lines += ["", "%s: %s left out (%d test clips)." % (
            NAMES.get(name, name), ", ".join("`%s`" % c for c in r["options"]["leave_out"]), r["test"]["clips"])]
lines += ["", "SC over %d transfers (%d frames; the Xia clips are shorter than 160 frames, so each transfer is "
          "its whole content clip); its reference over %d pairs of real clips. NLL in nats per modelled frame, "
          "normalised units, on %d test windows." % (
              t["sc_cm"]["count"], t["sc_cm"]["frames"], t["sc_cm"]["reference"]["count"], t["nll"]["windows"])]

lines += ["", "## Motion", "",
          "| model | motion | motions | style recognised | content recognised | foot sliding, cm/s | "
          "bone-length deviation | jitter, m/s³ (× real) | below the floor, cm | frames with a planted foot | "
          "diversity, cm |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
WHAT = {"real": "real test clips", "generated": "generated along the test controls",
        "transferred": "style transfer (SC's pairs)", "long": "generated, 20 s designed paths",
        "long-footfixed": "the same after footfix"}


def motion_row(model, line):
    return "| %s | %s | %d | %s | %s | %s | %s%% | %s (× %s) | %s | %s | %s |" % (
        model, WHAT.get(line["name"], line["name"]), line["motions"],
        percent(line.get("style_recognition", {}).get("rate")),
        percent(line.get("content_recognition", {}).get("rate")), cell(line["foot_sliding_cm_s"], "%.1f"),
        cell(line["bone_deviation_percent"], "%.1f"), cell(line["jitter_m_s3"], "%.1f"),
        cell(line["jitter_ratio"]), cell(line["floor_penetration_cm"], "%.1f"), percent(line["planted_share"]),
        diversity_cell(line))


def diversity_cell(line):
    text = cell(line["diversity_cm"], "%.1f")
    if line.get("shifted_diversity_cm") is not None:
        text += " (%.1f)" % line["shifted_diversity_cm"]
    return text


lines.append(motion_row("real data", first["lines"][0]))
for name, r, _ in models:
    for line in r["lines"][1:]:
        lines.append(motion_row(NAMES.get(name, name), line))
shifted = any(line.get("shifted_diversity_cm") is not None for _, r, _ in models for line in r["lines"])
lines += ["", "Diversity: between the takes of one control; for the real clips, between test clips of the same "
          "style and content." + (" In brackets, with each pair compared at its best match in time, shifted by "
                                  "up to half a second (motion-eval(1))." if shifted else ""), "",
          "Plots: [train and test NLL](nll.png), [style codes](style-codes.png) (first two principal "
          "components of %s's codes of the test clips), [style recognition of generated motion](confusion.png) "
          "(%s, the classifier's confusion)." % (NAMES.get(models[0][0]), NAMES.get(models[0][0])), ""]
with open(os.path.join(args.out, "table.md"), "w") as f:
    f.write("\n".join(lines))

# NLL curves: the training NLL smoothed over 10 log lines, the test NLL as logged.
with open(os.path.join(args.out, "nll.dat"), "w") as f:
    blocks = 0
    for name, _, log_path in models:
        if not log_path or not os.path.exists(log_path):
            continue
        train, test = [], []
        with open(log_path) as log:
            for entry in map(json.loads, log):
                if entry.get("train_nll") is not None:
                    train.append((entry["step"], entry["train_nll"]))
                if entry.get("test_nll") is not None:
                    test.append((entry["step"], entry["test_nll"]))
        smoothed = [(train[i][0], sum(v for _, v in train[max(0, i - 9):i + 1]) / len(train[max(0, i - 9):i + 1]))
                    for i in range(len(train))]
        for series, points in (("train", smoothed), ("test", test)):
            if not points:
                continue
            f.write("%s\"%s, %s\" 0\n" % ("\n\n" if blocks else "", NAMES.get(name, name), series))
            f.writelines("%d %.4f\n" % p for p in points)
            blocks += 1

codes = first["style_codes"]
with open(os.path.join(args.out, "style-codes.dat"), "w") as f:
    for k, style in enumerate(codes["styles"]):
        points = [c["pca"] for c in codes["clips"] if c["style"] == style]
        if points:
            f.write("%s\"%s\" 0\n" % ("\n\n" if f.tell() else "", style))
            f.writelines("%.5f %.5f\n" % tuple(p) for p in points)

generated = next(line for line in first["lines"] if line["name"] == "generated")
recognition = generated.get("style_recognition")
with open(os.path.join(args.out, "confusion.dat"), "w") as f, \
        open(os.path.join(args.out, "confusion.tics"), "w") as tics:
    labels = recognition["labels"] if recognition else ["none"]
    matrix = recognition["confusion"] if recognition else [[0]]
    for i, row in enumerate(matrix):
        total = sum(row)
        for j, count in enumerate(row):
            f.write("%d %d %.4f %d\n" % (j, i, count / total if total else 0.0, count))
    names = ", ".join('"%s" %d' % (label, i) for i, label in enumerate(labels))
    tics.write("set xtics (%s) rotate by 45 right\nset ytics (%s)\n" % (names, names))
    tics.write("set xrange [-0.5:%g]\nset yrange [%g:-0.5]\n" % (len(labels) - 0.5, len(labels) - 0.5))

"""Figures like the paper's, from objmem's evaluation output (matplotlib).

    plot_results.py --open-ended sweep.json --out DIR   # objmem-lab evaluate open-ended --json
    plot_results.py --offline results.csv --out DIR     # objmem-lab evaluate offline --csv
    plot_results.py --lighting lighting.csv --out DIR   # objmem-lab evaluate lighting --csv

Writes PNG and SVG files into DIR and prints their names.
"""

import argparse
import csv
import json
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


# Each colour model's line style (the centred histogram solid).
MODEL_LINES = {"per_point": ":", "mean_color": "--",
               "uniform_histogram": "-.",
               "noise_floor_histogram": (0, (6, 1, 1, 1, 1, 1))}

def save(figure, out, name):
    figure.tight_layout()
    for extension in ("png", "svg"):
        path = os.path.join(out, "%s.%s" % (name, extension))
        figure.savefig(path, dpi=120)
        print(path)
    plt.close(figure)


def colour_name(result):
    """The colour series of a result: "hsv" for the paper's per_point,
    else "hsv mean_color" or "hsv histogram 8"."""
    name = result["color_space"]
    model = result.get("color_model", "per_point")
    if name != "none" and model != "per_point":
        name += " " + model
        if model.endswith("histogram"):
            name += " " + result["color_bins"]
    return name


def colour_models(results):
    """The colour models a sweep compares (shape-only results have none)."""
    return {r.get("color_model", "per_point") for r in results
            if r["color_space"] != "none"}


def by_space(sweep):
    spaces = defaultdict(list)
    for result in sweep:
        spaces[colour_name(result)].append(result)
    for results in spaces.values():
        results.sort(key=lambda r: r["color_weight"])
    return spaces


def models_vs_weight(sweep, out):
    """Every colour series' mean NLC, QCI, AIC and GCA against w, one panel
    per metric (when a sweep compares colour models)."""
    series = by_space(sweep)
    metrics = [("nlc", "learned categories (NLC)"),
               ("qci", "question/correction iterations (QCI)"),
               ("aic", "instances per category (AIC)"),
               ("gca", "global classification accuracy (GCA)")]
    figure, axes = plt.subplots(2, 2, figsize=(13, 9))
    styles = {"rgb": "r", "yuv": "g", "hsv": "b"}
    for axis, (metric, label) in zip(axes.flat, metrics):
        for name, results in sorted(series.items()):
            model = name.split(" ")[1] if " " in name else "per_point"
            line = MODEL_LINES.get(model, "-")
            axis.plot([r["color_weight"] for r in results],
                      [r[metric]["mean"] for r in results],
                      color=styles.get(name.split(" ")[0], "k"),
                      linestyle=line, marker=".",
                      label=name if name.count(" ") else name + " per_point")
        axis.set_xlabel("colour weight w")
        axis.set_ylabel(label)
    axes.flat[0].legend(fontsize="small", ncol=2)
    save(figure, out, "models_vs_weight")


def metric_vs_weight(sweep, metric, label, out, name):
    spaces = by_space(sweep)
    figure, axes = plt.subplots(1, len(spaces), figsize=(5 * len(spaces), 4), squeeze=False)
    for axis, (space, results) in zip(axes[0], sorted(spaces.items())):
        weights = [r["color_weight"] for r in results]
        data = [[e[metric] for e in r["experiments"]] for r in results]
        axis.boxplot(data, positions=range(len(weights)))
        axis.plot(range(len(weights)), [r[metric]["mean"] for r in results], "b-",
                  label="mean")
        axis.set_xticks(range(len(weights)))
        axis.set_xticklabels(["%.1f" % w for w in weights])
        axis.set_xlabel("colour weight w")
        axis.set_ylabel(label)
        axis.set_title("shape + %s" % space.upper())
        axis.legend(loc="lower center")
    save(figure, out, name)


def open_ended_figures(sweep, out):
    if len(colour_models(sweep)) > 1:
        models_vs_weight(sweep, out)
        return
    metric_vs_weight(sweep, "nlc", "learned categories (NLC)", out, "nlc_vs_weight")
    metric_vs_weight(sweep, "qci", "question/correction iterations (QCI)", out,
                     "qci_vs_weight")
    metric_vs_weight(sweep, "aic", "instances per category (AIC)", out, "aic_vs_weight")

    # GCA against the number of learned categories (the paper's last
    # figure): each colour space's best configuration, mean over experiments.
    figure, axis = plt.subplots(figsize=(6, 4))
    for space, results in sorted(by_space(sweep).items()):
        best = max(results, key=lambda r: (r["nlc"]["mean"], r["gca"]["mean"]))
        curves = [e.get("gca_by_categories", []) for e in best["experiments"]]
        length = max(len(c) for c in curves) if curves else 0
        means = []
        for k in range(length):
            values = [c[k] for c in curves if len(c) > k]
            means.append(sum(values) / len(values))
        axis.plot(range(1, length + 1), means, marker=".",
                  label="%s, w = %.1f" % (space.upper(), best["color_weight"]))
    axis.set_xlabel("learned categories")
    axis.set_ylabel("global classification accuracy")
    axis.legend()
    save(figure, out, "gca_vs_categories")

    # Protocol accuracy over the longest experiment of the best configuration.
    best = max(sweep, key=lambda r: (r["nlc"]["mean"], r["gca"]["mean"]))
    experiment = max(best["experiments"], key=lambda e: len(e.get("protocol_accuracy", [])))
    trace = experiment.get("protocol_accuracy", [])
    figure, axis = plt.subplots(figsize=(8, 3))
    if trace:
        axis.plot(range(1, len(trace) + 1), trace)
        axis.axhline(0.8, color="r", linestyle="--", label="threshold")
        axis.legend()
    else:
        axis.text(0.5, 0.5, "no question was asked (too few views)", ha="center")
    axis.set_xlabel("iteration")
    axis.set_ylabel("protocol accuracy")
    axis.set_title("%s, w = %.1f, seed %d" % (best["color_space"].upper(),
                                                best["color_weight"], experiment["seed"]))
    save(figure, out, "protocol_accuracy")

    # Stored instances per category: shape only, colour only, best mix.
    hsv = by_space(sweep).get("hsv") or next(iter(by_space(sweep).values()))
    chosen = [("shape only", min(hsv, key=lambda r: r["color_weight"])),
              ("colour only", max(hsv, key=lambda r: r["color_weight"])),
              ("best shape + colour", max(hsv, key=lambda r: (r["nlc"]["mean"],
                                                             -r["aic"]["mean"])))]
    figure, axes = plt.subplots(len(chosen), 1, figsize=(10, 3 * len(chosen)))
    for axis, (title, result) in zip(axes, chosen):
        categories = result["experiments"][0]["categories"]
        axis.bar([c["name"] for c in categories], [c["stored"] for c in categories])
        axis.set_ylabel("stored instances")
        axis.set_title("%s (w = %.1f), experiment 0" % (title, result["color_weight"]))
        axis.tick_params(axis="x", rotation=60)
    save(figure, out, "instances_per_category")


def offline_colour_models(rows, out):
    """Accuracy of every colour series at each weight, per sign mode."""
    bars = defaultdict(dict)
    for row in rows:
        bars[(row["sign_mode"], colour_name(row))][float(row["color_weight"])] = \
            float(row["accuracy"])
    modes = sorted({mode for mode, _ in bars})
    names = sorted({name for _, name in bars})
    weights = sorted({w for values in bars.values() for w in values})
    figure, axes = plt.subplots(len(modes), 1, figsize=(12, 4 * len(modes)),
                                squeeze=False)
    width = 0.8 / len(weights)
    for axis, mode in zip(axes[:, 0], modes):
        for k, w in enumerate(weights):
            axis.bar([i + k * width for i in range(len(names))],
                     [bars[(mode, name)].get(w, 0) for name in names], width,
                     label="w = %.1f" % w)
        axis.set_xticks([i + width * (len(weights) - 1) / 2 for i in range(len(names))])
        axis.set_xticklabels([n if " " in n else n + " per_point" for n in names],
                             rotation=40, ha="right", fontsize="small")
        low = min(v for (m, _), values in bars.items() if m == mode
                  for v in values.values())
        axis.set_ylim(max(0.0, low - 0.02), 1.0)
        axis.set_ylabel("10-fold accuracy")
        axis.set_title("GOOD-15 (%s), Manhattan" % mode)
        axis.legend(fontsize="small", loc="upper left", ncol=3)
    save(figure, out, "offline_colour_models")


def offline_figures(rows, out):
    if len(colour_models(rows)) > 1:
        offline_colour_models(rows, out)
        return
    curves = defaultdict(list)
    for row in rows:
        if row["descriptor"] == "good":
            curves[(row["distance"], row["sign_mode"])].append(
                (int(row["bins"]), float(row["accuracy"])))
    figure, axis = plt.subplots(figsize=(8, 5))
    for (distance, mode), points in sorted(curves.items()):
        points.sort()
        axis.plot([p[0] for p in points], [p[1] for p in points], marker="o",
                  label=distance + ("" if mode == "reference" else " (per_axis)"))
    axis.set_xlabel("GOOD bins")
    axis.set_ylabel("10-fold accuracy")
    axis.legend(fontsize="small", ncol=2)
    save(figure, out, "offline_good_bins")


def lighting_figures(rows, out):
    """Accuracy against each change's strength, a line per colour series,
    a panel per change."""
    changes = []
    for row in rows:
        if row["change"] not in changes:
            changes.append(row["change"])
    figure, axes = plt.subplots(1, len(changes), figsize=(5.5 * len(changes), 5),
                                squeeze=False)
    styles = {"rgb": "r", "yuv": "g", "hsv": "b", "none": "k"}
    for axis, change in zip(axes[0], changes):
        series = defaultdict(list)
        for row in rows:
            if row["change"] == change:
                series[row["colour"]].append((float(row["strength"]),
                                              float(row["accuracy"])))
        for name, points in sorted(series.items()):
            points.sort()
            model = name.split(" ")[1] if " " in name else ""
            line = MODEL_LINES.get(model, "-")
            axis.plot([p[0] for p in points], [p[1] for p in points],
                      color=styles.get(name.split(" ")[0], "k"),
                      linestyle=line, marker=".",
                      label="shape only" if name == "none" else name)
        axis.set_xlabel({"brightness": "brightness factor k",
                         "temperature": "colour temperature t (< 0 cool, > 0 warm)",
                         "lamp": "lamp strength s",
                         "noise": "noise sigma"}.get(change, change))
        axis.set_ylabel("10-fold accuracy")
        axis.set_title(change)
    axes[0][0].legend(fontsize="small")
    save(figure, out, "lighting")


def scene_figure(scene, out):
    """A rendered table-top frame with each found object's box and label."""
    import numpy as np
    width, height = scene["width"], scene["height"]
    image = np.array(scene["rgb"], dtype=np.uint8).reshape(height, width, 3)
    figure, axis = plt.subplots(figsize=(8, 6))
    axis.imshow(image)
    edges = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7),
             (0, 4), (1, 5), (2, 6), (3, 7)]
    for item in scene["objects"]:
        pixels = [(scene["fx"] * x / z + scene["cx"],
                   scene["fy"] * y / z + scene["cy"])
                  for x, y, z in item["corners"]]
        for a, b in edges:
            axis.plot([pixels[a][0], pixels[b][0]],
                      [pixels[a][1], pixels[b][1]], "-", color="yellow",
                      linewidth=1)
        top = min(pixels, key=lambda p: p[1])
        axis.text(top[0], top[1] - 4, item["label"] or "unknown",
                  color="black", backgroundcolor="yellow", fontsize=8,
                  ha="center")
    axis.set_axis_off()
    axis.set_title("objmem-lab evaluate scenes: a synthetic frame, objects found "
                   "and recognized")
    save(figure, out, "scene")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--open-ended")
    parser.add_argument("--offline")
    parser.add_argument("--lighting")
    parser.add_argument("--scene")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.open_ended:
        with open(args.open_ended) as f:
            data = json.load(f)
        open_ended_figures(data["sweep"] if "sweep" in data else [data], args.out)
    if args.offline:
        with open(args.offline) as f:
            offline_figures(list(csv.DictReader(f)), args.out)
    if args.lighting:
        with open(args.lighting) as f:
            lighting_figures(list(csv.DictReader(f)), args.out)
    if args.scene:
        with open(args.scene) as f:
            scene_figure(json.load(f), args.out)


if __name__ == "__main__":
    main()

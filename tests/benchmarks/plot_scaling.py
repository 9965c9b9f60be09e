"""Plots scaling_benchmarks.sh's sizes.csv and robots.csv (matplotlib).

    plot_scaling.py DIR    # writes DIR/scaling_*.png and .svg
"""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def save(figure, out, name):
    figure.tight_layout()
    for extension in ("png", "svg"):
        path = os.path.join(out, "%s.%s" % (name, extension))
        figure.savefig(path, dpi=120)
        print(path)
    plt.close(figure)


def curves(out, name, x, series, xlabel, ylabel, log_x=10, title=None):
    """One log-log figure: series is [(values, style, label)]."""
    figure, axis = plt.subplots(figsize=(6, 4))
    for values, style, label in series:
        axis.plot(x, values, style, label=label)
    axis.set_xscale("log", base=log_x)
    if log_x == 10:
        axis.set_yscale("log")
    axis.set_xlabel(xlabel)
    axis.set_ylabel(ylabel)
    if title:
        axis.set_title(title)
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
    save(figure, out, name)


def main(out):
    sizes = rows(os.path.join(out, "sizes.csv"))
    n = [r["instances"] for r in sizes]
    column = lambda key, scale=1.0: [r[key] * scale for r in sizes]  # noqa: E731
    curves(out, "scaling_latency", n, [
        (column("lone_p50_ms"), "o-", "1 robot, p50"),
        (column("lone_p99_ms"), "o--", "1 robot, p99"),
        (column("recognize_p50_ms"), "s-", "16 robots, p50"),
        (column("recognize_p99_ms"), "s--", "16 robots, p99"),
    ], "instances in memory", "Recognize latency (ms)")
    curves(out, "scaling_throughput", n, [
        (column("empty_per_s"), "o-", "empty call (health Check)"),
        (column("recognize_per_s"), "s-", "Recognize"),
        (column("stream_per_s"), "^-", "RecognizeStream"),
    ], "instances in memory", "calls/s, 16 robots")
    curves(out, "scaling_rss", n, [
        (column("rss_bytes", 1e-6), "o-", "server RSS"),
        (column("descriptor_bytes", 1e-6), "s-", "raw descriptors"),
        (column("descriptor_bytes", 1.5e-6), ":", "1.5 × raw"),
    ], "instances in memory", "MB")
    robots = rows(os.path.join(out, "robots.csv"))
    if robots:
        k = [r["robots"] for r in robots]
        curves(out, "scaling_robots", k, [
            ([r["empty_per_s"] for r in robots], "o-", "empty call"),
            ([r["recognize_per_s"] for r in robots], "s-", "Recognize"),
        ], "robots (closed loop)", "calls/s", log_x=2,
            title="%d instances" % robots[0]["instances"])


if __name__ == "__main__":
    main(sys.argv[1])

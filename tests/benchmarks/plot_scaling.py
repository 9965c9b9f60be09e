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


def main(out):
    sizes = rows(os.path.join(out, "sizes.csv"))
    n = [r["instances"] for r in sizes]

    figure, axis = plt.subplots(figsize=(6, 4))
    axis.plot(n, [r["lone_p50_ms"] for r in sizes], "o-", label="1 robot, p50")
    axis.plot(n, [r["lone_p99_ms"] for r in sizes], "o--", label="1 robot, p99")
    axis.plot(n, [r["recognize_p50_ms"] for r in sizes], "s-", label="16 robots, p50")
    axis.plot(n, [r["recognize_p99_ms"] for r in sizes], "s--", label="16 robots, p99")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlabel("instances in memory")
    axis.set_ylabel("Recognize latency (ms)")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
    save(figure, out, "scaling_latency")

    figure, axis = plt.subplots(figsize=(6, 4))
    axis.plot(n, [r["empty_per_s"] for r in sizes], "o-", label="empty call (health Check)")
    axis.plot(n, [r["recognize_per_s"] for r in sizes], "s-", label="Recognize")
    axis.plot(n, [r["stream_per_s"] for r in sizes], "^-", label="RecognizeStream")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlabel("instances in memory")
    axis.set_ylabel("calls/s, 16 robots")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
    save(figure, out, "scaling_throughput")

    figure, axis = plt.subplots(figsize=(6, 4))
    axis.plot(n, [r["rss_bytes"] / 1e6 for r in sizes], "o-", label="server RSS")
    axis.plot(n, [r["descriptor_bytes"] / 1e6 for r in sizes], "s-", label="raw descriptors")
    axis.plot(n, [1.5 * r["descriptor_bytes"] / 1e6 for r in sizes], ":", label="1.5 × raw")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlabel("instances in memory")
    axis.set_ylabel("MB")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
    save(figure, out, "scaling_rss")

    robots = rows(os.path.join(out, "robots.csv"))
    if robots:
        figure, axis = plt.subplots(figsize=(6, 4))
        k = [r["robots"] for r in robots]
        axis.plot(k, [r["empty_per_s"] for r in robots], "o-", label="empty call")
        axis.plot(k, [r["recognize_per_s"] for r in robots], "s-", label="Recognize")
        axis.set_xscale("log", base=2)
        axis.set_xlabel("robots (closed loop)")
        axis.set_ylabel("calls/s")
        axis.set_title("%d instances" % robots[0]["instances"])
        axis.grid(True, which="both", alpha=0.3)
        axis.legend()
        save(figure, out, "scaling_robots")


if __name__ == "__main__":
    main(sys.argv[1])

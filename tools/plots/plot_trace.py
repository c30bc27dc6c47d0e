#!/usr/bin/python3
"""Plots what `agi trace report` found in an execution trace.

usage: /usr/bin/python3 rt_tools/plot_trace.py DIR
  reads  DIR/stage_durations.csv (stage,duration_ns) and DIR/command_chain.csv (one row per command id: simulated
         times of the command, low-level controller receive, motor command and thrust reached; wall durations)
  writes DIR/trace_latency.png      latency histograms per stage (wall) and per part of the command chain
         DIR/command_to_thrust.png  command-to-thrust latency of every command over the flight, and a timing
                                    diagram of a short window: each command's send, receive, motors and thrust
                                    on simulated time, the events of one command linked
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STAGES = ["tick", "estimate", "guard", "sampler", "outer", "inner"]


def nearest_rank(sorted_values, p):
    if not sorted_values:
        return float("nan")
    r = max(1, min(len(sorted_values), math.ceil(p / 100.0 * len(sorted_values) - 1e-9)))
    return sorted_values[r - 1]


def histogram(ax, values, title, unit, scale):
    ax.set_title(title, fontsize=9)
    if not values:
        ax.text(0.5, 0.5, "no samples", ha="center", va="center", transform=ax.transAxes)
        ax.set_xticks([])
        ax.set_yticks([])
        return
    v = sorted(x / scale for x in values)
    counts, _, _ = ax.hist(v, bins=60, color="C0", alpha=0.8)
    nonzero = [c for c in counts if c > 0]
    if nonzero and max(nonzero) > 20 * min(nonzero):
        ax.set_yscale("log")  # the tail is what matters, and it is rare
    for p, style in ((50, "-"), (99, "--"), (99.9, ":")):
        x = nearest_rank(v, p)
        ax.axvline(x, color="C3", ls=style, lw=1, label=f"p{p:g} {x:.3g}")
    ax.set_xlabel(unit, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7, title=f"n={len(v)} max {v[-1]:.3g}", title_fontsize=7)


def optional(row, key):
    s = row.get(key, "")
    return float(s) if s not in ("", None) else None


def main(out_dir):
    stages = {s: [] for s in STAGES}
    with open(f"{out_dir}/stage_durations.csv") as f:
        for row in csv.DictReader(f):
            stages.setdefault(row["stage"], []).append(int(row["duration_ns"]))
    with open(f"{out_dir}/command_chain.csv") as f:
        chain = list(csv.DictReader(f))

    def diffs(a, b, rows=chain):
        out = []
        for r in rows:
            x, y = optional(r, a), optional(r, b)
            if x is not None and y is not None:
                out.append(y - x)
        return out

    est_cmd = [float(r["estimate_to_command_ns"]) for r in chain if r["estimate_to_command_ns"]]
    cmd_send = [float(r["command_to_send_ns"]) for r in chain if r["command_to_send_ns"]]
    send_llc = diffs("command_sim_ns", "llc_sim_ns")
    cmd_thrust = diffs("command_sim_ns", "thrust_sim_ns")
    serial_tx = [float(r["serial_tx_ns"]) for r in chain if r.get("serial_tx_ns")]

    fig, axes = plt.subplots(2, 5, figsize=(20, 7.5))
    for ax, name in zip(axes[0], STAGES[:5]):
        histogram(ax, stages.get(name, []), f"{name} (wall)", "us", 1e3)
    histogram(axes[1][0], stages.get("inner", []), "inner (wall)", "us", 1e3)
    histogram(axes[1][1], est_cmd, "estimate to command (wall)", "us", 1e3)
    histogram(axes[1][2], cmd_send, "command to bridge send (wall)", "us", 1e3)
    if serial_tx and not send_llc:  # a vehicle elsewhere: no simulated link, the serial transfer instead
        histogram(axes[1][3], serial_tx, "serial tx: queued to written (wall)", "us", 1e3)
    else:
        histogram(axes[1][3], send_llc, "send to low-level controller (sim)", "ms", 1e6)
    histogram(axes[1][4], cmd_thrust, "command to thrust (sim)", "ms", 1e6)
    fig.suptitle("stage and command-chain latencies", fontsize=11)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/trace_latency.png", dpi=80)
    plt.close(fig)

    fig, ax = plt.subplots(2, 1, figsize=(14, 8))
    reached = [r for r in chain if optional(r, "thrust_sim_ns") is not None and optional(r, "command_sim_ns") is not None]
    t = [float(r["command_sim_ns"]) / 1e9 for r in reached]
    lat = [(float(r["thrust_sim_ns"]) - float(r["command_sim_ns"])) / 1e6 for r in reached]
    if reached:
        ax[0].plot(t, lat, ".", ms=2, color="C0", label="command to thrust")
        s = sorted(lat)
        for p, style in ((50, "-"), (99, "--")):
            ax[0].axhline(nearest_rank(s, p), color="C3", ls=style, lw=1, label=f"p{p} {nearest_rank(s, p):.3f} ms")
        ax[0].legend(fontsize=8)
    else:
        ax[0].text(0.5, 0.5, "no command reached its thrust", ha="center", va="center", transform=ax[0].transAxes)
    ax[0].set_xlabel("command time (simulated) [s]")
    ax[0].set_ylabel("command to thrust [ms]")
    ax[0].set_title("command-to-thrust latency over the flight")

    # Timing diagram: a window of ~0.2 s from the middle of the commands that reached their thrust.
    rows = ["command", "low-level receive", "motor command", "thrust reached"]
    keys = ["command_sim_ns", "llc_sim_ns", "motor_sim_ns", "thrust_sim_ns"]
    if reached:
        mid = float(reached[len(reached) // 2]["command_sim_ns"])
        window = [r for r in chain if optional(r, "command_sim_ns") is not None and
                  mid <= float(r["command_sim_ns"]) < mid + 0.2e9]
        for r in window[:: max(1, len(window) // 40)]:
            xs, ys = [], []
            for y, k in enumerate(keys):
                v = optional(r, k)
                if v is not None:
                    xs.append(v / 1e9)
                    ys.append(len(keys) - 1 - y)
            ax[1].plot(xs, ys, "-", color="0.7", lw=0.6)
        for y, k in enumerate(keys):
            xs = [optional(r, k) / 1e9 for r in window if optional(r, k) is not None]
            ax[1].plot(xs, [len(keys) - 1 - y] * len(xs), "|", ms=12, mew=1.5, color=f"C{y}", label=rows[y])
        ax[1].set_yticks(range(len(keys)))
        ax[1].set_yticklabels(list(reversed(rows)))
        ax[1].set_title("commanded vs reached: a 0.2 s window (grey lines link one command's events)")
    ax[1].set_xlabel("simulated time [s]")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/command_to_thrust.png", dpi=80)
    plt.close(fig)
    print(f"{out_dir}/trace_latency.png {out_dir}/command_to_thrust.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])

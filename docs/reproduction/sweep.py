#!/usr/bin/env python3
"""The protocol sweep of docs/reproduction.md: `friq study` over a small grid of the protocol
choices the paper leaves open, each cell scored against the paper's Table 11 and Table 4.

Grid (every combination; the rest is profile `paper`):
  stop     the stop criterion's Q tolerance (`run.stop_q_tolerance`) with FRIRL's criterion: 500
           (FRIRL), 50, 0.05 (the paper's "e.g. 0.05")
  step     the step reward outside the goal (`mountain_car.step_reward`): -10 (FRIRL), -1, 0
  goal     the goal reward g_max (`mountain_car.goal_reward`): 100 (the paper), 1000 (FRIRL)
  starts   per-run start positions, velocity 0: uniform in [-0.6, -0.4] (Gymnasium's reset),
           uniform in [-1.2, 0.3] ("different initial state space positions")
plus the paper's own rule (`run.stop = "paper"`: tolerance 0.05 "through some episodes", K = 3
or 5 in a row, no repeat) with step reward -10, both goal rewards and both start ranges; and two
readings of "convergence rate": the first successful episode (`first`, the same runs for
every stop value) and the episodes until the stop criterion (`stop`).

Score of a cell (lower is better), from friq's Kaplan-Meier medians (a median not reached counts
as the episode cap): T11 = root mean square over the four expert cases of
ln((case / empty) / (paper case / paper empty)), with the paper's stated averages; T4 = the same
over Table 4's six eta values of ln((eta / eta 0.75) / (paper eta / paper 0.75)); score = T11 + T4.
Also shown: Kendall's tau between the five cases' order and the paper's, and scale =
ln(empty / 28.3).

    python3 docs/reproduction/sweep.py [--runs 100] [--jobs 2] [--friq target/release/friq] [--keep DIR]

prints the table in Markdown (run from the repository root after `cargo build --release`).
"""
import argparse, itertools, math, os, re, subprocess, sys, tempfile

PAPER_11 = {"empty": 28.3, "proper": 10.0, "fragment": 14.4, "partially_incorrect": 11.7, "random": 26.6}
PAPER_4 = {1.0: 23.0, 0.75: 23.0, 0.6: 30.0, 0.37: 29.0, 0.075: 25.0, 0.00015: 27.0}
GRID = {
    "stop": [500.0, 50.0, 0.05],
    "step": [-10.0, -1.0, 0.0],
    "goal": [100.0, 1000.0],
    "starts": [(-0.6, -0.4), (-1.2, 0.3)],
}


PAPER_RULE = [("paper", k) for k in (3, 5)]


def cells():
    """(stop, step, goal, starts): FRIRL's criterion at a tolerance, or ("paper", K)."""
    full = list(itertools.product(*GRID.values()))
    paper = itertools.product(PAPER_RULE, [-10.0], GRID["goal"], GRID["starts"])
    return full + list(paper)


def profile(base, stop, step, goal):
    if isinstance(stop, tuple):
        base = base.replace("[run]\n", f"[run]\nstop = \"paper\"\nstop_episodes = {stop[1]}\n", 1)
        stop = 0.05
    text = re.sub(r"^stop_q_tolerance = .*$", f"stop_q_tolerance = {stop}", base, flags=re.M)
    text = re.sub(r"^step_reward = .*$", f"step_reward = {step}", text, flags=re.M)
    return re.sub(r"^goal_reward = .*$", f"goal_reward = {goal}", text, flags=re.M)


def median(cell, cap):
    """A Kaplan-Meier median cell of summary.md ('53.0 [35.0, 79.0]' or '> 999 ...')."""
    cell = cell.strip()
    return float(cap) if cell.startswith(">") else float(cell.split()[0])


def medians(summary, cap):
    """{row name: (first success, stop criterion)} of both tables."""
    out = {}
    for line in summary.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 7 or cells[0] in ("case", "η") or cells[0].startswith("-"):
            continue
        name = cells[0]
        # Table 4 rows have Q_init in their second column.
        first, stop = (cells[2], cells[5]) if name[0].isdigit() else (cells[1], cells[4])
        key = float(name) if name[0].isdigit() else name
        out[key] = (median(first, cap), median(stop, cap))
    return out


def kendall(a, b):
    pairs = list(itertools.combinations(range(len(a)), 2))
    s = sum(math.copysign(1, (a[i] - a[j]) * (b[i] - b[j])) if (a[i] - a[j]) * (b[i] - b[j]) else 0 for i, j in pairs)
    return s / len(pairs)


def score(m, k):
    """(score, T11, T4, tau, scale) for reading k (0 first success, 1 stop) of medians m."""
    empty = m["empty"][k]
    t11 = [math.log((m[c][k] / empty) / (PAPER_11[c] / PAPER_11["empty"])) for c in PAPER_11 if c != "empty"]
    base = m[0.75][k]
    t4 = [math.log((m[e][k] / base) / (PAPER_4[e] / PAPER_4[0.75])) for e in PAPER_4]
    rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
    tau = kendall([m[c][k] for c in PAPER_11], list(PAPER_11.values()))
    return rms(t11) + rms(t4), rms(t11), rms(t4), tau, math.log(empty / PAPER_11["empty"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--friq", default="target/release/friq")
    ap.add_argument("--keep", help="keep every cell's study directory here")
    args = ap.parse_args()
    base = open("fixtures/profiles/paper.toml").read()
    cap = int(re.search(r"^max_episodes = (\d+)", base, re.M).group(1))
    work = args.keep or tempfile.mkdtemp(prefix="friq-sweep-")
    os.makedirs(work, exist_ok=True)
    rows = []
    for stop, step, goal, starts in cells():
        label = f"paper{stop[1]}" if isinstance(stop, tuple) else stop
        name = f"stop{label}_step{step}_goal{goal}_starts{starts[0]}_{starts[1]}"
        path = os.path.join(work, name + ".toml")
        text = profile(base, stop, step, goal)
        out = os.path.join(work, name)
        # With --keep, a cell whose profile and run count are unchanged is not run again.
        stamp = os.path.join(out + ".runs")
        kept = os.path.exists(path) and open(path).read() == text and os.path.exists(stamp) \
            and open(stamp).read() == str(args.runs)
        if not kept:
            open(path, "w").write(text)
            cmd = [args.friq, "study", "--runs", str(args.runs), "--jobs", str(args.jobs), "--config", path,
                   "--start-min", str(starts[0]), "--start-max", str(starts[1]), "--out", out]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            open(stamp, "w").write(str(args.runs))
        m = medians(open(os.path.join(out, "summary.md")).read(), cap)
        for k, reading in enumerate(["first", "stop"]):
            if reading == "first" and stop != GRID["stop"][0]:
                continue  # the first success does not depend on the stop criterion
            rule = f"paper, K = {stop[1]}, 0.05" if isinstance(stop, tuple) else f"FRIRL, {stop:g}"
            rows.append((score(m, k), reading, rule if reading == "stop" else "–", step, goal, starts, m, k))
        print(f"done {name}", file=sys.stderr)
    rows.sort(key=lambda r: r[0][0])
    print(f"{args.runs} runs per configuration; medians in episodes (Kaplan–Meier, cap {cap}).\n")
    print("| rank | reading | stop rule, tolerance | step reward | goal reward | starts | score | T11 | T4 | τ (5 cases) | scale | empty | proper | fragment | partially incorrect | random | Table 4: η 1 / 0.6 / 0.37 / 0.075 / 0.00015 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for rank, ((s, t11, t4, tau, scale), reading, stop, step, goal, starts, m, k) in enumerate(rows, 1):
        cases = " | ".join(f"{m[c][k]:g}" for c in PAPER_11)
        sweep = " / ".join(f"{m[e][k]:g}" for e in PAPER_4 if e != 0.75)
        print(f"| {rank} | {reading} | {stop} | {step:g} | {goal:g} | [{starts[0]}, {starts[1]}] | {s:.3f} | {t11:.3f} | {t4:.3f} | {tau:+.2f} | {scale:+.2f} | {cases} | {sweep} |")
    print(f"| paper | | | | 100 | | 0 | 0 | 0 | +1.00 | 0 | " + " | ".join(f"{v:g}" for v in PAPER_11.values()) + " | " + " / ".join(f"{PAPER_4[e]:g}" for e in PAPER_4 if e != 0.75) + " |")


if __name__ == "__main__":
    main()

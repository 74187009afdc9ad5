#!/usr/bin/env python3
"""An independent check of docs/reproduction.md's eq. (9) finding, written apart from friq's code.

The mountain car of fixtures/profiles/paper.toml, its 10 x 6 observation grid (FRIRL's
round-to-grid), the 41-point universes (a state and a rule match when they lie on the same
universe point in every dimension, ties to the lower point) and the expert files of
fixtures/expert/. Prints, per expert file:
  * of 101 starts evenly over [-0.6, -0.4] (velocity 0), those whose whole episode (1000 steps)
    the expert rules decide: no learning can change them;
  * with an energy-pumping controller (push the way the quantized velocity points) wherever no
    expert rule sits, the starts of 21 that reach the goal, and which single rule, removed, lets
    more of them;
and with --search, whether any choice of actions off the expert rules reaches the goal from
(-0.5, 0) (breadth-first over states rounded to 2e-4 x 2e-5; minutes for partially_incorrect).
Run from the repository root: python3 docs/reproduction/eq9.py [--search]
"""
import math, re, sys

CAR = dict(force=0.001, gravity=-0.0025, freq=3.0, friction=0.999, vmax=0.07, xmin=-1.5, goal=0.45)
GX = [-1.5, -1.295, -1.09, -0.885, -0.68, -0.475, -0.27, -0.065, 0.14, 0.345]
GV = [-0.07, -0.042, -0.014, 0.014, 0.042, 0.07]
CASES = ["proper", "fragment", "partially_incorrect", "random"]


def round_half_away(y):
    return math.floor(y + 0.5) if y >= 0 else -math.floor(-y + 0.5)


def quantize(x, grid):
    step = grid[1] - grid[0]
    i = round_half_away((x + abs(grid[0])) / step)
    return grid[max(0, min(len(grid) - 1, i))]


def universe_point(x, n, h):
    return math.ceil((x + (n - 1) * h / 2) / h - 0.5)


def cell(x, v):
    return universe_point(x, 41, 0.1), universe_point(v, 41, 0.005)


def expert_rules(case):
    text = open(f"fixtures/expert/{case}.toml").read()
    rules = []
    for block in re.split(r"^\[\[rule\]\]\s*$", text, flags=re.M)[1:]:
        get = lambda k: float(re.search(rf"^{k}\s*=\s*(\S+)", block, re.M).group(1))
        rules.append((get("position"), get("velocity"), get("action")))
    return rules


def table(rules):
    cells = {}
    for x, v, a in rules:
        cells.setdefault(cell(x, v), a)  # the first rule in file order wins
    return cells


def step(x, v, a):
    v = ((v + CAR["force"] * a) + CAR["gravity"] * math.cos(CAR["freq"] * x)) * CAR["friction"]
    v = max(-CAR["vmax"], min(CAR["vmax"], v))
    x = x + v
    if x <= CAR["xmin"]:
        x, v = CAR["xmin"], 0.0
    return x, v


def observed(x, v):
    return cell(quantize(x, GX), quantize(v, GV))


def decided_whole(cells, x, v, steps=1000):
    for _ in range(steps):
        c = observed(x, v)
        if c not in cells:
            return False
        x, v = step(x, v, cells[c])
        if x >= CAR["goal"]:
            return False
    return True


def pumped(cells, x, v, steps=1000):
    for t in range(steps):
        c = observed(x, v)
        a = cells[c] if c in cells else (1.0 if quantize(v, GV) > 0 else -1.0)
        x, v = step(x, v, a)
        if x >= CAR["goal"]:
            return t + 1
    return None


def search(cells, x0, v0, steps=1000, rx=2e-4, rv=2e-5):
    front = {(round(x0 / rx), round(v0 / rv)): (x0, v0)}
    seen = set(front)
    for t in range(steps):
        nxt = {}
        for x, v in front.values():
            c = observed(x, v)
            for a in [cells[c]] if c in cells else [-1.0, 0.0, 1.0]:
                x2, v2 = step(x, v, a)
                if x2 >= CAR["goal"]:
                    return t + 1
                k = (round(x2 / rx), round(v2 / rv))
                if k not in seen:
                    seen.add(k)
                    nxt[k] = (x2, v2)
        front = nxt
    return None


for case in CASES:
    rules = expert_rules(case)
    cells = table(rules)
    whole = sum(decided_whole(cells, -0.6 + 0.2 * k / 100, 0.0) for k in range(101))
    starts = [-0.6 + 0.2 * k / 20 for k in range(21)]
    reached = sum(pumped(cells, s, 0.0) is not None for s in starts)
    line = f"{case}: whole episodes decided by the experts {whole}/101; pumping elsewhere reaches the goal {reached}/21"
    better = []
    for i, (x, v, a) in enumerate(rules):
        without = table(rules[:i] + rules[i + 1:])
        n = sum(pumped(without, s, 0.0) is not None for s in starts)
        if n > reached:
            better.append(f"without rule {i + 1} ({x:g}, {v:g}) -> {a:g}: {n}/21")
    print(line + ("; " + "; ".join(better) if better else ""))
    if "--search" in sys.argv:
        print(f"  any actions off the expert rules, from (-0.5, 0): goal after {search(cells, -0.5, 0.0)} steps (None: never)")
print(f"no expert rules: pumping from (-0.5, 0) reaches the goal after {pumped({}, -0.5, 0.0)} steps")

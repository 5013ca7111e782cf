"""Fuzz every command with mutated instance and plan files, one subprocess per case.

Each case mutates a bundled instance or a solved plan (``tests/fuzz_corpus.py``: wrong types
at every field, NaN and infinities, huge numbers and sizes, deep nesting, unicode, truncated
or damaged text) and runs one of ``solve``, ``check``, ``render``, ``classify``, ``robots``
or ``roadmap`` on it as ``python -m rearrange ...``.  Every case must hold the package's
promises (docs/input_limits.md):

* exit code 0, 1 or 2; never a traceback;
* exit 2: exactly one stderr line, naming a file the command was given;
* on an error nothing is written (no output file, no temporary left beside it);
* wall time at most the command's ``--time-limit`` + 1 s, measured from before the process
  starts: the budget counts from the process's start, imports included (the start-up of a
  valid file is reported beside, for scale);
* peak memory (the child's maximum resident set) at most ``--max-rss`` MB.

Usage: ``python benchmarks/fuzz.py [--cases 1200] [--jobs 2] [--time-limit 2]``; writes
``benchmarks/results/fuzz.md`` and ``fuzz.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from fuzz_corpus import CORPUS, PLAN_OF, mutate, solved_plans  # noqa: E402

COMMANDS = {  # kind -> commands a mutated instance is given to
    "grid-push": ["solve", "check", "render", "classify"],
    "multirobot-boxes": ["solve", "check", "render", "robots"],
    "pebble-shelf": ["solve", "check", "render", "roadmap"],
}


def run_case(argv, env, kill_after):
    """``(exit code, stdout, stderr, wall seconds, peak RSS MB)`` of one subprocess."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t = time.perf_counter()
        p = subprocess.Popen([sys.executable, "-m", "rearrange", *argv], stdout=out,
                             stderr=err, env=env, cwd=env["FUZZ_CWD"])
        deadline = t + kill_after
        while True:
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                p.kill()
                pid, status, usage = os.wait4(p.pid, 0)
                break
            time.sleep(0.02)
        took = time.perf_counter() - t
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return (p.returncode, out.read().decode("utf-8", "replace"),
                err.read().decode("utf-8", "replace"), took, usage.ru_maxrss / 1024)


def make_cases(n, plans, rng, time_limit):
    cases = []
    names = sorted(CORPUS)
    for k in range(n):
        if k % 3 == 2:  # a mutated plan, checked (or drawn) against its instance
            kind = rng.choice(sorted(PLAN_OF))
            inst = CORPUS[PLAN_OF[kind]][0]
            text, what = mutate(plans[kind].read_text(), rng)
            cmd = rng.choice(["check", "check", "render"])
            cases.append({"kind": kind, "target": "plan", "command": cmd, "text": text,
                          "what": what, "instance": str(inst)})
            continue
        name = rng.choice(names)
        inst, kind = CORPUS[name]
        text, what = mutate(inst.read_text(), rng)
        cases.append({"kind": kind, "target": "instance", "command":
                      rng.choice(COMMANDS[kind]), "text": text, "what": what,
                      "plan": str(plans[kind])})
    return cases


def argv_of(case, folder, time_limit):
    """The command line of a case; ``(argv, files given, output file or None, budget)``."""
    f = folder / ("plan.json" if case["target"] == "plan" else "inst.json")
    f.write_text(case["text"], encoding="utf-8", errors="surrogatepass")
    tl = ["--time-limit", str(time_limit)]
    out = None
    c = case["command"]
    if case["target"] == "plan":
        if c == "render":
            out = folder / "out.png"
            return ["render", case["instance"], str(f), "--out", str(out), *tl], [f], out, \
                time_limit
        return ["check", case["instance"], str(f), *tl], [f], None, time_limit
    if c == "solve":
        out = folder / "out.json"
        return ["solve", str(f), "--quiet", "--out", str(out), *tl], [f], out, time_limit
    if c == "check":
        return ["check", str(f), case["plan"], *tl], [f, case["plan"]], None, time_limit
    if c == "render":
        out = folder / "out.png"
        return ["render", str(f), "--out", str(out), *tl], [f], out, time_limit
    if c == "classify":
        return ["classify", str(f), *tl], [f], None, time_limit
    if c == "robots":
        return ["robots", str(f), "--min", "--quiet", *tl], [f], None, time_limit
    return ["roadmap", str(f), "--quiet", "--cache", str(folder / "cache"), *tl], [f], None, \
        time_limit


def judge(case, result, files, out, budget, folder, max_rss):
    code, stdout, err, took, rss = result
    bad = []
    if code not in (0, 1, 2):
        bad.append(f"exit {code}")
    if "Traceback" in err:
        bad.append("traceback")
    if code == 2:
        lines = err.strip().splitlines()
        if len(lines) != 1:
            bad.append(f"{len(lines)} stderr lines")
        elif not any(str(f) in lines[0] for f in files):
            bad.append("error names no file")
    if out is not None and code == 2 and Path(out).exists():
        bad.append("wrote output on error")
    if any(".tmp" in p.name for p in folder.iterdir()):
        bad.append("temporary left")
    if budget is not None and took > budget + 1:
        bad.append(f"time {took:.1f}s")
    if rss > max_rss:
        bad.append(f"memory {rss:.0f} MB")
    return bad


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=1200)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=2.0)
    ap.add_argument("--max-rss", type=float, default=1024.0, metavar="MB")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "fuzz"))
    args = ap.parse_args(argv)
    command = "python benchmarks/fuzz.py " + " ".join(argv if argv is not None else sys.argv[1:])
    base = Path(tempfile.mkdtemp(prefix="rearrange-fuzz-"))
    env = dict(os.environ, PYTHONPATH=str(ROOT), REARRANGE_CACHE=str(base / "cache"),
               FUZZ_CWD=str(base))
    plans = solved_plans(base, run=lambda a: subprocess.call(
        [sys.executable, "-m", "rearrange", *a], env=env, stdout=subprocess.DEVNULL))
    # start-up: the whole process on a valid file, the floor every case pays
    startup = min(run_case(["check", str(CORPUS["p2_linear"][0]), str(plans["grid-push"])],
                           env, 60)[3] for _ in range(3))
    rng = random.Random(args.seed)
    cases = make_cases(args.cases, plans, rng, args.time_limit)

    def one(k):
        folder = base / f"case{k % (args.jobs * 4)}-{k}"
        folder.mkdir()
        argv, files, out, budget = argv_of(cases[k], folder, args.time_limit)
        res = run_case(argv, env, args.time_limit + 60)
        bad = judge(cases[k], res, files, out, budget, folder, args.max_rss)
        return k, argv[0], res, bad

    t0 = time.perf_counter()
    rows = []
    with ThreadPoolExecutor(args.jobs) as pool:
        for k, cmd, res, bad in pool.map(one, range(len(cases))):
            rows.append((k, cmd, res, bad))
            if bad:
                print(f"case {k} {cmd} {cases[k]['kind']} {cases[k]['what']}: {bad} "
                      f"{res[2].strip()[-300:]}", flush=True)
    wall = time.perf_counter() - t0
    table = defaultdict(lambda: {"cases": 0, "exit": Counter(), "violations": 0,
                                 "max_time": 0.0, "max_rss_mb": 0.0})
    for k, cmd, (code, _, _, took, rss), bad in rows:
        key = f"{cmd} {cases[k]['kind']} ({cases[k]['target']})"
        t = table[key]
        t["cases"] += 1
        t["exit"][code] += 1
        t["violations"] += bool(bad)
        t["max_time"] = max(t["max_time"], took)
        t["max_rss_mb"] = max(t["max_rss_mb"], rss)
    violations = [{"case": k, "command": cmd, "kind": cases[k]["kind"],
                   "what": cases[k]["what"], "problems": bad, "stderr": res[2][-500:]}
                  for k, cmd, res, bad in rows if bad]
    lines = [f"# Fuzzing the command line ({len(cases)} cases)", "",
             f"`{command}` — {len(cases)} cases in {wall:.0f} s with {args.jobs} jobs on a "
             "machine shared with other engineers (times are loaded). Each case is one "
             "subprocess; time limit per command "
             f"{args.time_limit:g} s; process start-up on a valid file {startup:.2f} s.", "",
             "| command, kind (what is mutated) | cases | exit 0 | exit 1 | exit 2 | other | "
             "violations | max time (s) | max RSS (MB) |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for key in sorted(table):
        t = table[key]
        other = t["cases"] - t["exit"][0] - t["exit"][1] - t["exit"][2]
        lines.append(f"| {key} | {t['cases']} | {t['exit'][0]} | {t['exit'][1]} | "
                     f"{t['exit'][2]} | {other} | {t['violations']} | {t['max_time']:.2f} | "
                     f"{t['max_rss_mb']:.0f} |")
    lines += ["", f"Violations: {len(violations)} of {len(cases)} cases (a violation: an exit "
              "code other than 0/1/2, a traceback, an exit-2 message that is not one line "
              "naming the file, output written on error, a temporary left behind, time over "
              f"limit + 1 s, memory over {args.max_rss:g} MB)."]
    for v in violations[:40]:
        lines.append(f"- case {v['case']} `{v['command']}` {v['kind']}: {v['what']}: "
                     f"{', '.join(v['problems'])}")
    text = "\n".join(lines) + "\n"
    print(text)
    Path(args.out + ".md").write_text(text)
    Path(args.out + ".json").write_text(json.dumps(
        {"command": command, "cases": len(cases), "wall": wall, "startup": startup,
         "table": {k: dict(v, exit=dict(v["exit"])) for k, v in table.items()},
         "violations": violations}, indent=1) + "\n")
    return 0 if not violations else 1


if __name__ == "__main__":
    raise SystemExit(main())

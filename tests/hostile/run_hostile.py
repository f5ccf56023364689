#!/usr/bin/env python3
"""run_hostile.py: the hostile suite (tests/hostile/README.md).

  run_hostile.py --burnish BURNISH --out DIR [--only CLASS,...] [--jobs N] [--timeout S]
                 [--rss-limit MB] [--report FILE.tsv]
  run_hostile.py --write-only --out DIR [--burnish BURNISH] [--only CLASS,...]

--write-only writes the cases and runs none of them (the fuzzers' seeds:
make fuzz); without --burnish the case modules that need a bake are skipped.

Writes every case of the case modules (cases_*.py) under DIR/<class>/<case>/,
runs its runs with a wall-clock timeout and a resident-memory watchdog, and
checks for each run: no signal, no sanitizer report, no exit 5 (internal or out
of memory), no timeout, no watchdog kill, the exit codes the case allows; and
for each case: the verdict runs (validate, bake, render) agree, all accepting
(exit 0) or all refusing (exit 2 or 3), and agree with the verdict the case
expects. Prints a table per class and the budget figures (peak RSS and wall
time of each budget case); exits 1 if anything failed.
"""
import argparse, concurrent.futures, glob, importlib, json, os, re, shutil, signal, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import hostile as H  # noqa: E402

SANITIZER = re.compile(r"ERROR: (Address|Leak|Memory|Thread)Sanitizer|runtime error:|SUMMARY: UndefinedBehavior")


class Ctx:
    """What a case module's cases(ctx) may use: the burnish under test and a
    scratch folder (for cases built from a bake)."""

    def __init__(self, burnish, scratch):
        self.burnish, self.scratch = burnish, scratch
        self._baked = {}

    def bake(self, key, files, args=()):
        """Bake `files` (a case-style dict whose main is asset.gltf) once and
        return the output folder's files as {name: bytes} (main: baked.gltf)."""
        if key in self._baked:
            return dict(self._baked[key])
        src = os.path.join(self.scratch, "bake-" + key, "in")
        out = os.path.join(self.scratch, "bake-" + key, "out")
        shutil.rmtree(os.path.dirname(src), ignore_errors=True)
        write_files(src, files)
        os.makedirs(out)
        subprocess.run([self.burnish, "bake", os.path.join(src, "asset.gltf"), "-o", os.path.join(out, "baked.gltf"),
                        "-q"] + list(args), check=True)
        got = {}
        for p in sorted(os.listdir(out)):
            with open(os.path.join(out, p), "rb") as f:
                got[p] = f.read()
        self._baked[key] = got
        return dict(got)


def write_files(folder, files):
    os.makedirs(folder, exist_ok=True)
    for rel, content in files.items():
        p = os.path.join(folder, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        if isinstance(content, tuple) and content[0] == "symlink":
            os.symlink(content[1], p)
        elif isinstance(content, tuple) and content[0] == "fifo":
            os.mkfifo(p)
        elif isinstance(content, (dict, list)):
            with open(p, "w") as f:
                json.dump(content, f)
        else:
            with open(p, "wb") as f:
                f.write(content.encode() if isinstance(content, str) else content)


def rss_kb(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def run_one(burnish, argv, cwd, timeout, rss_limit_kb, env):
    """Run burnish; returns dict(rc, wall, rss_kb, timeout, rss_killed, stderr)."""
    t0 = time.monotonic()
    with open(os.path.join(cwd, ".stderr"), "w+b") as err, open(os.path.join(cwd, ".stdout"), "w+b") as sout:
        p = subprocess.Popen([burnish] + argv, cwd=cwd, stdout=sout, stderr=err, stdin=subprocess.DEVNULL,
                             env=env, start_new_session=True)
        peak, killed, timed_out = 0, False, False
        while True:
            try:
                _, status, ru = os.wait4(p.pid, os.WNOHANG)
            except ChildProcessError:
                status, ru = 0, None
                break
            if _ == p.pid:
                break
            peak = max(peak, rss_kb(p.pid))
            if peak > rss_limit_kb:
                killed = True
            if time.monotonic() - t0 > timeout:
                timed_out = True
            if killed or timed_out:
                os.killpg(p.pid, signal.SIGKILL)
                _, status, ru = os.wait4(p.pid, 0)
                break
            time.sleep(0.02)
        p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.monotonic() - t0
        if ru is not None:
            peak = max(peak, ru.ru_maxrss)
        err.seek(0)
        text = err.read().decode("utf-8", "replace")
        sout.seek(0)
        otext = sout.read(1 << 20).decode("utf-8", "replace")
    # validate reports its errors on stdout: the first error line is the message
    msg = text + "\n" + "\n".join(l for l in otext.splitlines() if "error" in l.lower())
    return {"rc": p.returncode, "wall": wall, "rss_kb": peak, "timeout": timed_out, "rss_killed": killed,
            "stderr": msg}


def judge(case, results):
    """The list of failures of a case (empty: it passed)."""
    bad = []
    for run, r in results:
        what = "%s: %s" % (run.label, " ".join(run.argv))
        if r["timeout"]:
            bad.append("%s: HANG (killed after the timeout)" % what)
        elif r["rss_killed"]:
            bad.append("%s: over the memory watchdog (%d MB)" % (what, r["rss_kb"] // 1024))
        elif r["rc"] < 0 or r["rc"] >= 128:
            bad.append("%s: CRASH (exit %d)" % (what, r["rc"]))
        elif SANITIZER.search(r["stderr"]):
            bad.append("%s: sanitizer report" % what)
        elif r["rc"] == H.INTERNAL:
            bad.append("%s: exit 5 (internal or out of memory)" % what)
        elif run.expect is not None and r["rc"] not in run.expect:
            bad.append("%s: exit %d, expected one of %s" % (what, r["rc"], run.expect))
        elif run.verdict and r["rc"] not in (H.OK,) + H.REFUSE:
            bad.append("%s: exit %d is neither accept (0) nor refuse (2, 3)" % (what, r["rc"]))
    verdicts = {run.label: ("accept" if r["rc"] == 0 else "refuse") for run, r in results if run.verdict}
    if len(set(verdicts.values())) > 1:
        bad.append("DISAGREE: " + ", ".join("%s %s" % kv for kv in verdicts.items()))
    elif verdicts and case.expect and set(verdicts.values()) != {case.expect}:
        bad.append("expected %s, got %s" % (case.expect, next(iter(verdicts.values()))))
    return bad, verdicts


def first_line(text):
    for line in text.splitlines():
        line = line.strip()
        if (line and not line.startswith("bake:") and "Suppressions" not in line and not line.startswith("---")
                and "bytes template" not in line and "libOSMesa" not in line):
            return line[:200]
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--burnish", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--only", default="")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--rss-limit", type=int, default=3072, help="MB (a run above it is a failure)")
    ap.add_argument("--report", default="")
    ap.add_argument("-v", "--verbose", action="store_true")
    ap.add_argument("--write-only", action="store_true", help="write the cases, run none")
    a = ap.parse_args()
    if not a.burnish and not a.write_only:
        ap.error("--burnish is required (unless --write-only)")
    burnish = os.path.abspath(a.burnish) if a.burnish else ""
    out = os.path.abspath(a.out)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    ctx = Ctx(burnish, os.path.join(out, ".scratch"))
    only = set(x for x in a.only.split(",") if x)
    cases = []
    for mod_path in sorted(glob.glob(os.path.join(HERE, "cases_*.py"))):
        mod = importlib.import_module(os.path.basename(mod_path)[:-3])
        try:
            got = list(mod.cases(ctx))
        except (OSError, subprocess.CalledProcessError) as e:
            if not a.write_only:
                raise
            print("run_hostile: %s skipped (%s)" % (os.path.basename(mod_path), e), file=sys.stderr)
            continue
        for c in got:
            if not only or c.cls in only:
                cases.append(c)
    names = set()
    for c in cases:
        key = (c.cls, c.name)
        if key in names:
            sys.exit("run_hostile: two cases named %s/%s" % key)
        names.add(key)
        write_files(os.path.join(out, c.cls, c.name), c.files)
    if a.write_only:
        print("run_hostile: wrote %d cases under %s" % (len(cases), out))
        return 0
    env = dict(os.environ)
    env.setdefault("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0")
    lsan = os.path.join(HERE, "..", "lib", "lsan.supp")
    env.setdefault("LSAN_OPTIONS", "suppressions=" + os.path.abspath(lsan))

    def do_case(c):
        folder = os.path.join(out, c.cls, c.name)
        results = []
        for i, run in enumerate(c.runs or H.VERDICT_RUNS):
            o = os.path.join(folder, ".out%d" % i)
            os.makedirs(o, exist_ok=True)
            argv = [x.replace("{main}", os.path.join(folder, c.main)).replace("{dir}", folder).replace("{out}", o)
                    for x in run.argv]
            r = run_one(burnish, argv, o, c.timeout or a.timeout, a.rss_limit * 1024, env)
            results.append((run, r))
        return c, results

    t0 = time.monotonic()
    rows, failures, per_class = [], [], {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        for c, results in ex.map(do_case, cases):
            bad, verdicts = judge(c, results)
            st = per_class.setdefault(c.cls, {"cases": 0, "accept": 0, "refuse": 0, "runs": 0, "crash": 0,
                                               "hang": 0, "disagree": 0, "failed": 0})
            st["cases"] += 1
            st["runs"] += len(results)
            v = set(verdicts.values())
            if v == {"accept"}:
                st["accept"] += 1
            elif v == {"refuse"}:
                st["refuse"] += 1
            st["crash"] += sum(1 for _, r in results if (r["rc"] < 0 or r["rc"] >= 128 or SANITIZER.search(r["stderr"]))
                               and not r["timeout"] and not r["rss_killed"])
            st["hang"] += sum(1 for _, r in results if r["timeout"])
            st["disagree"] += any(b.startswith("DISAGREE") for b in bad)
            st["failed"] += bool(bad)
            for run, r in results:
                rows.append((c.cls, c.name, run.label, r["rc"], "%.2f" % r["wall"], r["rss_kb"] // 1024,
                             c.declared or "", first_line(r["stderr"])))
            if bad:
                failures.append((c, bad, results))
            if a.verbose or bad:
                print("%s %s/%s" % ("FAIL" if bad else "ok  ", c.cls, c.name), flush=True)
                for b in bad:
                    print("      " + b)
                if bad:
                    for run, r in results:
                        print("      %s exit %d: %s" % (run.label, r["rc"], first_line(r["stderr"])))
    wall = time.monotonic() - t0
    print("\nhostile suite: %d cases, %d runs, %.0f s (%s)" % (len(cases), len(rows), wall, os.path.basename(burnish)))
    print("%-14s %6s %7s %7s %6s %6s %5s %9s %7s" % ("class", "cases", "accept", "refuse", "runs", "crash", "hang",
                                                    "disagree", "failed"))
    tot = {k: 0 for k in ("cases", "accept", "refuse", "runs", "crash", "hang", "disagree", "failed")}
    for cls in sorted(per_class):
        st = per_class[cls]
        print("%-14s %6d %7d %7d %6d %6d %5d %9d %7d" % (cls, st["cases"], st["accept"], st["refuse"], st["runs"],
                                                        st["crash"], st["hang"], st["disagree"], st["failed"]))
        for k in tot:
            tot[k] += st[k]
    print("%-14s %6d %7d %7d %6d %6d %5d %9d %7d" % ("total", tot["cases"], tot["accept"], tot["refuse"], tot["runs"],
                                                    tot["crash"], tot["hang"], tot["disagree"], tot["failed"]))
    budget = [r for r in rows if r[6]]
    if budget:
        print("\nbudget figures (declared size; each run's exit, wall time, peak RSS; first line of stderr):")
        for r in budget:
            print("  %-12s %-28s %-8s declared %-14s exit %d %6s s %6d MB  %s" % (r[0], r[1], r[2], r[6], r[3], r[4],
                                                                               r[5], r[7][:90]))
    if a.report:
        with open(a.report, "w") as f:
            f.write("class\tcase\trun\texit\twall_s\trss_mb\tdeclared\tmessage\n")
            for r in rows:
                f.write("\t".join(str(x) for x in r) + "\n")
    if failures:
        print("\n%d of %d cases FAILED" % (len(failures), len(cases)))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

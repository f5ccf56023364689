#!/usr/bin/env python3
"""fuzz_summary.py: one line per fuzz run, from libFuzzer's final statistics (make fuzz).

  fuzz_summary.py TARGET RC LOG CORPUS_DIR ARTIFACT_PREFIX
      prints "TARGET: N executions, R exec/s, S s, corpus C files, crashes K[: files]"
      (libFuzzer -print_final_stats=1: stat::number_of_executed_units,
      stat::average_exec_per_sec; crashes = the inputs this run wrote, "Test
      unit written to" lines: crash-, leak-, timeout-, oom-)
  fuzz_summary.py --check SUMMARY
      exits 1 if a line of SUMMARY reports a crash or a run that did not end
"""
import os, re, sys


def summarize(target, rc, log, corpus, prefix):
    try:
        with open(log, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError:
        text = ""
    stat = dict(re.findall(r"^stat::(\w+):\s+(\d+)", text, re.M))
    written = re.findall(r"Test unit written to (\S+)", text)
    done = re.search(r"Done (\d+) runs in (\d+) second", text)
    try:
        files = len([n for n in os.listdir(corpus) if not n.startswith(".")])
    except OSError:
        files = 0
    execs = int(stat.get("number_of_executed_units", 0))
    rate = int(stat.get("average_exec_per_sec", 0))
    secs = ("%s s" % done.group(2)) if done else "stopped early"
    line = "%s: %d executions, %d exec/s, %s, corpus %d files, crashes %d" % (target, execs, rate, secs, files,
                                                                             len(written))
    if written:
        line += ": " + " ".join(written)
    if rc != 0 and not written:
        line += " (exit %d without an input written: see %s)" % (rc, log)
    if not stat:
        line += " (no final statistics: see %s)" % log
    return line


def check(summary):
    bad = 0
    with open(summary) as f:
        for line in f:
            m = re.search(r"crashes (\d+)", line)
            if (m and int(m.group(1)) > 0) or "exit " in line or "no final statistics" in line:
                bad += 1
    if bad:
        print("fuzz: %d target(s) found a problem: the inputs are listed above (tests/README.md: turn each "
              "into a regression file)" % bad)
    else:
        print("fuzz: no crash")
    return 1 if bad else 0


def main(argv):
    if len(argv) == 3 and argv[1] == "--check":
        return check(argv[2])
    if len(argv) != 6:
        print(__doc__, file=sys.stderr)
        return 2
    print(summarize(argv[1], int(argv[2]), argv[3], argv[4], argv[5]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

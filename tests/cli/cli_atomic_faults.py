#!/usr/bin/env python3
"""cli_atomic_faults.py BURNISH: the last good bake is never lost
(docs/conventions.md "Output files", "Fault injection").

For a small level with a dynamic box (so probe EXRs are written), as .gltf and
as .glb: bake once (the previous output), then for every step N of the write
(found by raising N until BN_FAULT=enospc@N no longer fires): ENOSPC at step N,
SIGKILL before step N (and after the last), SIGINT before step N, and SIGINT
and SIGTERM at the start of every stage (SIGTERM takes the same handler as
SIGINT: cmd_bake.c). After each: `burnish validate` passes on the output,
which is either byte for byte the previous output (every file it had) or a
complete new one; the message says which ("the previous output is intact" /
"the new output is complete"); no temp file is left by a process that exited,
and after the next successful bake no temp file and no file the output does
not name is left. Prints the counts of cases and outcomes; exits 1 on a failure.
"""
import json, os, shutil, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "hostile"))
import hostile as H  # noqa: E402

STAGES = ("load", "analyse", "vpl", "radiance", "probe", "write")
PREV = ["--probe-size", "8", "--vpl-paths", "400"]
NEW = ["--probe-size", "16", "--vpl-paths", "400"]


def main():
    burnish = os.path.abspath(sys.argv[1])
    tmp = tempfile.mkdtemp(prefix="bn_atomic_faults.")
    env0 = dict(os.environ)
    env0.setdefault("LSAN_OPTIONS", "suppressions=" + os.path.abspath(os.path.join(HERE, "..", "lib", "lsan.supp")))
    failures = []
    counts = {}
    try:
        for ext in ("gltf", "glb"):
            one_output(burnish, tmp, ext, env0, failures, counts)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("\nfault cases (output, fault: cases, outcomes):")
    total = 0
    for key in sorted(counts):
        c = counts[key]
        total += c["cases"]
        print("  %-5s %-14s %3d cases: %3d previous intact, %3d new complete" % (key[0], key[1], c["cases"], c["previous"],
                                                                              c["new"]))
    print("total: %d fault cases, %d failures" % (total, len(failures)))
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


def files_of(folder):
    out = {}
    for n in sorted(os.listdir(folder)):
        with open(os.path.join(folder, n), "rb") as f:
            out[n] = f.read()
    return out


def one_output(burnish, tmp, ext, env0, failures, counts):
    root = os.path.join(tmp, ext)
    src, out = os.path.join(root, "in"), os.path.join(root, "out")
    os.makedirs(src)
    os.makedirs(out)
    lv = H.level_files(dynamic_box=True)
    with open(os.path.join(src, "asset.gltf"), "w") as f:
        json.dump(lv["asset.gltf"], f)
    with open(os.path.join(src, "level.bin"), "wb") as f:
        f.write(lv["level.bin"])
    inputs_before = files_of(src)
    main = os.path.join(out, "level." + ext)

    def bake(args, fault=None):
        env = dict(env0)
        env.pop("BN_FAULT", None)
        if fault:
            env["BN_FAULT"] = fault
        p = subprocess.run([burnish, "bake", os.path.join(src, "asset.gltf"), "-o", main, "-q"] + args,
                           env=env, capture_output=True, text=True, timeout=300)
        return p.returncode, p.stderr

    def validate():
        p = subprocess.run([burnish, "validate", main], env=env0, capture_output=True, text=True, timeout=120)
        return p.returncode, p.stdout + p.stderr

    def temps():
        return [n for n in os.listdir(out) if ".tmp-" in n or ".embed" in n]

    def named_only(what):
        """After a successful bake: only the output and the files it names."""
        j = subprocess.run([burnish, "validate", "--json", main], env=env0, capture_output=True, text=True)
        have = set(os.listdir(out))
        t = temps()
        if t:
            failures.append("%s: %s: temp files left after a successful bake: %s" % (ext, what, t))
        if ext == "glb" and have != {"level.glb"}:
            failures.append("%s: %s: files beside the .glb: %s" % (ext, what, sorted(have)))
        if ext == "gltf":
            with open(main) as f:
                d = json.load(f)
            named = {"level.gltf"} | {b["uri"] for b in d.get("buffers", []) if "uri" in b}
            named |= {r["uri"] for r in d.get("extensions", {}).get("BURNISH_metals", {}).get("resources", [])
                      if "uri" in r}
            if have != named:
                failures.append("%s: %s: the folder holds %s, the output names %s" % (ext, what, sorted(have),
                                                                                      sorted(named)))
        del j

    rc, err = bake(PREV)
    if rc != 0:
        failures.append("%s: the previous bake failed: %s" % (ext, err))
        return
    prev = files_of(out)
    named_only("previous bake")
    rc, err = bake(NEW)
    if rc != 0:
        failures.append("%s: the new bake failed: %s" % (ext, err))
        return
    new_files = files_of(out)
    if new_files == prev:
        failures.append("%s: the new bake's output equals the previous one (the test cannot tell them apart)" % ext)
        return
    named_only("new bake")

    def restore(what):
        rc, err = bake(PREV)
        if rc != 0:
            failures.append("%s: %s: restoring the previous output failed: %s" % (ext, what, err))
        named_only(what + " (the next run)")
        if files_of(out) != prev:
            failures.append("%s: %s: re-baking the previous output did not give the same bytes" % (ext, what))

    restore("start")
    # the steps: the smallest N at which enospc@N no longer fires
    steps = 0
    for n in range(1, 200):
        rc, err = bake(NEW, "enospc@%d" % n)
        if rc == 0:
            steps = n - 1
            break
        restore_if_new = files_of(out) != prev
        if restore_if_new:
            restore("counting steps")
    if steps == 0:
        failures.append("%s: no write step found" % ext)
        return
    print("%s: %d steps in the write of a bake" % (ext, steps))
    restore("after counting")

    cases = []
    for n in range(1, steps + 1):
        cases.append(("enospc", "enospc@%d" % n))
    for n in range(1, steps + 2):
        cases.append(("kill", "kill@%d" % n))
        cases.append(("sigint", "sigint@%d" % n))
    for s in STAGES:
        cases.append(("sigint-stage", "sigint@stage:" + s))
        cases.append(("sigterm-stage", "sigterm@stage:" + s))
    for kind, fault in cases:
        rc, err = bake(NEW, fault)
        what = "%s %s" % (ext, fault)
        vrc, vout = validate()
        now = files_of(out)
        mname = os.path.basename(main)
        if now.get(mname) == prev[mname]:
            state = "previous"  # the file that names the others was not switched
        else:
            state = "new"
            if vrc != 0:
                failures.append("%s: the output is neither the previous one nor valid: %s" % (what, vout[:300]))
        if vrc != 0 and state == "previous":
            failures.append("%s: the previous output no longer validates: %s" % (what, vout[:300]))
        if state == "previous" and not all(now.get(k) == v for k, v in prev.items()):
            failures.append("%s: the previous output changed" % what)
        if kind != "kill" and rc != 0:
            want = "the previous output is intact" if state == "previous" else "the new output is complete"
            if want not in err:
                failures.append("%s: exit %d, the message does not say \"%s\": %s" % (what, rc, want, err.strip()[:300]))
        if kind == "kill" and rc != -9 and rc != 137:
            if not (rc == 0 and kind == "kill"):
                failures.append("%s: exit %d (expected a SIGKILL or success)" % (what, rc))
        if kind != "kill" and temps():
            failures.append("%s: the process exited (%d) leaving temp files: %s" % (what, rc, temps()))
        if rc == 0 and state != "new":
            failures.append("%s: exit 0 but the output is the previous one" % what)
        if files_of(src) != inputs_before:
            failures.append("%s: the input's files changed" % what)
        c = counts.setdefault((ext, kind), {"cases": 0, "previous": 0, "new": 0})
        c["cases"] += 1
        c[state] += 1
        if state == "new" or kind == "kill":
            restore(what)


if __name__ == "__main__":
    sys.exit(main())

"""cases_options.py: §2 of the safety issue: numbers parsed from options are
range-checked (strtol/strtod with errno and end checks, no wrap-around):
every bad value exits 1 naming the flag, the value and the range."""
import hostile as H

CLS = "options"

BAD = {
    "render": [("--size", "4294967297x4294967304"), ("--size", "0x8"), ("--size", "-1x8"), ("--size", "16385x16"),
               ("--size", "8x"), ("--size", " 8x8"), ("--size", "8x8x8"), ("--frames", "99999999999999999999"),
               ("--exposure", "nan"), ("--exposure", "1e999"), ("--max-memory", "0"), ("--max-memory", "2T"),
               ("--max-memory", "-1G"), ("--max-memory", "18446744073709551616"), ("--max-memory", "4Q"),
               ("--linear", "4294967297"), ("--yfov", "inf"), ("--look-at", "1e30,0,0,0,0,0"),
               ("--look-at", "0,0,0,0,0,1e308"), ("--look-at", "0,0,5,0,0,0x"), ("--look-at", "nan,0,5,0,0,0")],
    "bake": [("--probe-size", "8192"), ("--probe-size", "4294967312"), ("--probe-size", "-16"),
             ("--vpl-paths", "99999999999"), ("--vpl-paths", "-1"), ("--threads", "100000"), ("--threads", "4294967297"),
             ("--seed", "1e30"), ("--probe-spp", "0"), ("--max-memory", "1K"), ("--fresnel-error", "nan"),
             ("--probe-at", "box=1e30,0,0"), ("--probe-at", "box=0,0"), ("--probe-at", "box=0,0,0,"),
             ("--probe-at", "box=nan,0,0"), ("--probe-at", "=0,0,0"), ("--default-material", "0.5,0.5,0.5junk"),
             ("--default-material", "0.5,0.5"), ("--default-material", "2,0.5,0.5"), ("--sky-scale", "1e400")],
    "validate": [("--max-issues", "4294967297"), ("--max-issues", "-1"), ("--max-memory", "")],
    "reference": [("--spp", "0"), ("--spp", "4294967297"), ("--threads", "-2"), ("--max-memory", "1P")],
}


def cases(ctx):
    out = []
    files = H.level_files()
    for cmd, bad in BAD.items():
        runs = []
        for i, (flag, val) in enumerate(bad):
            if cmd == "render":
                argv = ["render", "{main}", "-o", "{out}/f.png", "-q", flag, val]
            elif cmd == "bake":
                argv = ["bake", "{main}", "-o", "{out}/b.gltf", "-q", flag, val]
            elif cmd == "reference":
                argv = ["reference", "{main}", "-o", "{out}/r.png", "-q", flag, val]
            else:
                argv = ["validate", flag, val, "{main}"]
            runs.append(H.Run("%s %s %s" % (cmd, flag, val), argv, expect=(H.USAGE,)))
        out.append(H.Case(CLS, "bad_%s" % cmd, files, runs=runs))
    return out

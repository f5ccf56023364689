#!/usr/bin/env python3
"""make_seeds.py: the seed corpora of the glTF and option fuzzers (make fuzz).

  make_seeds.py --out CORPUS [--source SRC] [--shared-corpus DIR] [--hostile DIR] [--max-bytes N]

Writes (never into the source tree):
  CORPUS/load/      self-contained .gltf and .glb seeds for fuzz_load: the
                    validator's fixtures, the spec's examples, the small models
                    of ../shared/data/corpus and the hostile suite's cases
                    (written by run_hostile.py --write-only into --hostile DIR);
                    a .gltf's external buffers and images are inlined as data:
                    URIs (the fuzzers load from memory, no file system); a seed
                    over --max-bytes (default 256 KiB) is left out;
  CORPUS/validate/  the same files (fuzz_validate);
  CORPUS/options/   NUL-separated command lines for fuzz_options, one per
                    option of every command (the option tables of cli/*.c,
                    cli/cli_render.h and bench/include/bn/bn_bench.h);
  CORPUS/options.dict  the option names, a libFuzzer dictionary.
Prints the count of seeds per folder. Existing files are kept (the corpus
grows between runs); seeds are named by their content's hash.
"""
import argparse, base64, glob, hashlib, json, os, re, sys

MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".exr": "image/x-exr",
        ".ktx2": "image/ktx2", ".webp": "image/webp", ".bin": "application/octet-stream"}


def put(folder, data, ext):
    os.makedirs(folder, exist_ok=True)
    name = hashlib.sha1(data).hexdigest()[:16] + ext
    p = os.path.join(folder, name)
    if not os.path.exists(p):
        with open(p, "wb") as f:
            f.write(data)
    return 1


def inline_gltf(path, max_bytes):
    """The .gltf at path with its external buffers and images as data: URIs
    (bytes), or None if it does not parse or grows past max_bytes."""
    with open(path, "rb") as f:
        raw = f.read()
    try:
        doc = json.loads(raw)
    except (ValueError, RecursionError):
        return raw if len(raw) <= max_bytes else None  # malformed JSON is a good seed as it is
    if not isinstance(doc, dict):
        return raw if len(raw) <= max_bytes else None
    base = os.path.dirname(path)
    total = len(raw)
    for key in ("buffers", "images"):
        items = doc.get(key)
        if not isinstance(items, list):
            continue
        for it in items:
            uri = it.get("uri") if isinstance(it, dict) else None
            if not isinstance(uri, str) or uri.startswith("data:") or "://" in uri:
                continue
            p = os.path.normpath(os.path.join(base, uri.replace("%20", " ")))
            if not p.startswith(os.path.normpath(base) + os.sep) or not os.path.isfile(p):
                continue  # outside the asset's folder, or absent: left as it is
            size = os.path.getsize(p)
            total += size * 4 // 3 + 64
            if total > max_bytes:
                return None
            with open(p, "rb") as f:
                data = f.read()
            mime = MIME.get(os.path.splitext(p)[1].lower(), "application/octet-stream")
            it["uri"] = "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())
    out = json.dumps(doc, separators=(",", ":")).encode()
    return out if len(out) <= max_bytes else None


def gltf_seeds(files, out, max_bytes):
    n = 0
    for p in files:
        if not os.path.isfile(p) or os.path.islink(p):
            continue  # the validator's IO_ERROR fixture is a folder
        ext = os.path.splitext(p)[1].lower()
        if ext == ".glb":
            if os.path.getsize(p) <= max_bytes:
                with open(p, "rb") as f:
                    data = f.read()
                for sub in ("load", "validate"):
                    put(os.path.join(out, sub), data, ".glb")
                n += 1
        elif ext == ".gltf":
            data = inline_gltf(p, max_bytes)
            if data is not None:
                for sub in ("load", "validate"):
                    put(os.path.join(out, sub), data, ".gltf")
                n += 1
    return n


OPTION = re.compile(r'\{"([a-z][a-z0-9-]*)",\s*(required|no)_argument')
COMMANDS = ["metals", "bake", "validate", "render", "view", "reference"]
# A value per kind of option, for the seeds (the fuzzer mutates them).
VALUES = {"size": "64x32", "look-at": "0,0,5,0,0,0", "output": "out.png", "metal": "0=Ag", "probe-at": "0=0,0,0",
          "dynamic": "*", "default-material": "0.5,0.5,0.5,1,0.2", "method": "localized", "fresnel": "fitted",
          "debug": "none", "glossy": "auto", "vpl": "roulette", "vpl-static": "full", "cluster-mode": "auto",
          "specular": "auto", "compression": "meshopt", "visibility": "ward", "time": "0.5", "yfov": "45",
          "sky": "sky.exr", "report": "r.json", "data-dir": "data"}


def option_seeds(source, out):
    names = {}
    texts = sorted(glob.glob(os.path.join(source, "cli", "*.[ch]"))) + \
        [os.path.join(source, "bench", "include", "bn", "bn_bench.h")]
    for p in texts:
        with open(p, encoding="utf-8") as f:
            for m in OPTION.finditer(f.read()):
                names[m.group(1)] = m.group(2) == "required"
    folder = os.path.join(out, "options")
    n = 0
    for name, req in sorted(names.items()):
        args = ["--" + name] + ([VALUES.get(name, "1")] if req else [])
        for line in (args, ["level.gltf", "-o", "out.png"] + args, ["level.gltf", "-o", "out.glb"] + args):
            n += put(folder, "\0".join(line).encode(), "")
    for line in (["-h"], ["-q", "a.gltf", "-o", "b.exr"], ["a.glb", "b.glb", "--json", "--max-issues", "3"],
                 ["fresnel", "--help"], ["a.gltf", "-hq"], ["a.gltf", "-o"], ["--", "-o"]):
        n += put(folder, "\0".join(line).encode(), "")
    with open(os.path.join(out, "options.dict"), "w") as f:
        f.write("# option names of every command (make_seeds.py, from cli/*.c)\n")
        for name in sorted(names):
            f.write('"--%s"\n' % name)
        for c in COMMANDS + ["-o", "-q", "-v", "-h", "-r", ".png", ".exr", ".gltf", ".glb", "\\x00", "x", ","]:
            f.write('"%s"\n' % c)
    return n, len(names)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--source", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    ap.add_argument("--shared-corpus", default="")
    ap.add_argument("--hostile", default="")
    ap.add_argument("--max-bytes", type=int, default=256 * 1024)
    a = ap.parse_args()
    src = os.path.abspath(a.source)
    own = sorted(glob.glob(os.path.join(src, "tests", "validator", "*.gl*")) +
                 glob.glob(os.path.join(src, "spec", "BURNISH_metals", "examples", "*.gl*")) +
                 glob.glob(os.path.join(src, "samples", "*", "*.gl*")))
    n_own = gltf_seeds(own, a.out, a.max_bytes)
    n_corpus = 0
    if a.shared_corpus and os.path.isdir(a.shared_corpus):
        n_corpus = gltf_seeds(sorted(glob.glob(os.path.join(a.shared_corpus, "**", "*.gl*"), recursive=True)),
                              a.out, a.max_bytes)
    n_hostile = 0
    if a.hostile and os.path.isdir(a.hostile):
        n_hostile = gltf_seeds(sorted(glob.glob(os.path.join(a.hostile, "**", "*.gl*"), recursive=True)),
                               a.out, a.max_bytes)
    n_opt, n_names = option_seeds(src, a.out)
    print("make_seeds: glTF seeds: %d own (tests/validator, spec examples, samples), %d from %s, %d hostile; "
          "%d option seeds (%d option names)" % (n_own, n_corpus, a.shared_corpus or "no shared corpus", n_hostile,
                                                n_opt, n_names))
    return 0


if __name__ == "__main__":
    sys.exit(main())

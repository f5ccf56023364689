"""cases_exr.py: §1 of the safety issue, "accept nothing the spec forbids"
in probe images: a baked level whose probe EXR lost a required burnish*
attribute, gained a channel, or changed one (tests/hostile/README.md). The
EXR header is uncompressed, so a renamed attribute or channel is a byte
patch of the baker's own file; every case must be refused by all commands."""
import hostile as H

CLS = "exr"


def patch(b, old, new):
    assert len(old) == len(new)
    i = b.find(old)
    if i < 0:
        return None
    return b[:i] + new + b[i + len(old):]


def patch_all(b, old, new):
    assert len(old) == len(new)
    return b.replace(old, new) if old in b else None


def cases(ctx):
    baked = ctx.bake("dynamic_box", H.level_files(dynamic_box=True), ["--probe-size", "8", "--vpl-paths", "500"])
    exrs = sorted(k for k in baked if k.endswith(".exr"))
    out = [H.Case(CLS, "baked_ok", dict(baked), main="baked.gltf", expect="accept")]
    if not exrs:
        raise SystemExit("cases_exr: the bake wrote no probe EXR")
    ex = exrs[0]
    muts = [
        ("no_layout_attr", lambda b: patch_all(b, b"burnishLayout\0", b"burnishLayouX\0")),
        ("no_level_attr", lambda b: patch_all(b, b"burnishLevel\0", b"burnishLeveX\0")),
        ("no_chain_attr", lambda b: patch_all(b, b"burnishChain\0", b"burnishChaiX\0")),
        ("no_layout_attr_level1_only", lambda b: _nth(b, b"burnishLayout\0", b"burnishLayouX\0", 1)),
        ("layout_value", lambda b: patch(b, b"gl-cube-strip", b"gl-cube-strap")),
        ("chain_value", lambda b: patch_all(b, b"radiance", b"specular")),
        ("extra_channel_renamed_distance", lambda b: patch_all(b, b"distance\0", b"distancf\0")),
        ("channel_renamed_R", lambda b: patch_all(b, b"\0R\0", b"\0Q\0")),
    ]
    for name, f in muts:
        files = dict(baked)
        nb = f(baked[ex])
        if nb is None:
            raise SystemExit("cases_exr: %s: the pattern is not in %s (the EXR layout changed?)" % (name, ex))
        files[ex] = nb
        out.append(H.Case(CLS, name, files, main="baked.gltf", expect="refuse"))
    return out


def _nth(b, old, new, n):
    i = -1
    for _ in range(n + 1):
        i = b.find(old, i + 1)
        if i < 0:
            return None
    return b[:i] + new + b[i + len(old):]

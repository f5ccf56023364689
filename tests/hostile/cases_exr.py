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
    return out + huge_cases(ctx)


def _nth(b, old, new, n):
    i = -1
    for _ in range(n + 1):
        i = b.find(old, i + 1)
        if i < 0:
            return None
    return b[:i] + new + b[i + len(old):]


def exr_header_only(face):
    """A multi-part scanline OpenEXR chain (one part per level, ZIP, 16 lines
    a chunk; R G B distance FLOAT; the spec's names and attributes) whose
    level 0 declares faces of `face` texels, with chunk tables pointing at one
    tiny chunk per part: its header alone is what a reader must refuse, before
    allocating the pixels (docs/conventions.md, memory budget)."""
    import struct as S

    def attr(name, typ, data):
        return name.encode() + b"\0" + typ.encode() + b"\0" + S.pack("<i", len(data)) + data

    def string(x):
        return x.encode()

    ch = b""
    for n in (b"B", b"G", b"R", b"distance"):
        ch += n + b"\0" + S.pack("<iB3xii", 2, 0, 1, 1)  # FLOAT, linear 0, sampling 1 1
    ch += b"\0"
    levels = face.bit_length()
    hdr = b"\x76\x2f\x31\x01" + S.pack("<i", 2 | 0x1000)
    counts = []
    for l in range(levels):
        s = max(1, face >> l)
        w, h = s, 6 * s
        n = (h + 15) // 16
        counts.append(n)
        hdr += attr("channels", "chlist", ch)
        hdr += attr("chunkCount", "int", S.pack("<i", n))
        hdr += attr("compression", "compression", b"\x03")
        hdr += attr("dataWindow", "box2i", S.pack("<iiii", 0, 0, w - 1, h - 1))
        hdr += attr("displayWindow", "box2i", S.pack("<iiii", 0, 0, w - 1, h - 1))
        hdr += attr("lineOrder", "lineOrder", b"\x00")
        hdr += attr("name", "string", string("level%d" % l))
        hdr += attr("pixelAspectRatio", "float", S.pack("<f", 1.0))
        hdr += attr("screenWindowCenter", "v2f", S.pack("<ff", 0.0, 0.0))
        hdr += attr("screenWindowWidth", "float", S.pack("<f", 1.0))
        hdr += attr("type", "string", string("scanlineimage"))
        hdr += attr("burnishLayout", "string", b"gl-cube-strip")
        hdr += attr("burnishLevel", "int", S.pack("<i", l))
        hdr += attr("burnishChain", "string", b"radiance")
        hdr += b"\0"
    hdr += b"\0"
    chunks_at = len(hdr) + 8 * sum(counts)
    chunk_len = 4 + 4 + 4 + 8
    tables = b""
    for l, n in enumerate(counts):
        tables += S.pack("<%dQ" % n, *([chunks_at + l * chunk_len] * n))
    chunks = b"".join(S.pack("<iii", l, 0, 8) + b"\0" * 8 for l in range(levels))
    return hdr + tables + chunks


def huge_cases(ctx):
    """A baked level whose probe names a one-level chain of huge faces."""
    baked = ctx.bake("dynamic_box", H.level_files(dynamic_box=True), ["--probe-size", "8", "--vpl-paths", "500"])
    import json
    out = []
    for face in (2048, 4096, 8192):
        doc = json.loads(baked["baked.gltf"])
        ext = doc["extensions"]["BURNISH_metals"]
        p = ext["probes"][0]
        p["size"] = face
        rad = ext["resources"][p["radiance"]]
        files = {k: v for k, v in baked.items() if k != rad["uri"]}
        rad["uri"] = "huge.exr"
        files["baked.gltf"] = json.dumps(doc).encode()
        files["huge.exr"] = exr_header_only(face)
        out.append(H.Case(CLS, "huge_face_%d" % face, files, main="baked.gltf", expect="refuse",
                          declared="face %d: %.1e B" % (face, face * face * 6 * 16.0)))
    # 41 probes naming one EXR pair: decoded once per command (the runtime's cache by file
    # identity, the validator's per resource), not 41 times
    doc = json.loads(baked["baked.gltf"])
    ext = doc["extensions"]["BURNISH_metals"]
    ext["probes"] = [dict(ext["probes"][0]) for _ in range(41)]
    files = dict(baked)
    files["baked.gltf"] = json.dumps(doc).encode()
    out.append(H.Case(CLS, "probes_41_share_one_exr", files, main="baked.gltf", expect="accept",
                      declared="41 probes, 1 EXR"))
    return out

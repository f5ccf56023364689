"""cases_container.py: §1 of the safety issue for containers and compressed
payloads: GLB headers and chunks, and Draco and meshopt data corrupted after
a real bake wrote them (tests/hostile/README.md). Every case gets one
verdict from validate, bake and render."""
import json
import struct

import hostile as H

CLS = "container"


def glb_parts(doc, bin_bytes):
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += b" " * ((-len(j)) % 4)
    bb = bin_bytes + b"\0" * ((-len(bin_bytes)) % 4)
    return j, bb


def raw_glb(chunks, version=2, length=None):
    body = b"".join(struct.pack("<I4s", len(c), t) + c for t, c in chunks)
    total = 12 + len(body) if length is None else length
    return struct.pack("<4sII", b"glTF", version, total) + body


def glb_cases():
    d = H.level()
    del d["buffers"][0]["uri"]
    b = H.level_bytes()[0]
    j, bb = glb_parts(d, b)
    good = raw_glb([(b"JSON", j), (b"BIN\0", bb)])
    C = [H.Case(CLS, "glb_ok", {"a.glb": good}, main="a.glb", expect="accept")]

    def c(name, data, expect="refuse"):
        C.append(H.Case(CLS, name, {"a.glb": data}, main="a.glb", expect=expect))

    c("glb_version_1", raw_glb([(b"JSON", j), (b"BIN\0", bb)], version=1))
    c("glb_length_short", raw_glb([(b"JSON", j), (b"BIN\0", bb)], length=len(good) - 4))
    c("glb_length_long", raw_glb([(b"JSON", j), (b"BIN\0", bb)], length=len(good) + 4))
    c("glb_trailing_bytes", good + b"\0\0\0\0")
    c("glb_bin_first", raw_glb([(b"BIN\0", bb), (b"JSON", j)]))
    c("glb_two_bin", raw_glb([(b"JSON", j), (b"BIN\0", bb), (b"BIN\0", bb)]))
    c("glb_unknown_chunk_after", raw_glb([(b"JSON", j), (b"BIN\0", bb), (b"XTRA", b"abcd")]), expect=None)
    c("glb_no_bin", raw_glb([(b"JSON", j)]))
    c("glb_bin_short", raw_glb([(b"JSON", j), (b"BIN\0", bb[:-8])]))
    c("glb_json_unpadded", struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(j) - 1) + struct.pack("<I4s", len(j) - 1, b"JSON")
      + j[:-1].rstrip(b" ") + b" " * 0, expect=None)
    c("glb_chunk_len_huge", struct.pack("<4sII", b"glTF", 2, 28) + struct.pack("<I4s", 0xFFFFFFF0, b"JSON") + b"{}  ")
    c("glb_header_only", struct.pack("<4sII", b"glTF", 2, 12))
    c("glb_json_not_object", raw_glb([(b"JSON", b"[]  ")]))
    c("glb_json_binary_garbage", raw_glb([(b"JSON", b"\xff\xfe\x00\x01")]))
    # prefixes of the good GLB (the truncation class: tests/stress/truncation_glb.c tries every
    # one through the loader; here every 48th byte through the three commands)
    for n in range(0, len(good), 48):
        c("glb_prefix_%04d" % n, good[:n])
    return C


def flip(b, at, n=8):
    at = max(0, min(at, len(b) - n))
    return b[:at] + bytes((x ^ 0x5A) for x in b[at:at + n]) + b[at + n:]


def compressed_cases(ctx):
    C = []
    for mode in ("draco", "meshopt"):
        baked = ctx.bake("compressed_" + mode, H.level_files(), ["--compression", mode])
        C.append(H.Case(CLS, mode + "_ok", dict(baked), main="baked.gltf", expect="accept"))
        bins = sorted(k for k in baked if k.endswith(".bin"))
        if not bins:
            raise SystemExit("cases_container: the %s bake wrote no .bin" % mode)
        doc = json.loads(baked["baked.gltf"])
        # the compressed bytes: the bufferView the extension names
        views = []
        for m in doc.get("meshes", []):
            for p in m.get("primitives", []):
                e = p.get("extensions", {}).get("KHR_draco_mesh_compression")
                if e is not None:
                    views.append(doc["bufferViews"][e["bufferView"]])
        for v in doc.get("bufferViews", []):
            e = v.get("extensions", {}).get("EXT_meshopt_compression")
            if e is not None:
                views.append(dict(e, buffer=e["buffer"]))
        if not views:
            raise SystemExit("cases_container: the %s bake has no compressed bufferView" % mode)
        v = views[0]
        uri = doc["buffers"][v["buffer"]].get("uri")
        if uri not in baked:
            raise SystemExit("cases_container: %s: buffer %s is not a file of the bake" % (mode, uri))
        off, length = v.get("byteOffset", 0), v["byteLength"]
        for name, at in (("head", off), ("middle", off + length // 2), ("tail", off + length - 8)):
            files = dict(baked)
            files[uri] = flip(baked[uri], at)
            C.append(H.Case(CLS, "%s_corrupt_%s" % (mode, name), files, main="baked.gltf", expect=None))
        files = dict(baked)
        files[uri] = baked[uri][:off] + b"\0" * length + baked[uri][off + length:]
        C.append(H.Case(CLS, "%s_zeroed" % mode, files, main="baked.gltf", expect="refuse"))
        files = dict(baked)
        files[uri] = baked[uri][:off + length // 2]
        C.append(H.Case(CLS, "%s_truncated_bin" % mode, files, main="baked.gltf", expect="refuse"))
    return C


def cases(ctx):
    return glb_cases() + compressed_cases(ctx)

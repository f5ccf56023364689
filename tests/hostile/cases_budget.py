"""cases_budget.py: §2 of the safety issue: every size an input declares is
checked against what the file holds and the memory budget (--max-memory,
default 1 GiB; docs/conventions.md "Memory budget") before allocation. Each
case names the size it declares (`declared`), printed with the budget
figures (exit, wall time, peak RSS)."""
import struct, zlib

import hostile as H

CLS = "budget"


def acc_case(name, acc, declared, expect="refuse", extra=None):
    d = H.level()
    d["accessors"][2] = acc
    if extra:
        extra(d)
    return H.Case(CLS, name, {"asset.gltf": d}, expect=expect, declared=declared)


def png(w, h):
    """A PNG header declaring w x h (RGBA8) with one tiny IDAT: stb reads the
    header's size first."""
    def chunk(t, b):
        return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")


def textured(img_bytes, where="file"):
    """The level with the floor textured by img_bytes: an external file, a data: URI, or
    (where="glb") a bufferView of a .glb's BIN chunk; the floor gets TEXCOORD_0."""
    import base64
    d = H.level()
    b = base64.b64decode(d["buffers"][0]["uri"].split(",", 1)[1])
    b += b"\0" * ((-len(b)) % 4)
    uv_at = len(b)
    b += struct.pack("<8f", 0, 0, 1, 0, 1, 1, 0, 1)
    d["bufferViews"].append({"buffer": 0, "byteOffset": uv_at, "byteLength": 32})
    d["accessors"].append({"bufferView": len(d["bufferViews"]) - 1, "componentType": 5126, "count": 4, "type": "VEC2"})
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = len(d["accessors"]) - 1
    d["textures"] = [{"source": 0}]
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    files = {}
    if where == "file":
        d["images"] = [{"uri": "big.png"}]
        files["big.png"] = img_bytes
    elif where == "data":
        d["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(img_bytes).decode()}]
    if where == "glb":
        b += b"\0" * ((-len(b)) % 4)
        d["bufferViews"].append({"buffer": 0, "byteOffset": len(b), "byteLength": len(img_bytes)})
        b += img_bytes
        d["images"] = [{"bufferView": len(d["bufferViews"]) - 1, "mimeType": "image/png"}]
        del d["buffers"][0]["uri"]
        d["buffers"][0]["byteLength"] = len(b)
        return {"asset.glb": H.glb(d, b)}
    d["buffers"][0]["uri"] = H.data_uri(b)
    d["buffers"][0]["byteLength"] = len(b)
    files["asset.gltf"] = d
    return files


def chain(n):
    d = H.level()
    base = len(d["nodes"])
    for i in range(n):
        nd = {"name": "c%d" % i}
        if i + 1 < n:
            nd["children"] = [base + i + 1]
        d["nodes"].append(nd)
    d["scenes"][0]["nodes"].append(base)
    return d


def flat(n, mesh=None):
    d = H.level()
    base = len(d["nodes"])
    for i in range(n):
        nd = {"name": "f%d" % i, "translation": [0, 0, 0]}
        if mesh is not None:
            nd["mesh"] = mesh
        d["nodes"].append(nd)
    d["scenes"][0]["nodes"] += list(range(base, base + n))
    return d


def cases(ctx):
    box = {"componentType": 5126, "type": "VEC3", "min": [-0.25, 0.2, -0.25], "max": [0.25, 0.7, 0.25]}
    out = [
        acc_case("acc_count_no_view_1e8", dict(box, count=100000000), "1.2e9 B"),
        acc_case("acc_count_no_view_2p31", dict(box, count=2 ** 31), "2.6e10 B"),
        acc_case("acc_count_no_view_2p53", dict(box, count=2 ** 53), "1.1e17 B"),
        acc_case("acc_count_view_2p31", dict(box, bufferView=2, count=2 ** 31), "2.6e10 B"),
        acc_case("acc_count_view_2p53", dict(box, bufferView=2, count=2 ** 53), "1.1e17 B"),
        acc_case("acc_count_view_plus1", dict(box, bufferView=2, count=9), "108 B in 96"),
        acc_case("acc_sparse_no_view_1e8",
                 dict(box, count=100000000, sparse={"count": 1, "indices": {"bufferView": 1, "componentType": 5123},
                                                   "values": {"bufferView": 2}}), "1.2e9 B"),
        acc_case("acc_sparse_view_1e8",
                 dict(box, bufferView=2, count=100000000,
                      sparse={"count": 1, "indices": {"bufferView": 1, "componentType": 5123},
                              "values": {"bufferView": 2}}), "1.2e9 B"),
        acc_case("acc_sparse_count_2p31",
                 dict(box, bufferView=2, count=8,
                      sparse={"count": 2 ** 31, "indices": {"bufferView": 1, "componentType": 5123},
                              "values": {"bufferView": 2}}), "sparse 2^31"),
        acc_case("acc_mat4_no_view_2e7", {"componentType": 5126, "type": "MAT4", "count": 20000000}, "1.3e9 B"),
        # the box mesh placed by 2e5 instances of a node: small file, big world-space copies
        acc_case("instancing_1e8", dict(box, bufferView=2, count=8), "1.2e9 B (instances)",
                 extra=lambda d: (d["extensionsUsed"].append("EXT_mesh_gpu_instancing"),
                                  d["accessors"].append({"componentType": 5126, "type": "VEC3", "count": 5000000}),
                                  d["nodes"][1].setdefault("extensions", {}).__setitem__(
                                      "EXT_mesh_gpu_instancing", {"attributes": {"TRANSLATION": 4}}))),
    ]
    # a bufferView longer than its buffer, a buffer longer than its data: URI
    d = H.level()
    d["bufferViews"][2]["byteLength"] = 2 ** 40
    out.append(H.Case(CLS, "view_length_2p40", {"asset.gltf": d}, expect="refuse", declared="1.1e12 B"))
    d = H.level()
    d["buffers"][0]["byteLength"] = 2 ** 40
    out.append(H.Case(CLS, "buffer_length_2p40_data_uri", {"asset.gltf": d}, expect="refuse", declared="1.1e12 B"))
    d = H.level()
    d["buffers"][0]["byteLength"] = 2 ** 53
    out.append(H.Case(CLS, "buffer_length_2p53_data_uri", {"asset.gltf": d}, expect="refuse", declared="9.0e15 B"))
    # Image dimensions: refused from the PNG header (stbi_info) before decoding, by the
    # loaders and by the validator (which loads every file it passes, images' headers read)
    for w, h, exp in ((16384, 16384, "refuse"), (65535, 65535, "refuse"), (4096, 4096, None)):
        for where in ("file", "data", "glb"):
            out.append(H.Case(CLS, "png_%dx%d_%s" % (w, h, where), textured(png(w, h), where),
                              main="asset.glb" if where == "glb" else "asset.gltf", expect=exp,
                              declared="%.1e B RGBA8" % (w * h * 4.0)))
    # node graphs: deep and wide, small enough for the ASan build's timeout
    out.append(H.Case(CLS, "chain_1e4", {"asset.gltf": chain(10000)}, expect="accept", declared="1e4 nodes"))
    out.append(H.Case(CLS, "flat_1e4", {"asset.gltf": flat(10000)}, expect="accept", declared="1e4 nodes"))
    out.append(H.Case(CLS, "flat_1e4_box_each", {"asset.gltf": flat(10000, mesh=1)}, expect="accept",
                      declared="1e4 boxes"))
    # the budget flag itself: a level over a budget of 1M refused, the same with 4G accepted
    d = H.level()
    d["accessors"][2] = dict(box, count=100000)
    files = {"asset.gltf": d}
    out.append(H.Case(CLS, "flag_1M_refuses", files, declared="1.2e6 B", runs=[
        H.Run("validate", ["validate", "--max-memory", "1M", "{main}"], expect=H.REFUSE, verdict=True),
        H.Run("bake", ["bake", "{main}", "-o", "{out}/b.gltf", "--probe-size", "16", "--vpl-paths", "2000", "-q",
                       "--max-memory", "1M"], expect=H.REFUSE, verdict=True),
        H.Run("render", ["render", "{main}", "-o", "{out}/f.png", "--size", "32x32", "-q", "--max-memory", "1M"],
              expect=H.REFUSE, verdict=True)]))
    # raising the budget reaches the validator gate of bake and render too: a PNG header of
    # 16384^2 (2 GiB decoded with its copy; its one tiny IDAT does not decode, so nothing is
    # allocated) is refused by default and accepted by every command with --max-memory 4G
    big = textured(png(16384, 16384), "file")
    out.append(H.Case(CLS, "flag_4G_raises_png_16384", big, declared="2.1e9 B RGBA8 + copy", runs=[
        H.Run("validate", ["validate", "--max-memory", "4G", "{main}"], expect=(H.OK,), verdict=True),
        H.Run("bake", ["bake", "{main}", "-o", "{out}/b.gltf", "--probe-size", "16", "--vpl-paths", "2000", "-q",
                       "--max-memory", "4G"], expect=(H.OK,), verdict=True),
        H.Run("render", ["render", "{main}", "-o", "{out}/f.png", "--size", "32x32", "-q", "--max-memory", "4G"],
              expect=(H.OK,), verdict=True)]))
    out.append(H.Case(CLS, "flag_4G_accepts", files, declared="1.2e6 B", runs=[
        H.Run("validate", ["validate", "--max-memory", "4G", "{main}"], expect=(H.OK,), verdict=True),
        H.Run("render", ["render", "{main}", "-o", "{out}/f.png", "--size", "32x32", "-q", "--max-memory", "4G"],
              expect=(H.OK,), verdict=True)]))
    return out

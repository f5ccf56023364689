"""cases_coords.py: §1 of the safety issue, huge but finite coordinates:
node transforms, vertex data, instancing, animation keyframes, skins and
morph targets beyond the world-space limit (BN_GLTF_MAX_COORD = 1e7, the
spec's "Limits"), each refused by every command before any ray is built;
and coordinates just inside the limit, accepted (tests/hostile/README.md)."""
import base64
import struct

import hostile as H

CLS = "coords"


def set_node(i, **kv):
    def mut(d):
        d["nodes"][i].update(kv)
    return mut


def with_extra(d, blob):
    """Append blob to the level's buffer (a data: URI); returns its byte offset."""
    uri = d["buffers"][0]["uri"]
    b = base64.b64decode(uri.split(",", 1)[1])
    b += b"\0" * ((-len(b)) % 4)
    off = len(b)
    b += blob
    d["buffers"][0]["uri"] = H.data_uri(b)
    d["buffers"][0]["byteLength"] = len(b)
    return off


def add_accessor(d, floats, type_, count):
    off = with_extra(d, struct.pack("<%df" % len(floats), *floats))
    d["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": 4 * len(floats)})
    d["accessors"].append({"bufferView": len(d["bufferViews"]) - 1, "componentType": 5126, "count": count,
                           "type": type_})
    return len(d["accessors"]) - 1


def level_with(mut):
    d = H.level()
    mut(d)
    return {"asset.gltf": d}


def positions(scale):
    """The floor's positions scaled (min/max kept consistent)."""
    def mut(d):
        fl = [-2, 0, -2, 2, 0, -2, 2, 0, 2, -2, 0, 2]
        a = add_accessor(d, [x * scale for x in fl], "VEC3", 4)
        d["accessors"][a]["min"] = [-2 * scale, 0, -2 * scale]
        d["accessors"][a]["max"] = [2 * scale, 0, 2 * scale]
        d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = a
    return mut


def instancing(t):
    def mut(d):
        a = add_accessor(d, [0, 0, 0, t, 0, 0], "VEC3", 2)
        d["nodes"][1]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": a}}}
        d["extensionsUsed"].append("EXT_mesh_gpu_instancing")
    return mut


def animation(path, value):
    def mut(d):
        t = add_accessor(d, [0.0, 1.0], "SCALAR", 2)
        d["accessors"][t]["min"] = [0.0]
        d["accessors"][t]["max"] = [1.0]
        o = add_accessor(d, [1, 1, 1, value, value, value] if path == "scale" else [0, 0, 0, value, 0, 0], "VEC3", 2)
        d["animations"] = [{"samplers": [{"input": t, "output": o}],
                            "channels": [{"sampler": 0, "target": {"node": 1, "path": path}}]}]
    return mut


def morph(delta):
    def mut(d):
        a = add_accessor(d, [0, delta, 0] * 8, "VEC3", 8)
        d["accessors"][a]["min"] = [0, delta, 0]
        d["accessors"][a]["max"] = [0, delta, 0]
        d["meshes"][1]["primitives"][0]["targets"] = [{"POSITION": a}]
        d["meshes"][1]["weights"] = [1.0]
    return mut


def skin(ibm_t):
    def mut(d):
        ibm = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, ibm_t, 0, 0, 1]
        a = add_accessor(d, ibm, "MAT4", 1)
        j = add_accessor(d, [], "VEC4", 0)  # replaced below by real JOINTS/WEIGHTS
        del d["accessors"][j]
        d["bufferViews"].pop()
        off = with_extra(d, struct.pack("<32B", *([0, 0, 0, 0] * 8)))
        d["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": 32})
        d["accessors"].append({"bufferView": len(d["bufferViews"]) - 1, "componentType": 5121, "count": 8,
                               "type": "VEC4"})
        ja = len(d["accessors"]) - 1
        wa = add_accessor(d, [1, 0, 0, 0] * 8, "VEC4", 8)
        d["nodes"].append({"name": "joint"})
        d["nodes"][1]["skin"] = 0
        d["nodes"][1]["children"] = [len(d["nodes"]) - 1]
        d["skins"] = [{"joints": [len(d["nodes"]) - 1], "inverseBindMatrices": a}]
        prim = d["meshes"][1]["primitives"][0]
        prim["attributes"]["JOINTS_0"] = ja
        prim["attributes"]["WEIGHTS_0"] = wa
    return mut


def cases(ctx):
    C = []

    def c(name, mut, expect="refuse"):
        C.append(H.Case(CLS, name, level_with(mut), expect=expect))

    for v in ("1e30", "1e38", "1.5e7", "2e7"):
        c("translation_" + v, set_node(1, translation=[float(v), 0, 0]))
    c("translation_9e6_ok", set_node(1, translation=[9e6, 0, 0]), expect="accept")
    c("light_translation_1e30", set_node(2, translation=[0, 1e30, 0]))
    c("empty_node_translation_1e30", lambda d: (d["nodes"].append({"name": "far", "translation": [1e30, 0, 0]}),
                                                d["scenes"][0]["nodes"].append(len(d["nodes"]) - 1)))
    c("node_outside_scene_1e30", lambda d: d["nodes"].append({"name": "stray", "translation": [1e30, 0, 0]}))
    for v in ("1e30", "1e308"):
        c("scale_" + v, set_node(1, scale=[float(v)] * 3))
    c("scale_product_overflow", lambda d: (d["nodes"].append({"name": "p", "scale": [1e200] * 3, "children": [1]}),
                                           d["scenes"][0]["nodes"].__setitem__(1, len(d["nodes"]) - 1)))
    c("scale_tiny_ok", set_node(1, scale=[1e-30] * 3), expect="accept")
    c("matrix_1e30", set_node(1, matrix=[1e30, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]))
    c("matrix_translation_1e30", set_node(1, matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e30, 0, 0, 1]))
    c("positions_1e38", positions(1e38 / 2))
    c("positions_1e8", positions(5e7))
    c("positions_2e6_ok", positions(1e6), expect="accept")
    c("instance_translation_1e30", instancing(1e30))
    c("instance_translation_1e5_ok", instancing(1e5), expect="accept")
    c("anim_translation_1e30", animation("translation", 1e30))
    c("anim_scale_1e30", animation("scale", 1e30))
    c("anim_translation_10_ok", animation("translation", 10.0), expect="accept")
    c("morph_delta_1e38", morph(1e38))
    c("morph_delta_1_ok", morph(1.0), expect="accept")
    c("skin_ibm_1e30", skin(1e30))
    c("skin_ibm_ok", skin(0.0), expect="accept")
    c("camera_translation_1e30", lambda d: (
        d.__setitem__("cameras", [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]),
        d["nodes"].append({"name": "cam", "camera": 0, "translation": [0, 0, 1e30]}),
        d["scenes"][0]["nodes"].append(len(d["nodes"]) - 1)))
    return C

"""cases_json.py: §1 of the safety issue: one reading of the JSON for every
command (duplicate keys, numbers, shapes), and the disagreements between the
validator and the loaders found before (tests/hostile/README.md)."""
import json

import hostile as H

CLS = "agree"


def raw(text):
    return {"asset.gltf": text}


def with_level(mut, **kw):
    d = H.level(**kw)
    mut(d)
    return {"asset.gltf": d}


def dup_key_text(path_key, first, second):
    """The base level's JSON with a member written twice (first, then second
    value) at the object that `path_key` names ('root', 'node1', 'buffer0')."""
    d = H.level()
    return d, first, second


def dup_cases():
    out = []
    d = H.level()
    t = json.dumps(d)
    # a duplicate buffer uri: first the level's data URI, then one escaping the folder
    uri = d["buffers"][0]["uri"]
    out.append(H.Case(CLS, "dup_buffer_uri_escape",
                      raw(t.replace('"uri": "%s"' % uri, '"uri": "%s", "uri": "../../../etc/passwd"' % uri)),
                      expect="refuse"))
    out.append(H.Case(CLS, "dup_buffer_uri_escape_first",
                      raw(t.replace('"uri": "%s"' % uri, '"uri": "../../../etc/passwd", "uri": "%s"' % uri)),
                      expect="refuse"))
    out.append(H.Case(CLS, "dup_root_asset", raw(t.replace('"asset": {', '"asset": {"version": "1.0"}, "asset": {', 1)),
                      expect="refuse"))
    out.append(H.Case(CLS, "dup_node_mesh", raw(t.replace('"mesh": 0', '"mesh": 0, "mesh": 1', 1)), expect="refuse"))
    out.append(H.Case(CLS, "dup_same_value", raw(t.replace('"mesh": 0', '"mesh": 0, "mesh": 0', 1)), expect="refuse"))
    out.append(H.Case(CLS, "dup_in_extension",
                      raw(t.replace('"light": 0', '"light": 0, "light": 7', 1)), expect="refuse"))
    out.append(H.Case(CLS, "dup_in_extras",
                      raw(t.replace('"name": "floor", "mesh": 0', '"name": "floor", "mesh": 0, "extras": {"a": 1, "a": 2}', 1)),
                      expect="refuse"))
    out.append(H.Case(CLS, "dup_escaped_key",
                      raw(t.replace('"mesh": 0', '"mesh": 0, "m\\u0065sh": 1', 1)), expect="refuse"))
    return out


def number_cases():
    d = H.level()
    t = json.dumps(d)
    return [
        H.Case(CLS, "number_overflow_translation", raw(t.replace('"translation": [0, 0, 0]', '"translation": [1e400, 0, 0]')),
               expect="refuse"),
        H.Case(CLS, "number_overflow_count", raw(t.replace('"count": 4', '"count": 1e400', 1)), expect="refuse"),
        H.Case(CLS, "number_underflow_ok", raw(t.replace('"intensity": 5', '"intensity": 5.000000000000000000001e0')),
               expect="accept"),
        H.Case(CLS, "number_huge_int", raw(t.replace('"count": 4', '"count": 123456789012345678901234567890', 1)),
               expect="refuse"),
        H.Case(CLS, "mesh_index_float_huge", raw(t.replace('"mesh": 0', '"mesh": 1.2e29', 1)), expect="refuse"),
        H.Case(CLS, "mesh_index_fraction", raw(t.replace('"mesh": 0', '"mesh": 0.5', 1)), expect="refuse"),
        H.Case(CLS, "mesh_index_integral_float", raw(t.replace('"mesh": 0', '"mesh": 1.0', 1)), expect=None),
        H.Case(CLS, "mesh_index_negative", raw(t.replace('"mesh": 0', '"mesh": -1', 1)), expect="refuse"),
        H.Case(CLS, "mesh_index_string", raw(t.replace('"mesh": 0', '"mesh": "0"', 1)), expect="refuse"),
    ]


def set_(path, value):
    def mut(d):
        o = d
        for k in path[:-1]:
            o = o[k]
        o[path[-1]] = value
    return mut


def delete(path):
    def mut(d):
        o = d
        for k in path[:-1]:
            o = o[k]
        del o[path[-1]]
    return mut


def shape_cases():
    C = []

    def c(name, mut, expect="refuse"):
        C.append(H.Case(CLS, name, with_level(mut), expect=expect))

    c("matrix_15", set_(["nodes", 1, "matrix"], [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0]))
    c("matrix_17", set_(["nodes", 1, "matrix"], [1] * 17))
    c("matrix_and_trs", lambda d: d["nodes"][0].update(
        {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "translation": [1, 0, 0]}))
    c("translation_2", set_(["nodes", 1, "translation"], [0, 0]))
    c("rotation_string", set_(["nodes", 1, "rotation"], ["0", 0, 0, 1]))
    c("scale_object", set_(["nodes", 1, "scale"], {"x": 1}))
    c("position_scalar", set_(["accessors", 0, "type"], "SCALAR"))
    c("position_vec2", set_(["accessors", 0, "type"], "VEC2"))
    c("position_int", set_(["accessors", 0, "componentType"], 5125))
    c("indices_float", set_(["accessors", 1, "componentType"], 5126))
    c("indices_vec3", set_(["accessors", 1, "type"], "VEC3"))
    c("type_unknown", set_(["accessors", 0, "type"], "VEC5"))
    c("componenttype_unknown", set_(["accessors", 0, "componentType"], 5127))
    c("buffer_uri_self", set_(["buffers", 0, "uri"], "asset.gltf"))
    c("bytestride_0", set_(["bufferViews", 0, "byteStride"], 0))
    c("bytestride_neg", set_(["bufferViews", 0, "byteStride"], -12))
    c("bytestride_2", set_(["bufferViews", 0, "byteStride"], 2))
    c("bytestride_256", set_(["bufferViews", 0, "byteStride"], 256))
    c("bytestride_13", set_(["bufferViews", 0, "byteStride"], 13))
    c("bytestride_ok_12", set_(["bufferViews", 0, "byteStride"], 12), expect="accept")
    c("byteoffset_neg", set_(["bufferViews", 0, "byteOffset"], -1))
    c("accessor_byteoffset_neg", set_(["accessors", 0, "byteOffset"], -4))
    c("accessor_byteoffset_misaligned", set_(["accessors", 0, "byteOffset"], 2))
    c("bytelength_0", set_(["bufferViews", 0, "byteLength"], 0))
    c("buffer_bytelength_short", set_(["buffers", 0, "byteLength"], 10))
    c("primitives_empty", set_(["meshes", 0, "primitives"], []))
    c("attributes_empty", set_(["meshes", 0, "primitives", 0, "attributes"], {}))
    c("meshes_empty", lambda d: (d.__setitem__("meshes", []), [n.pop("mesh", None) for n in d["nodes"]]))
    c("nodes_empty_array", lambda d: (d.__setitem__("nodes", []), d["scenes"][0].__setitem__("nodes", [])))
    c("scene_nodes_dup", set_(["scenes", 0, "nodes"], [0, 0, 1, 2]))
    c("count_0", set_(["accessors", 1, "count"], 0))
    c("count_neg", set_(["accessors", 1, "count"], -3))
    c("indices_out_of_range", set_(["accessors", 1, "count"], 6), expect="accept")
    c("min_max_wrong_len", set_(["accessors", 0, "min"], [0, 0]))
    c("mode_9", set_(["meshes", 0, "primitives", 0, "mode"], 9))
    c("material_neg", set_(["meshes", 0, "primitives", 0, "material"], -2))
    c("light_index_big", set_(["nodes", 2, "extensions", "KHR_lights_punctual", "light"], 3))
    c("light_type_unknown", set_(["extensions", "KHR_lights_punctual", "lights", 0, "type"], "area"))
    c("children_self", set_(["nodes", 0, "children"], [0]))
    c("children_cycle", lambda d: (d["nodes"][0].__setitem__("children", [1]), d["nodes"][1].__setitem__("children", [0])))
    c("two_parents", lambda d: (d["nodes"][0].__setitem__("children", [2]), d["nodes"][1].__setitem__("children", [2])))
    c("scene_index_big", set_(["scene"], 4))
    c("asset_missing", delete(["asset"]))
    c("asset_version_missing", delete(["asset", "version"]))
    c("asset_version_number", set_(["asset", "version"], 2.0))
    c("root_array", lambda d: None)  # replaced below
    C[-1] = H.Case(CLS, "root_array", raw("[]"), expect="refuse")
    C.append(H.Case(CLS, "empty_file", raw(""), expect="refuse"))
    C.append(H.Case(CLS, "bom_prefix", raw("\ufeff" + json.dumps(H.level())), expect=None))
    C.append(H.Case(CLS, "nul_in_string", raw(json.dumps(H.level()).replace('"floor"', '"fl\\u0000oor"', 1)), expect=None))
    C.append(H.Case(CLS, "invalid_utf8", {"asset.gltf": json.dumps(H.level()).encode().replace(b'"floor"', b'"fl\xff\xfeoor"', 1)},
                    expect="refuse"))
    C.append(H.Case(CLS, "trailing_garbage", raw(json.dumps(H.level()) + " x"), expect="refuse"))
    C.append(H.Case(CLS, "trailing_comma", raw(json.dumps(H.level())[:-1] + ",}"), expect="refuse"))
    C.append(H.Case(CLS, "deep_nesting", raw(json.dumps(H.level())[:-1] + ', "extras": ' + "[" * 5000 + "]" * 5000 + "}"),
                    expect=None))
    return C


def good_cases():
    return [H.Case(CLS, "base_level", {"asset.gltf": H.level()}, expect="accept"),
            H.Case(CLS, "base_level_bin", H.level_files(), expect="accept"),
            H.Case(CLS, "base_level_glb", {"asset.glb": H.glb(_glb_doc(), H.level_bytes()[0])}, main="asset.glb",
                   expect="accept")]


def _glb_doc():
    d = H.level()
    del d["buffers"][0]["uri"]
    return d


def cases(ctx):
    return good_cases() + dup_cases() + number_cases() + shape_cases()

#!/usr/bin/env python3
"""make_fixtures.py: regenerate the validator fixtures in this folder.

One minimal failing asset per diagnostic id (<CODE>.gltf, or .glb), each a copy
of the valid base asset (good_base.gltf) with one planted error, and the
expected diagnostics of every fixture in expected.txt ("file code pointer",
pointer "-" for the document). A developer tool: the fixtures are committed;
tests/unit/test_validator.c checks that the validator reports exactly the listed
diagnostics for every file (and nothing for the good_*.gltf ones).

The probe images (*.exr) are written by tests/tools/make_probe_fixtures
(build/.../tests/make_probe_fixtures tests/validator).

The material is copper with the rational model and effective n, k that
`burnish metals --json` printed for Cu.
"""
import base64, copy, json, math, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))

CU = {
    "metal": "Cu",
    "ior": [0.22045041, 1.04440228, 1.29469456],
    "extinction": [3.37989906, 2.62516196, 2.36127414],
    "fresnel": {"model": "rational", "f0": [0.931713248, 0.622654865, 0.522307515],
                "t": [6.12245772, 7.59446096, 7.14640977], "a": [0.181888032, 0.119074744, 0.0837306777],
                "maxError": 0.00172929},
}
AU_F0 = [1.03755951, 0.728354513, 0.364592293]


def buffer_bytes(vpl_pos=None, vpl_nrm=None, vpl_flux=None, idx=None):
    pos = [0, 0, 0, 1, 0, 0, 0, 1, 0]
    idx = idx or [0, 1, 2]
    vpl_pos = vpl_pos or [0.5, 0.5, 0.5, -0.5, 0.5, 0.5]
    vpl_nrm = vpl_nrm or [0, -1, 0, 0, -1, 0]
    vpl_flux = vpl_flux or [4, 4, 4, 1, 1, 1]
    lut = [1, 1, 1, 0.93, 0.62, 0.52]
    b = struct.pack("<9f", *pos) + struct.pack("<3H", *idx) + b"\0\0"
    b += struct.pack("<6f", *vpl_pos) + struct.pack("<6f", *vpl_nrm) + struct.pack("<6f", *vpl_flux)
    b += struct.pack("<6f", *lut)
    return b


def base():
    data = buffer_bytes()
    return {
        "asset": {"version": "2.0", "generator": "tests/validator/make_fixtures.py"},
        "extensionsUsed": ["BURNISH_metals"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "sphere", "mesh": 0, "extensions": {"BURNISH_metals": {"dynamic": True, "probe": 0}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"name": "copper",
                       "pbrMetallicRoughness": {"baseColorFactor": [0.931713248, 0.622654865, 0.522307515, 1.0],
                                                "metallicFactor": 1.0, "roughnessFactor": 0.1},
                       "extensions": {"BURNISH_metals": copy.deepcopy(CU)}}],
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36, "target": 34962},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6, "target": 34963},
            {"buffer": 0, "byteOffset": 44, "byteLength": 24},
            {"buffer": 0, "byteOffset": 68, "byteLength": 24},
            {"buffer": 0, "byteOffset": 92, "byteLength": 24},
            {"buffer": 0, "byteOffset": 116, "byteLength": 24},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC3"},
            {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "VEC3"},
            {"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC3"},
        ],
        "extensions": {"BURNISH_metals": {
            "version": "1.0",
            "generator": "tests/validator/make_fixtures.py",
            "resources": [{"uri": "probe.radiance.exr", "mimeType": "image/x-exr"}],
            "probes": [{"position": [0.3, 0.3, 0.0], "size": 4, "radiance": 0, "far": 100.0}],
            "virtualLights": {"position": 2, "normal": 3, "flux": 4, "clamp": 0.1, "paths": 100},
        }},
    }


def conductor(n, k, mu):
    """Exact unpolarized conductor Fresnel (real-arithmetic form, docs/methods.md §1.1)."""
    s2 = 1.0 - mu * mu
    t0 = n * n - k * k - s2
    A = math.sqrt(t0 * t0 + 4 * n * n * k * k)
    a = math.sqrt(max((A + t0) / 2, 0.0))
    rs = (A + mu * mu - 2 * a * mu) / (A + mu * mu + 2 * a * mu)
    rp = rs * (mu * mu * A + s2 * s2 - 2 * a * mu * s2) / (mu * mu * A + s2 * s2 + 2 * a * mu * s2)
    return (rs + rp) / 2


def with_lut(d):
    """Cu with a 64-entry LUT of the exact Fresnel of its effective n, k."""
    vals = []
    for i in range(64):
        mu = (i / 63.0) ** 2
        vals += [conductor(CU["ior"][c], CU["extinction"][c], mu) for c in range(3)]
    raw = struct.pack("<%df" % len(vals), *vals)
    d["buffers"].append({"byteLength": len(raw),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(raw).decode()})
    d["bufferViews"].append({"buffer": 1, "byteOffset": 0, "byteLength": len(raw)})
    d["accessors"].append({"bufferView": 6, "componentType": 5126, "count": 64, "type": "VEC3"})
    mat(d)["fresnel"] = {"model": "lut", "f0": [vals[-3], vals[-2], vals[-1]], "lut": 6}
    return d


def set_buffer(d, **kw):
    data = buffer_bytes(**kw)
    d["buffers"][0] = {"byteLength": len(data),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}


def ext(d):
    return d["extensions"]["BURNISH_metals"]


def mat(d):
    return d["materials"][0]["extensions"]["BURNISH_metals"]


def node(d, i=0):
    return d["nodes"][i]["extensions"]["BURNISH_metals"]


E = "/extensions/BURNISH_metals"
M = "/materials/0/extensions/BURNISH_metals"
N = "/nodes/0/extensions/BURNISH_metals"

cases = []  # (code, mutate(d) -> None, [(code, pointer)])


def case(code, expect):
    """code: the fixture's file name without .gltf (the id it plants, or the
    id and a suffix when an id has several fixtures)."""
    def deco(f):
        cases.append((code, f, expect))
        return f
    return deco


@case("ASSET_VERSION", [("ASSET_VERSION", "/asset/version")])
def _(d): d["asset"]["version"] = "1.0"

@case("ASSET_VERSION_major3", [("ASSET_VERSION", "/asset/version")])
def _(d): d["asset"]["version"] = "3.0"

@case("ASSET_VERSION_min", [("ASSET_VERSION", "/asset/minVersion")])
def _(d): d["asset"]["minVersion"] = "2.1"

@case("UNDECLARED_EXTENSION", [("UNDECLARED_EXTENSION", "-")])
def _(d): del d["extensionsUsed"]

@case("UNDECLARED_EXTENSION_other", [("UNDECLARED_EXTENSION", "/nodes/0/extensions/KHR_materials_clearcoat"),
                                     ("UNDECLARED_EXTENSION", "/extensionsRequired/0")])
def _(d):
    d["materials"][0]["extensions"]["KHR_materials_clearcoat"] = {"clearcoatFactor": 1}
    d["nodes"][0]["extensions"]["KHR_materials_clearcoat"] = {}  # first in document order; the material's is not repeated
    d["extensionsRequired"] = ["KHR_mesh_quantization"]

@case("EXTENSION_REQUIRED", [("EXTENSION_REQUIRED", "/extensionsRequired/0")])
def _(d): d["extensionsRequired"] = ["BURNISH_metals"]

@case("UNSUPPORTED_VERSION", [("UNSUPPORTED_VERSION", E + "/version")])
def _(d): ext(d)["version"] = "2.0"

@case("TYPE_MISMATCH", [("TYPE_MISMATCH", N + "/dynamic")])
def _(d): node(d)["dynamic"] = "yes"

@case("REQUIRED_MISSING", [("REQUIRED_MISSING", E + "/probes/0")])
def _(d): del ext(d)["probes"][0]["far"]

@case("VALUE_OUT_OF_RANGE", [("VALUE_OUT_OF_RANGE", E + "/virtualLights/clamp")])
def _(d): ext(d)["virtualLights"]["clamp"] = 0

@case("ARRAY_LENGTH", [("ARRAY_LENGTH", E + "/probes/0/position")])
def _(d): ext(d)["probes"][0]["position"] = [0, 0]

@case("ENUM_VALUE", [("ENUM_VALUE", M + "/fresnel/model")])
def _(d): mat(d)["fresnel"]["model"] = "fancy"

@case("UNEXPECTED_PROPERTY", [("UNEXPECTED_PROPERTY", E + "/colour")])
def _(d): ext(d)["colour"] = 1

@case("ONE_OF", [("ONE_OF", E + "/resources/0")])
def _(d): ext(d)["resources"][0]["bufferView"] = 0

@case("INDEX_OUT_OF_RANGE", [("INDEX_OUT_OF_RANGE", "/nodes/0/mesh")])
def _(d): d["nodes"][0]["mesh"] = 5

@case("ACCESSOR_OUT_OF_BOUNDS", [("ACCESSOR_OUT_OF_BOUNDS", "/accessors/0")])
def _(d): d["accessors"][0]["count"] = 300

@case("BUFFER_UNREADABLE", [("BUFFER_UNREADABLE", "/buffers/0")])
def _(d): d["buffers"][0]["byteLength"] += 100

@case("URI_ESCAPES", [("URI_ESCAPES", E + "/resources/0/uri")])
def _(d): ext(d)["resources"][0]["uri"] = "../validator/probe.radiance.exr"

@case("NODE_HIERARCHY", [("NODE_HIERARCHY", "/nodes/0/children/0")])
def _(d): d["nodes"][0]["children"] = [0]

@case("ACCESSOR_TYPE", [("ACCESSOR_TYPE", E + "/virtualLights/flux")])
def _(d): ext(d)["virtualLights"]["flux"] = 1

@case("VPL_COUNT_MISMATCH", [("VPL_COUNT_MISMATCH", E + "/virtualLights")])
def _(d): d["accessors"][3]["count"] = 1

@case("VPL_NOT_FINITE", [("VPL_NOT_FINITE", E + "/virtualLights")])
def _(d): set_buffer(d, vpl_pos=[0.5, float("nan"), 0.5, -0.5, 0.5, 0.5])

@case("VPL_NEGATIVE_FLUX", [("VPL_NEGATIVE_FLUX", E + "/virtualLights")])
def _(d): set_buffer(d, vpl_flux=[4, 4, 4, 1, -1, 1])

@case("VPL_NORMAL_NOT_UNIT", [("VPL_NORMAL_NOT_UNIT", E + "/virtualLights")])
def _(d): set_buffer(d, vpl_nrm=[0, -2, 0, 0, -1, 0])

@case("VPL_NOT_SORTED", [("VPL_NOT_SORTED", E + "/virtualLights")])
def _(d): set_buffer(d, vpl_flux=[1, 1, 1, 4, 4, 4])

@case("RESOURCE_UNREADABLE", [("RESOURCE_UNREADABLE", E + "/resources/0/uri")])
def _(d): ext(d)["resources"][0]["uri"] = "missing.exr"

@case("RESOURCE_NOT_EXR", [("RESOURCE_NOT_EXR", E + "/resources/0")])
def _(d): ext(d)["resources"][0]["uri"] = "not-an-exr.exr"

@case("PROBE_IMAGE_SIZE", [("PROBE_IMAGE_SIZE", E + "/probes/0/radiance")])
def _(d): ext(d)["probes"][0]["size"] = 8

@case("PROBE_IMAGE_NOT_FINITE", [("PROBE_IMAGE_NOT_FINITE", E + "/resources/0")])
def _(d): ext(d)["resources"][0]["uri"] = "probe.nan.exr"; ext(d)["probes"][0]["size"] = 1

@case("PROBE_RADIANCE_NEGATIVE", [("PROBE_RADIANCE_NEGATIVE", E + "/probes/0/radiance")])
def _(d): ext(d)["resources"][0]["uri"] = "probe.negative.exr"

@case("PROBE_DISTANCE_INVALID", [("PROBE_DISTANCE_INVALID", E + "/probes/0/radiance")])
def _(d): ext(d)["probes"][0]["far"] = 1.0

@case("PROBE_SIZE_NOT_POW2", [("PROBE_SIZE_NOT_POW2", E + "/probes/0/size")])
def _(d): ext(d)["probes"][0]["size"] = 6

@case("PROBE_INFLUENCE_EMPTY", [("PROBE_INFLUENCE_EMPTY", E + "/probes/0/influence")])
def _(d): ext(d)["probes"][0]["influence"] = {"min": [1, -1, -1], "max": [-1, 1, 1]}

@case("SPECULAR_ROUGHNESS_ORDER", [("SPECULAR_ROUGHNESS_ORDER", E + "/probes/0/specular/roughness/1")])
def _(d): ext(d)["probes"][0]["specular"] = {"resource": 0, "size": 4, "roughness": [0.5, 0.2]}

@case("PROBE_UNUSED", [("PROBE_UNUSED", E + "/probes/0")])
def _(d): del d["nodes"][0]["extensions"]

@case("NONPHYSICAL_IOR", [("NONPHYSICAL_IOR", M + "/ior/0")])
def _(d): mat(d)["ior"][0] = -1.0

@case("FRESNEL_PARAMS_MISSING", [("FRESNEL_PARAMS_MISSING", M + "/fresnel")])
def _(d): del mat(d)["fresnel"]["t"]

@case("FRESNEL_INCONSISTENT", [("FRESNEL_INCONSISTENT", M + "/fresnel")])
def _(d):
    mat(d)["fresnel"] = {"model": "schlick", "f0": [0.95, 0.95, 0.95]}
    d["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = [0.95, 0.95, 0.95, 1.0]

@case("UNKNOWN_METAL", [("UNKNOWN_METAL", M + "/metal")])
def _(d): mat(d)["metal"] = "Xx"

@case("BASE_COLOR_FALLBACK", [("BASE_COLOR_FALLBACK", "/materials/0/pbrMetallicRoughness/baseColorFactor")])
def _(d): d["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = [1, 1, 1, 1]

@case("METALLIC_NOT_ONE", [("METALLIC_NOT_ONE", "/materials/0/pbrMetallicRoughness")])
def _(d): d["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 0.5

@case("NODE_PROBE_NO_MESH", [("NODE_PROBE_NO_MESH", "/nodes/1/extensions/BURNISH_metals/probe")])
def _(d):
    d["nodes"].append({"name": "empty", "extensions": {"BURNISH_metals": {"probe": 0}}})
    d["scenes"][0]["nodes"].append(1)

@case("DYNAMIC_WITHOUT_PROBE", [("DYNAMIC_WITHOUT_PROBE", "/nodes/1/extensions/BURNISH_metals")])
def _(d):
    d["nodes"].append({"name": "second", "mesh": 0, "extensions": {"BURNISH_metals": {"dynamic": True}}})
    d["scenes"][0]["nodes"].append(1)


# ---- core glTF values, array lengths and the extension objects burnish reads ----

def add_texture(d):
    """A texture whose image the validator does not decode (core images are
    not checked)."""
    d["images"] = [{"uri": "probe.radiance.exr", "mimeType": "image/png"}]
    d["textures"] = [{"source": 0}]


def used(d, *names):
    for n in names:
        if n not in d["extensionsUsed"]:
            d["extensionsUsed"].append(n)


def add_buffer(d, raw):
    d["buffers"].append({"byteLength": len(raw),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(raw).decode()})
    return len(d["buffers"]) - 1


@case("CORE_MATERIAL_VALUES", [
    ("VALUE_OUT_OF_RANGE", "/materials/0/emissiveFactor/0"),
    ("VALUE_OUT_OF_RANGE", "/materials/0/pbrMetallicRoughness/roughnessFactor"),
    ("VALUE_OUT_OF_RANGE", "/materials/0/alphaCutoff"),
    ("ENUM_VALUE", "/materials/0/alphaMode"),
    ("VALUE_OUT_OF_RANGE", "/materials/1/occlusionTexture/strength"),
    ("ARRAY_LENGTH", "/materials/1/pbrMetallicRoughness/baseColorFactor"),
    ("VALUE_OUT_OF_RANGE", "/materials/1/extensions/KHR_materials_emissive_strength/emissiveStrength"),
    ("ARRAY_LENGTH", "/materials/1/normalTexture/extensions/KHR_texture_transform/offset"),
    ("TYPE_MISMATCH", "/materials/1/normalTexture/extensions/KHR_texture_transform/rotation"),
    ("TYPE_MISMATCH", "/materials/1/normalTexture/extensions/KHR_texture_transform/texCoord"),
    ("REQUIRED_MISSING", "/materials/1/emissiveTexture"),
])
def _(d):
    m = d["materials"][0]
    m["emissiveFactor"] = [2, 0, 0]
    m["pbrMetallicRoughness"]["roughnessFactor"] = 1.5
    m["alphaCutoff"] = -1
    m["alphaMode"] = "CUTOUT"
    add_texture(d)
    used(d, "KHR_materials_emissive_strength", "KHR_texture_transform")
    d["materials"].append({"name": "unused",
                           "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1]},
                           "occlusionTexture": {"index": 0, "strength": 2},
                           "normalTexture": {"index": 0, "extensions": {"KHR_texture_transform": {
                               "offset": [0], "rotation": "x", "texCoord": -1}}},
                           "emissiveTexture": {"texCoord": 0},
                           "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": -1}}})

@case("INDEX_OUT_OF_RANGE_texcoord", [("INDEX_OUT_OF_RANGE", "/meshes/0/primitives/0/material")])
def _(d):
    add_texture(d)
    used(d, "KHR_texture_transform")
    d["materials"][0]["emissiveTexture"] = {"index": 0, "extensions": {"KHR_texture_transform": {"texCoord": 1}}}
    d["accessors"].append({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC2"})
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 6  # set 0 exists, the transform reads set 1

@case("ACCESSOR_TYPE_attributes", [("ACCESSOR_TYPE", "/meshes/0/primitives/0/attributes/NORMAL"),
                                   ("ACCESSOR_TYPE", "/meshes/0/primitives/0/indices")])
def _(d):
    d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1  # SCALAR UNSIGNED_SHORT
    d["meshes"][0]["primitives"][0]["indices"] = 0               # VEC3 FLOAT

@case("CORE_ACCESSOR_VALUES", [
    ("ARRAY_LENGTH", "/accessors/0/max"),
    ("VALUE_OUT_OF_RANGE", "/accessors/9/normalized"),
    ("ENUM_VALUE", "/accessors/2/sparse/indices/componentType"),
    ("ACCESSOR_OUT_OF_BOUNDS", "/accessors/3/sparse/values"),
    ("REQUIRED_MISSING", "/accessors/4/sparse"),
    ("ENUM_VALUE", "/samplers/0/wrapS"),
    ("ENUM_VALUE", "/meshes/0/primitives/0/mode"),
    ("REQUIRED_MISSING", "/meshes/1/primitives/0/attributes/POSITION"),
])
def _(d):
    a = d["accessors"]
    a[0]["max"] = [1, 1]
    a[5]["normalized"] = False
    # sparse VPL-like accessors (the VPL rules read accessors 2..4 without sparse: use copies)
    for k in (2, 3, 4):
        a.append(dict(a[k]))
    a[2] = dict(a[6], sparse={"count": 1, "indices": {"bufferView": 1, "componentType": 5126},
                              "values": {"bufferView": 2}})
    a[3] = dict(a[7], sparse={"count": 2, "indices": {"bufferView": 1, "componentType": 5123},
                              "values": {"bufferView": 2, "byteOffset": 20}})
    a[4] = dict(a[8], sparse={"count": 1, "indices": {"bufferView": 1, "componentType": 5123}})
    ext(d)["virtualLights"].update({"position": 6, "normal": 7, "flux": 8})
    a.append({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "normalized": True})
    d["samplers"] = [{"wrapS": 1234}]
    a.append({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"})  # no min/max
    d["meshes"].append({"primitives": [{"attributes": {"POSITION": len(a) - 1}}]})
    d["meshes"][0]["primitives"][0]["mode"] = 9

@case("CORE_NODE_VALUES", [
    ("ARRAY_LENGTH", "/nodes/0/translation"),
    ("TYPE_MISMATCH", "/nodes/0/scale/0"),
    ("ARRAY_LENGTH", "/nodes/1/matrix"),
    ("VALUE_OUT_OF_RANGE", "/nodes/2/rotation/0"),
])
def _(d):
    d["nodes"][0]["translation"] = [0, 0]
    d["nodes"][0]["scale"] = ["1", 1, 1]
    d["nodes"].append({"name": "m", "matrix": [1] * 15})
    d["nodes"].append({"name": "r", "rotation": [2, 0, 0, 1]})

@case("NODE_TRANSFORM", [("NODE_TRANSFORM", "/nodes/0/rotation"), ("NODE_TRANSFORM", "/nodes/1/matrix")])
def _(d):
    d["nodes"][0]["rotation"] = [0, 0, 0, 0.5]
    d["nodes"].append({"name": "both", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "translation": [1, 0, 0]})

@case("MORPH_WEIGHTS", [("MORPH_WEIGHTS", "/nodes/0/weights"), ("MORPH_WEIGHTS", "/meshes/0/weights")])
def _(d):
    d["nodes"][0]["weights"] = [0.5]
    d["meshes"][0]["weights"] = [0.5, 0.5]

LIGHTS = "/extensions/KHR_lights_punctual/lights"

@case("LIGHT_SPOT_ANGLES", [("LIGHT_SPOT_ANGLES", LIGHTS + "/0/spot/outerConeAngle")])
def _(d):
    used(d, "KHR_lights_punctual")
    d["extensions"]["KHR_lights_punctual"] = {"lights": [
        {"type": "spot", "intensity": 10, "spot": {"innerConeAngle": 0.8, "outerConeAngle": 0.5}}]}
    d["nodes"].append({"name": "lamp", "extensions": {"KHR_lights_punctual": {"light": 0}}})
    d["scenes"][0]["nodes"].append(1)

@case("CORE_LIGHT_VALUES", [
    ("VALUE_OUT_OF_RANGE", LIGHTS + "/0/intensity"),
    ("ARRAY_LENGTH", LIGHTS + "/0/color"),
    ("ENUM_VALUE", LIGHTS + "/1/type"),
    ("REQUIRED_MISSING", LIGHTS + "/2"),
    ("VALUE_OUT_OF_RANGE", LIGHTS + "/3/spot/outerConeAngle"),
    ("VALUE_OUT_OF_RANGE", LIGHTS + "/3/range"),
])
def _(d):
    used(d, "KHR_lights_punctual")
    d["extensions"]["KHR_lights_punctual"] = {"lights": [
        {"type": "point", "intensity": -1, "color": [1, 1]},
        {"type": "area"},
        {"type": "spot"},
        {"type": "spot", "range": 0, "spot": {"outerConeAngle": 2.0}}]}

INST = "/nodes/0/extensions/EXT_mesh_gpu_instancing"

@case("INSTANCING_INVALID", [("INSTANCING_INVALID", INST + "/attributes/ROTATION"),
                             ("INSTANCING_INVALID", "/nodes/1/extensions/EXT_mesh_gpu_instancing")])
def _(d):
    used(d, "EXT_mesh_gpu_instancing")
    d["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = {"attributes": {"TRANSLATION": 2, "ROTATION": 3}}
    d["nodes"].append({"name": "no mesh", "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 2}}}})

@case("INDEX_OUT_OF_RANGE_ext", [
    ("INDEX_OUT_OF_RANGE", INST + "/attributes/TRANSLATION"),
    ("INDEX_OUT_OF_RANGE", "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression/bufferView"),
    ("INDEX_OUT_OF_RANGE", "/bufferViews/5/extensions/EXT_meshopt_compression/buffer"),
    ("INDEX_OUT_OF_RANGE", "/textures/0/extensions/KHR_texture_basisu/source"),
    ("INDEX_OUT_OF_RANGE", "/nodes/1/extensions/KHR_lights_punctual/light"),
    ("EXTENSION_NOT_INTERPRETED", "/extensionsUsed/4"),  # KHR_texture_basisu: core source fallback
])
def _(d):
    used(d, "EXT_mesh_gpu_instancing", "KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_texture_basisu",
         "KHR_lights_punctual")
    d["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = {"attributes": {"TRANSLATION": 99}}
    d["meshes"][0]["primitives"][0]["extensions"] = {"KHR_draco_mesh_compression": {
        "bufferView": 9, "attributes": {"POSITION": 0}}}
    d["bufferViews"][5]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": 5, "byteLength": 24, "byteStride": 12, "count": 2, "mode": "ATTRIBUTES"}}
    add_texture(d)
    d["textures"][0]["extensions"] = {"KHR_texture_basisu": {"source": 7}}
    d["nodes"].append({"name": "lamp", "extensions": {"KHR_lights_punctual": {"light": 3}}})

@case("COMPRESSION_PARAMS", [("COMPRESSION_PARAMS", "/bufferViews/0/extensions/EXT_meshopt_compression"),
                             ("COMPRESSION_PARAMS", "/bufferViews/1/extensions/EXT_meshopt_compression")])
def _(d):
    used(d, "EXT_meshopt_compression")
    d["bufferViews"][0]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": 0, "byteLength": 36, "byteStride": 12, "count": 3, "mode": "TRIANGLES"}}
    d["bufferViews"][1]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": 0, "byteOffset": 36, "byteLength": 6, "byteStride": 2, "count": 4, "mode": "INDICES"}}

@case("COMPRESSION_PARAMS_draco", [
    ("COMPRESSION_PARAMS", "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression/attributes/NORMAL"),
    ("COMPRESSION_PARAMS", "/meshes/0/primitives/0/mode")])
def _(d):
    used(d, "KHR_draco_mesh_compression")
    d["meshes"][0]["primitives"][0]["mode"] = 1
    d["meshes"][0]["primitives"][0]["extensions"] = {"KHR_draco_mesh_compression": {
        "bufferView": 0, "attributes": {"POSITION": 0, "NORMAL": 1}}}

@case("ACCESSOR_OUT_OF_BOUNDS_meshopt", [("ACCESSOR_OUT_OF_BOUNDS", "/bufferViews/0/extensions/EXT_meshopt_compression")])
def _(d):
    used(d, "EXT_meshopt_compression")
    d["bufferViews"][0]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": 0, "byteOffset": 100, "byteLength": 4000, "byteStride": 12, "count": 3, "mode": "ATTRIBUTES"}}

@case("LOAD_REFUSED", [("LOAD_REFUSED", "/meshes/0/primitives/0/indices")])
def _(d): set_buffer(d, idx=[0, 1, 7])  # an index past the 3 vertices: the loader refuses it

@case("COORDINATE_RANGE", [("COORDINATE_RANGE", "/nodes/0")])
def _(d): d["nodes"][0]["translation"] = [1e30, 0, 0]
# an accessor without a bufferView (legal: zeros) whose count declares 1.2e9 bytes of floats,
# over the default memory budget of 1 GiB (docs/conventions.md "Memory budget")
@case("MEMORY_BUDGET", [("MEMORY_BUDGET", "/accessors/6/count")])
def _(d):
    d["accessors"].append({"componentType": 5126, "count": 100000000, "type": "VEC3"})


@case("INSTANCE_PROBES", [("INSTANCE_PROBES", N + "/instanceProbes"),
                          ("INSTANCE_PROBES", "/nodes/1/extensions/BURNISH_metals/instanceProbes"),
                          ("INDEX_OUT_OF_RANGE", "/nodes/1/extensions/BURNISH_metals/instanceProbes/1")])
def _(d):
    used(d, "EXT_mesh_gpu_instancing")
    d["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = {"attributes": {"TRANSLATION": 2}}
    node(d)["instanceProbes"] = [0]
    d["nodes"].append({"name": "single", "mesh": 0,
                       "extensions": {"BURNISH_metals": {"dynamic": True, "probe": 0, "instanceProbes": [0, 3]}}})
    d["scenes"][0]["nodes"].append(1)

@case("UNSUPPORTED_EXTENSION", [("UNSUPPORTED_EXTENSION", "/extensionsRequired/0")])
def _(d):
    used(d, "EXT_no_such_extension")
    d["extensionsRequired"] = ["EXT_no_such_extension"]

@case("EXTENSION_NOT_INTERPRETED", [("EXTENSION_NOT_INTERPRETED", "/extensionsUsed/1")])
def _(d):
    used(d, "KHR_materials_clearcoat")
    d["materials"][0]["extensions"]["KHR_materials_clearcoat"] = {"clearcoatFactor": 1}

@case("COMPRESSED_DATA_INVALID", [("COMPRESSED_DATA_INVALID", "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression")])
def _(d):
    used(d, "KHR_draco_mesh_compression")
    b = add_buffer(d, b"this is not a Draco mesh, only text".ljust(48, b"."))
    d["bufferViews"].append({"buffer": b, "byteLength": 48})
    d["meshes"][0]["primitives"][0]["extensions"] = {"KHR_draco_mesh_compression": {
        "bufferView": len(d["bufferViews"]) - 1, "attributes": {"POSITION": 0}}}
    d["extensionsRequired"] = ["KHR_draco_mesh_compression"]

@case("COMPRESSED_DATA_INVALID_meshopt", [("COMPRESSED_DATA_INVALID", "/bufferViews/0/extensions/EXT_meshopt_compression")])
def _(d):
    used(d, "EXT_meshopt_compression")
    b = add_buffer(d, b"not meshopt: its 0xa0 header byte is missing".ljust(48, b"."))
    d["bufferViews"][0]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": b, "byteLength": 48, "byteStride": 12, "count": 3, "mode": "ATTRIBUTES"}}

@case("EXTENSION_STRIPPED_unnamed", [("EXTENSION_STRIPPED", "/accessors/2"), ("EXTENSION_STRIPPED", "/materials/0")])
def _(d):
    strip(d)


@case("EXTENSION_STRIPPED_generator", [("EXTENSION_STRIPPED", "/asset/generator"), ("EXTENSION_STRIPPED", "/materials/0")])
def _(d):
    strip(d)
    d["asset"]["generator"] = "burnish 0.1.0"  # a tool that kept the generator


def strip(d):
    """Remove BURNISH_metals as gltf-transform copy does without the extension
    registered: the name from extensionsUsed/Required, the root, material and
    node objects; accessors are kept."""
    for key in ("extensionsUsed", "extensionsRequired"):
        if key in d:
            d[key] = [e for e in d[key] if e != "BURNISH_metals"]
            if not d[key]:
                del d[key]
    for obj in [d] + d.get("materials", []) + d.get("nodes", []):
        ex = obj.get("extensions", {})
        ex.pop("BURNISH_metals", None)
        if "extensions" in obj and not ex:
            del obj["extensions"]
    d["asset"]["generator"] = "glTF-Transform v4.1.0"


def stripped_bake():
    """The baked sample level tests/golden/input/rough (a burnish bake with
    probes, VPLs and a metal), stripped, its buffer embedded. Expected: one
    EXTENSION_STRIPPED at the first accessor named like the baker's VPL
    accessors, one per material whose metallicFactor (default 1) is 1."""
    src = os.path.join(HERE, "..", "golden", "input", "rough")
    d = json.load(open(os.path.join(src, "rough.gltf")))
    assert "BURNISH_metals" in d["extensionsUsed"]
    strip(d)
    for b in d["buffers"]:
        raw = open(os.path.join(src, b["uri"]), "rb").read()
        b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(raw).decode()
    expect = []
    first = min(i for i, a in enumerate(d["accessors"]) if a.get("name", "").startswith("BURNISH_metals VPL"))
    expect.append(("EXTENSION_STRIPPED", "/accessors/%d" % first))
    for i, m in enumerate(d["materials"]):
        if m.get("pbrMetallicRoughness", {}).get("metallicFactor", 1.0) == 1.0:
            expect.append(("EXTENSION_STRIPPED", "/materials/%d" % i))
    return d, expect


def good_instancing():
    d = base()
    used(d, "EXT_mesh_gpu_instancing")
    d["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = {"attributes": {"TRANSLATION": 2}}
    node(d)["instanceProbes"] = [0, 0]
    return d


def dump(d):
    return json.dumps(d, indent=2, allow_nan=False if not _has_nan(d) else True) + "\n"


def _has_nan(o):
    if isinstance(o, float):
        return math.isnan(o) or math.isinf(o)
    if isinstance(o, dict):
        return any(_has_nan(v) for v in o.values())
    if isinstance(o, list):
        return any(_has_nan(v) for v in o)
    return False


def glb(d):
    js = json.dumps(d, separators=(",", ":")).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    total = 12 + 8 + len(js)
    return struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<II", len(js), 0x4E4F534A) + js


def main():
    expected = []
    write = lambda name, text, mode="w": open(os.path.join(HERE, name), mode).write(text)
    write("good_base.gltf", dump(base()))
    g = base()
    mat(g)["fresnel"] = {"model": "conductor"}
    write("good_conductor.gltf", dump(g))
    write("good_lut.gltf", dump(with_lut(base())))
    write("good_instancing.gltf", dump(good_instancing()))
    sd, sexp = stripped_bake()
    write("EXTENSION_STRIPPED.gltf", json.dumps(sd, indent=1) + "\n")
    for c, p in sexp:
        expected.append(("EXTENSION_STRIPPED.gltf", c, p))
    open(os.path.join(HERE, "good_base.glb"), "wb").write(glb(base()))
    for code, mutate, expect in cases:
        d = base()
        mutate(d)
        write(code + ".gltf", dump(d))
        for c, p in expect:
            expected.append((code + ".gltf", c, p))
    # syntax-level fixtures
    write("JSON_SYNTAX.gltf", dump(base())[:200])
    expected.append(("JSON_SYNTAX.gltf", "JSON_SYNTAX", "-"))
    bad = bytearray(glb(base()))
    struct.pack_into("<I", bad, 8, len(bad) + 16)  # header length disagrees with the file
    open(os.path.join(HERE, "GLB_CONTAINER.glb"), "wb").write(bytes(bad))
    expected.append(("GLB_CONTAINER.glb", "GLB_CONTAINER", "-"))
    # a folder cannot be read as a file
    os.makedirs(os.path.join(HERE, "IO_ERROR.gltf"), exist_ok=True)
    write("IO_ERROR.gltf/README.md", "A folder named like an asset: reading it fails (the IO_ERROR fixture).\n")
    expected.append(("IO_ERROR.gltf", "IO_ERROR", "-"))
    # duplicate member: json.dumps cannot write one, so patch the text
    t = dump(base()).replace('"dynamic": true,', '"dynamic": true,\n          "dynamic": true,', 1)
    write("DUPLICATE_KEY.gltf", t)
    expected.append(("DUPLICATE_KEY.gltf", "DUPLICATE_KEY", N + "/dynamic"))
    t = dump(base()).replace('"far": 100.0', '"far": 1e999', 1)
    write("NON_FINITE_NUMBER.gltf", t)
    expected.append(("NON_FINITE_NUMBER.gltf", "NON_FINITE_NUMBER", E + "/probes/0/far"))
    write("not-an-exr.exr", "this is not an OpenEXR file\n")
    with open(os.path.join(HERE, "expected.txt"), "w") as f:
        f.write("# file code pointer (pointer - = the document); generated by make_fixtures.py\n")
        for row in sorted(expected):
            f.write(" ".join(row) + "\n")


if __name__ == "__main__":
    main()

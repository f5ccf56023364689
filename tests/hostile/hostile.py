"""hostile.py: what the hostile suite's case modules share (tests/hostile/README.md).

A case is a small folder of files (the asset a hostile user hands burnish) and
the runs to try on it. By default the runs are the verdict triple: `validate`,
`bake` and `render` of the case's main file, which must agree (all accept, exit
0, or all refuse, exit 2 or 3) and never crash, hang or blow the memory
watchdog. A case may instead list its own runs with the exit codes each may
give (option parsing, output-folder cases).
"""
import base64, copy, json, os, struct

# exit codes of every command (cli/cli.h, burnish --help)
OK, USAGE, INPUT, INVALID, OUTPUT, INTERNAL = 0, 1, 2, 3, 4, 5
REFUSE = (INPUT, INVALID)


class Run:
    """One command on a case: argv after `burnish` ({main}, {dir}, {out} are
    replaced by the case's main file, its folder and a fresh output folder)."""

    def __init__(self, label, argv, expect=None, verdict=False):
        self.label = label
        self.argv = list(argv)
        self.expect = tuple(expect) if expect is not None else None
        self.verdict = verdict  # part of the agreement check


VERDICT_RUNS = (
    Run("validate", ["validate", "{main}"], verdict=True),
    Run("bake", ["bake", "{main}", "-o", "{out}/baked.gltf", "--probe-size", "16", "--vpl-paths", "2000", "-q"],
        verdict=True),
    Run("render", ["render", "{main}", "-o", "{out}/frame.png", "--size", "32x32", "-q"], verdict=True),
)


class Case:
    """files: {relative path: bytes | str | dict (JSON) | ('symlink', target) | ('fifo',)}.
    expect: None (only agreement), 'accept' or 'refuse' (the verdict the spec asks for).
    declared: for budget cases, the size the input declares (printed with the figures)."""

    def __init__(self, cls, name, files, main="asset.gltf", expect=None, runs=None, declared=None,
                 note="", timeout=None):
        self.cls, self.name, self.files, self.main = cls, name, files, main
        self.expect, self.runs, self.declared, self.note = expect, runs, declared, note
        self.timeout = timeout


def data_uri(b):
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


def level_bytes():
    """A floor quad (static) and a small box (dynamic when asked), lit by a
    point light: the smallest level every command handles quickly."""
    floor = [-2, 0, -2, 2, 0, -2, 2, 0, 2, -2, 0, 2]
    floor_idx = [0, 2, 1, 0, 3, 2]
    s = 0.25
    box = []
    for x in (-s, s):
        for y in (0.2, 0.2 + 2 * s):
            for z in (-s, s):
                box += [x, y, z]
    box_idx = [0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3]
    b = struct.pack("<12f", *floor) + struct.pack("<6H", *floor_idx)
    b += b"\0" * ((-len(b)) % 4)
    o_box = len(b)
    b += struct.pack("<24f", *box) + struct.pack("<36H", *box_idx)
    b += b"\0" * ((-len(b)) % 4)
    return b, o_box


def level(dynamic_box=False, uri=None):
    """The base level as a dict (a fresh copy each call)."""
    b, o_box = level_bytes()
    d = {
        "asset": {"version": "2.0", "generator": "tests/hostile"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"name": "floor", "mesh": 0},
            {"name": "box", "mesh": 1, "translation": [0, 0, 0]},
            {"name": "lamp", "translation": [0, 1.5, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 5}]}},
        "meshes": [
            {"name": "floor", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
            {"name": "box", "primitives": [{"attributes": {"POSITION": 2}, "indices": 3, "material": 1}]},
        ],
        "materials": [
            {"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0}},
            {"name": "steel", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1], "metallicFactor": 1,
                                                        "roughnessFactor": 0.2}},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2, 0, -2], "max": [2, 0, 2]},
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": 8, "type": "VEC3",
             "min": [-0.25, 0.2, -0.25], "max": [0.25, 0.7, 0.25]},
            {"bufferView": 3, "componentType": 5123, "count": 36, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
            {"buffer": 0, "byteOffset": 48, "byteLength": 12, "target": 34963},
            {"buffer": 0, "byteOffset": o_box, "byteLength": 96, "target": 34962},
            {"buffer": 0, "byteOffset": o_box + 96, "byteLength": 72, "target": 34963},
        ],
        "buffers": [{"byteLength": len(b), "uri": uri if uri else data_uri(b)}],
    }
    if dynamic_box:
        d["extensionsUsed"].append("BURNISH_metals")
        d["nodes"][1]["extensions"] = {"BURNISH_metals": {"dynamic": True}}
    return d


def level_files(**kw):
    """The base level with its buffer as a file beside it (level.bin)."""
    b, _ = level_bytes()
    return {"asset.gltf": level(uri="level.bin", **kw), "level.bin": b}


def glb(doc, bin_bytes=b""):
    """A GLB container of a JSON dict and a BIN chunk (both padded)."""
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += b" " * ((-len(j)) % 4)
    out = struct.pack("<4sII", b"JSON", 0, 0)[:0]
    chunks = struct.pack("<I4s", len(j), b"JSON") + j
    if bin_bytes is not None and len(bin_bytes):
        bb = bin_bytes + b"\0" * ((-len(bin_bytes)) % 4)
        chunks += struct.pack("<I4s", len(bb), b"BIN\0") + bb
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks + out


def deep(d):
    return copy.deepcopy(d)

#!/usr/bin/env python3
"""gltf_summary.py FILE.gltf|FILE.glb: one line the corpus test compares
between a model and its bake: the counts of nodes, meshes, materials,
animations, skins and textures, then the sorted extensionsUsed (minus
BURNISH_metals, which the bake adds). Reads the JSON only (GLB: chunk 0)."""
import json
import struct
import sys


def load(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        (length,) = struct.unpack_from("<I", data, 12)
        return json.loads(data[20:20 + length].decode("utf-8"))
    return json.loads(data.decode("utf-8"))


def main():
    if len(sys.argv) != 2:
        print("usage: gltf_summary.py FILE", file=sys.stderr)
        return 1
    g = load(sys.argv[1])
    counts = " ".join(f"{k}={len(g.get(k, []))}" for k in
                      ("nodes", "meshes", "materials", "animations", "skins", "textures"))
    used = sorted(e for e in g.get("extensionsUsed", []) if e != "BURNISH_metals")
    print(f"{counts} ext={','.join(used) or '-'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

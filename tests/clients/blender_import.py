# blender_import.py: import a glTF with Blender's own importer, headless, and
# print what it created as one JSON line prefixed "BURNISH_COUNTS ".
#   blender -b --factory-startup --python blender_import.py -- FILE.gltf
# Debian's numpy 1.24 removed np.bool, which Blender 3.4's importer still uses
# (gltf2_blender_mesh.py); the alias below is the workaround docs/ecosystem.md §4.3 records.
import json
import sys

import numpy

if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy

path = sys.argv[sys.argv.index("--") + 1]
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
result = bpy.ops.import_scene.gltf(filepath=path)
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
materials = {m.name for o in meshes for m in o.data.materials if m}
print("BURNISH_COUNTS " + json.dumps({
    "result": sorted(result),
    "objects": len(bpy.data.objects),
    "mesh_objects": len(meshes),
    "meshes": len(bpy.data.meshes),
    "materials": len(materials),
}))

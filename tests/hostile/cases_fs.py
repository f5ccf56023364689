"""cases_fs.py: §3 of the safety issue: the file system is not trusted
(tests/hostile/README.md; docs/conventions.md "Input files"). Every file an
asset names is read only if it is a regular file inside the asset's folder
after symlinks are resolved (the asset lives in a/ of each case; what lies
beside a/ is outside); no FIFO or device blocks or floods a command; no bake
output replaces a file its input names."""
import os
import struct
import zlib

import hostile as H

CLS = "fs"


def png_1x1():
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    raw = b"\x00\x80\x80\x80\xff"
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def level_with_buffer(uri):
    return H.level(uri=uri)


def level_with_image(uri):
    d = H.level()
    d["images"] = [{"uri": uri}]
    d["textures"] = [{"source": 0}]
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    # the floor needs texture coordinates for a texture: a TEXCOORD_0 in a data: buffer
    uv = struct.pack("<8f", 0, 0, 1, 0, 1, 1, 0, 1)
    d["buffers"].append({"byteLength": len(uv), "uri": H.data_uri(uv)})
    d["bufferViews"].append({"buffer": 1, "byteOffset": 0, "byteLength": len(uv)})
    d["accessors"].append({"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC2"})
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 4
    return d


def buffer_cases(ctx):
    b, _ = H.level_bytes()
    out = []

    def case(name, files, expect, note=""):
        out.append(H.Case(CLS, name, files, main="a/asset.gltf", expect=expect, note=note, timeout=30))

    g = level_with_buffer("level.bin")
    case("buffer_symlink_outside", {"a/asset.gltf": g, "outside.bin": b, "a/level.bin": ("symlink", "../outside.bin")},
         "refuse")
    case("buffer_symlink_inside", {"a/asset.gltf": g, "a/data/real.bin": b, "a/level.bin": ("symlink", "data/real.bin")},
         "accept")
    case("buffer_symlink_chain_outside", {"a/asset.gltf": g, "outside.bin": b, "a/hop.bin": ("symlink", "../outside.bin"),
                                          "a/level.bin": ("symlink", "hop.bin")}, "refuse")
    case("buffer_dir_symlink_outside", {"a/asset.gltf": level_with_buffer("d/level.bin"), "real/level.bin": b,
                                        "a/d": ("symlink", "../real")}, "refuse")
    case("buffer_fifo", {"a/asset.gltf": g, "a/level.bin": ("fifo",)}, "refuse")
    case("buffer_dev_zero", {"a/asset.gltf": g, "a/level.bin": ("symlink", "/dev/zero")}, "refuse")
    case("buffer_dev_null", {"a/asset.gltf": g, "a/level.bin": ("symlink", "/dev/null")}, "refuse")
    case("buffer_directory", {"a/asset.gltf": g, "a/level.bin/x": b""}, "refuse")
    case("buffer_empty_file", {"a/asset.gltf": g, "a/level.bin": b""}, "refuse")
    case("buffer_missing", {"a/asset.gltf": g}, "refuse")
    case("uri_dotdot", {"a/asset.gltf": level_with_buffer("../outside.bin"), "outside.bin": b}, "refuse")
    case("uri_dotdot_inside", {"a/asset.gltf": level_with_buffer("sub/../level.bin"), "a/level.bin": b}, "accept")
    case("uri_pct_dotdot", {"a/asset.gltf": level_with_buffer("%2e%2e/outside.bin"), "outside.bin": b}, "refuse")
    case("uri_pct_slash", {"a/asset.gltf": level_with_buffer("..%2Foutside.bin"), "outside.bin": b}, "refuse")
    case("uri_backslash_dotdot", {"a/asset.gltf": level_with_buffer("..\\outside.bin"), "outside.bin": b}, "refuse")
    case("uri_backslash_inside", {"a/asset.gltf": level_with_buffer("sub\\level.bin"), "a/sub/level.bin": b}, None,
         note="a backslash is a separator for every command")
    case("uri_file_scheme", {"a/asset.gltf": level_with_buffer("file:///etc/passwd")}, "refuse")
    case("uri_file_scheme_relative", {"a/asset.gltf": level_with_buffer("file:level.bin"), "a/level.bin": b}, "refuse")
    case("uri_drive_letter", {"a/asset.gltf": level_with_buffer("C:\\level.bin"), "a/level.bin": b}, "refuse")
    absolute = os.path.join(os.path.dirname(os.path.abspath(ctx.scratch)), CLS, "uri_absolute", "outside.bin")
    case("uri_absolute", {"a/asset.gltf": level_with_buffer(absolute), "outside.bin": b}, "refuse")
    case("uri_long_name", {"a/asset.gltf": level_with_buffer("n" * 300 + ".bin")}, "refuse")
    case("uri_long_path", {"a/asset.gltf": level_with_buffer("d/" * 2100 + "level.bin")}, "refuse")
    case("uri_nul_escape", {"a/asset.gltf": level_with_buffer("level.bin%00.png"), "a/level.bin": b}, "refuse")
    # --allow-outside-uris: an outside file is read; a FIFO or a device still is not
    allow = [H.Run("validate-allow", ["validate", "--allow-outside-uris", "{main}"], expect=(0,)),
             H.Run("bake-allow", ["bake", "{main}", "-o", "{out}/baked.gltf", "--probe-size", "16", "--vpl-paths",
                                  "2000", "-q", "--allow-outside-uris"], expect=(0,)),
             H.Run("render-allow", ["render", "{main}", "-o", "{out}/frame.png", "--size", "32x32", "-q",
                                    "--allow-outside-uris"], expect=(0,))]
    out.append(H.Case(CLS, "allow_outside_symlink", {"a/asset.gltf": g, "outside.bin": b,
                                                     "a/level.bin": ("symlink", "../outside.bin")},
                      main="a/asset.gltf", runs=list(H.VERDICT_RUNS) + allow, timeout=60,
                      note="refused by default, read with --allow-outside-uris"))
    refuse_allow = [H.Run(r.label, r.argv, expect=H.REFUSE) for r in allow]
    out.append(H.Case(CLS, "allow_outside_fifo", {"a/asset.gltf": g, "a/level.bin": ("fifo",)}, main="a/asset.gltf",
                      runs=refuse_allow, timeout=30, note="still only regular files"))
    out.append(H.Case(CLS, "allow_outside_dev_zero", {"a/asset.gltf": g, "a/level.bin": ("symlink", "/dev/zero")},
                      main="a/asset.gltf", runs=refuse_allow, timeout=30, note="still only regular files"))
    return out


def image_cases():
    png = png_1x1()
    g = level_with_image("tex.png")
    out = []

    def case(name, files, expect):
        out.append(H.Case(CLS, name, files, main="a/asset.gltf", expect=expect, timeout=30))

    case("image_plain", {"a/asset.gltf": g, "a/tex.png": png}, "accept")
    case("image_symlink_outside", {"a/asset.gltf": g, "outside.png": png, "a/tex.png": ("symlink", "../outside.png")},
         "refuse")
    case("image_symlink_inside", {"a/asset.gltf": g, "a/img/real.png": png, "a/tex.png": ("symlink", "img/real.png")},
         "accept")
    case("image_fifo", {"a/asset.gltf": g, "a/tex.png": ("fifo",)}, "refuse")
    case("image_dev_zero", {"a/asset.gltf": g, "a/tex.png": ("symlink", "/dev/zero")}, "refuse")
    case("image_directory", {"a/asset.gltf": g, "a/tex.png/x": b""}, "refuse")
    case("image_dotdot", {"a/asset.gltf": level_with_image("../outside.png"), "outside.png": png}, "refuse")
    return out


def probe_cases(ctx):
    """A baked level whose probe EXR is replaced by a hostile file."""
    baked = ctx.bake("fs-dynamic", H.level_files(dynamic_box=True), ["--probe-size", "8", "--vpl-paths", "500"])
    exr = sorted(n for n in baked if n.endswith(".radiance.exr"))[0]
    out = []

    def with_probe(content, extra=None):
        files = {"a/" + n: v for n, v in baked.items()}
        files["a/" + exr] = content
        files.update(extra or {})
        return files

    # validate refuses a hostile probe file; render draws without the probe
    # (the runtime's fallback for a probe it cannot use) and bake bakes the
    # level again without reading its probes: both must end without a hang
    # or a read of the device, not refuse (the verdict is the lead's, §1)
    probe_runs = [H.Run("validate", ["validate", "{main}"], expect=(0,) + H.REFUSE),
                  H.Run("bake", ["bake", "{main}", "-o", "{out}/baked.gltf", "--probe-size", "8", "--vpl-paths", "500",
                                 "-q"], expect=(0,) + H.REFUSE),
                  H.Run("render", ["render", "{main}", "-o", "{out}/frame.png", "--size", "32x32", "-q"],
                        expect=(0,) + H.REFUSE)]

    def case(name, files, expect):
        runs = None
        if expect == "refuse":
            runs = [H.Run("validate", ["validate", "{main}"], expect=H.REFUSE)] + probe_runs[1:]
        out.append(H.Case(CLS, name, files, main="a/baked.gltf", expect=expect, timeout=60, runs=runs))

    case("probe_plain", with_probe(baked[exr]), "accept")
    case("probe_symlink_outside", with_probe(("symlink", "../outside.exr"), {"outside.exr": baked[exr]}), "refuse")
    case("probe_symlink_inside", with_probe(("symlink", "probes/real.exr"), {"a/probes/real.exr": baked[exr]}), "accept")
    case("probe_fifo", with_probe(("fifo",)), "refuse")
    case("probe_dev_zero", with_probe(("symlink", "/dev/zero")), "refuse")
    case("probe_directory", {**{"a/" + n: v for n, v in baked.items() if n != exr}, "a/" + exr + "/x": b""}, "refuse")
    case("probe_empty_file", with_probe(b""), "refuse")

    # the output must not replace a file its input names
    files = {"a/" + n: v for n, v in baked.items()}
    out.append(H.Case(CLS, "clash_glb_beside_gltf", files, main="a/baked.gltf", timeout=120, runs=[
        H.Run("bake-glb-same-stem", ["bake", "{main}", "-o", "{dir}/a/baked.glb", "--probe-size", "8", "--vpl-paths",
                                     "500", "-q"], expect=(0,)),
        H.Run("validate-input-after", ["validate", "{main}"], expect=(0,)),
        H.Run("bake-gltf-onto-input", ["bake", "{main}", "-o", "{main}", "-q"], expect=(1, 4)),
        H.Run("bake-gltf-onto-input-dotted", ["bake", "{main}", "-o", "{dir}/a/./baked.gltf", "-q"], expect=(1, 4)),
        H.Run("validate-input-end", ["validate", "{main}"], expect=(0,)),
    ], note="the input's probe EXRs and .bin are kept; -o the input is refused before any work"))
    # an input naming (as an image) the very file the output would be
    g = level_with_image("out.glb")
    out.append(H.Case(CLS, "clash_output_is_input_image", {"a/asset.gltf": g, "a/out.glb": png_1x1()},
                      main="a/asset.gltf", timeout=60, runs=[
                          H.Run("bake-onto-image", ["bake", "{main}", "-o", "{dir}/a/out.glb", "-q"], expect=(1, 4)),
                          H.Run("validate-input-after", ["validate", "{main}"]),
                      ], note="refused before any work, the image is unchanged"))
    # the input's .bin named like a buffer the output would write: the output never replaces it
    lv = H.level_files()
    out.append(H.Case(CLS, "clash_output_is_input_bin", {"a/asset.gltf": lv["asset.gltf"], "a/level.bin": lv["level.bin"]},
                      main="a/asset.gltf", timeout=120, runs=[
                          H.Run("bake-stem-of-bin", ["bake", "{main}", "-o", "{dir}/a/level.gltf", "-q",
                                                     "--probe-size", "8", "--vpl-paths", "500"], expect=(0,)),
                          H.Run("validate-input-after", ["validate", "{main}"], expect=(0,)),
                          H.Run("validate-output", ["validate", "{dir}/a/level.gltf"], expect=(0,)),
                      ]))
    return out


def cases(ctx):
    return buffer_cases(ctx) + image_cases() + probe_cases(ctx)

#!/usr/bin/env python3
"""Writes tests/malformed-gltf/: broken glTF/GLB inputs, each of which the
dmc command must refuse with one clear line "dmc: error: ...", exit status 1
and no output file (tests/robustness/malformed_gltf_test.cpp). manifest.json
gives the command and a phrase the message must contain.

    make_cases.py OUTDIR [DMC]

With DMC (a built dmc command), the compressed inputs (broken dmc streams)
are made from a fresh encode; without it those cases are kept as they are.
"""
import base64
import json
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "fuzz"))
import make_gltf_seeds as seeds  # noqa: E402

CASES = []


def case(name, data, expect, command="encode", note="", args=""):
    c = {"file": name, "command": command, "message": expect, "about": note}
    if args:
        c["args"] = args
    CASES.append(c)
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)


def tiny(**kw):
    return seeds.build("tiny")


def edit(mutate, kind="tiny"):
    """The tiny GLB with its JSON changed by |mutate|."""
    b = seeds.build(kind)
    j = json.loads(json.dumps(b.j))
    b.j = j
    mutate(j, b)
    return b.glb()


def glb_with_json(text, binc=b""):
    while len(text) % 4:
        text += b" "
    total = 12 + 8 + len(text) + (8 + len(binc) if binc else 0)
    out = b"glTF" + struct.pack("<II", 2, total) + struct.pack("<I", len(text)) + b"JSON" + text
    if binc:
        out += struct.pack("<I", len(binc)) + b"BIN\0" + binc
    return out


def prim(j):
    return j["meshes"][0]["primitives"][0]


def main():
    global OUT
    OUT = sys.argv[1]
    dmc = sys.argv[2] if len(sys.argv) > 2 else None
    os.makedirs(OUT, exist_ok=True)
    good = tiny().glb()

    # Containers and JSON.
    case("empty.glb", b"", "invalid JSON", note="an empty file")
    case("not-json.gltf", b"this is not JSON {", "invalid JSON", note="a .gltf that is not JSON")
    case("json-syntax.gltf", tiny().gltf()[:-40], "invalid JSON", note="a .gltf cut in the middle of its JSON")
    case("json-array.gltf", b"[1, 2, 3]", "invalid JSON", note="JSON that is not an object")
    case("glb-json-syntax.glb", glb_with_json(b'{"asset": {"version": "2.0"}, "meshes": [}'), "invalid JSON",
         note="a GLB whose JSON chunk is not JSON")
    case("glb-truncated.glb", good[:len(good) // 2], "truncated GLB", note="a GLB cut in half")
    case("glb-truncated-header.glb", good[:14], "truncated GLB", note="a GLB cut inside its header")
    bad = bytearray(good)
    struct.pack_into("<I", bad, 4, 1)
    case("glb-version-1.glb", bytes(bad), "GLB version", note="GLB container version 1")
    bad = bytearray(good)
    struct.pack_into("<I", bad, 12, 0x7FFFFFF0)
    case("glb-json-chunk-too-long.glb", bytes(bad), "truncated GLB JSON chunk",
         note="a JSON chunk longer than the file")
    bad = bytearray(good)
    bad[16:20] = b"BIN\0"
    case("glb-first-chunk-bin.glb", bytes(bad), "first chunk is not JSON", note="the first chunk is not JSON")
    case("deep-nesting.gltf", b'{"asset":{"version":"2.0"},"extras":' + b"[" * 100000 + b"]" * 100000 + b"}",
         "nested more than", note="JSON nested 100000 deep (must not exhaust the stack)")

    # Buffers.
    def missing_bin(j, b):
        j["buffers"] = [{"byteLength": len(b.bin), "uri": "missing.bin"}]
    b = tiny()
    missing_bin(b.j, b)
    case("external-bin-missing.gltf", json.dumps(b.j).encode(), "missing.bin",
         note="a .gltf whose external buffer file does not exist")

    def no_buffers(j, b):
        j["buffers"] = []
    b = tiny()
    no_buffers(b.j, b)
    case("no-buffers.gltf", json.dumps(b.j).encode(), "buffer", note="bufferViews name a buffer that does not exist")

    def view_past_buffer(j, b):
        j["bufferViews"][0]["byteLength"] = 1 << 20
    case("view-past-buffer.glb", edit(view_past_buffer), "buffer", note="a bufferView longer than its buffer")

    def short_data_uri(j, b):
        j["buffers"] = [{"byteLength": len(b.bin) * 2,
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(b.bin)).decode()}]
    b = tiny()
    short_data_uri(b.j, b)
    case("data-uri-short.gltf", json.dumps(b.j).encode(), "base64,... in Buffer", note="a data: URI holding fewer bytes than said")

    # Accessors.
    def count_too_big(j, b):
        j["accessors"][prim(j)["attributes"]["POSITION"]]["count"] = 1000
    case("position-count-past-data.glb", edit(count_too_big), "accessor",
         note="POSITION count larger than its bufferView holds")

    def huge_count_no_data(j, b):
        a = j["accessors"][prim(j)["targets"][0]["POSITION"]]
        del a["bufferView"]
        a["count"] = 2000000000
    case("target-huge-count-no-data.glb", edit(huge_count_no_data), "values",
         note="a data-less target accessor claiming 2e9 values (must not allocate them)")

    def target_count_differs(j, b):
        j["accessors"][prim(j)["targets"][1]["POSITION"]]["count"] = 4
    case("target-count-differs.glb", edit(target_count_differs), "values",
         note="targets with different counts (target 1 has 4 values for 9 vertices)")

    def position_vec2(j, b):
        j["accessors"][prim(j)["attributes"]["POSITION"]]["type"] = "VEC2"
    case("position-vec2.glb", edit(position_vec2), "not 3 (VEC3)", note="POSITION of type VEC2")

    def bad_component_type(j, b):
        j["accessors"][prim(j)["targets"][0]["POSITION"]]["componentType"] = 5130
    case("target-component-type.glb", edit(bad_component_type), "componentType", note="componentType 5130")

    def negative_offset(j, b):
        j["accessors"][prim(j)["attributes"]["POSITION"]]["byteOffset"] = -12
    case("negative-byte-offset.glb", edit(negative_offset), "byteOffset", note="a negative accessor byteOffset")

    def small_stride(j, b):
        v = j["accessors"][prim(j)["attributes"]["POSITION"]]["bufferView"]
        j["bufferViews"][v]["byteStride"] = 4
    case("byte-stride-too-small.glb", edit(small_stride), "byteStride", note="byteStride smaller than an element")

    def accessor_missing(j, b):
        prim(j)["targets"][0]["POSITION"] = 99
    case("target-accessor-missing.glb", edit(accessor_missing), "accessor", note="a target names accessor 99")

    def sparse_out_of_range(j, b):
        pass
    sp = seeds.build("sparse")
    jj = sp.j
    acc = jj["accessors"][prim(jj)["targets"][1]["POSITION"]]
    v = jj["bufferViews"][acc["sparse"]["indices"]["bufferView"]]
    struct.pack_into("<H", sp.bin, v["byteOffset"] + 2, 999)
    case("sparse-index-out-of-range.glb", sp.glb(), "sparse index", note="a sparse index beyond the accessor's count")

    # Indices and modes.
    def index_out_of_range(j, b):
        a = j["accessors"][prim(j)["indices"]]
        v = j["bufferViews"][a["bufferView"]]
        struct.pack_into("<H", b.bin, v["byteOffset"] + 4, 40)
    case("index-out-of-range.glb", edit(index_out_of_range), "out of range", note="index 40 for 9 vertices")

    def index_count_not_3(j, b):
        j["accessors"][prim(j)["indices"]]["count"] = 23
    case("index-count-not-multiple-of-3.glb", edit(index_count_not_3), "multiple of 3",
         note="TRIANGLES with 23 indices")

    def float_indices(j, b):
        j["accessors"][prim(j)["indices"]]["componentType"] = 5126
    case("index-float.glb", edit(float_indices), "indices", note="float indices")

    def mode_9(j, b):
        prim(j)["mode"] = 9
    case("mode-9.glb", edit(mode_9), "mode 9", note="primitive mode 9 (glTF defines 0 to 6)")

    def mode_negative(j, b):
        prim(j)["mode"] = -1
    case("mode-negative.glb", edit(mode_negative), "mode -1", note="primitive mode -1")

    # Values.
    def nan_position(j, b):
        a = j["accessors"][prim(j)["attributes"]["POSITION"]]
        v = j["bufferViews"][a["bufferView"]]
        struct.pack_into("<f", b.bin, v["byteOffset"] + 16, float("nan"))
    case("position-nan.glb", edit(nan_position), "NaN", note="a NaN base position")

    def inf_position(j, b):
        a = j["accessors"][prim(j)["attributes"]["POSITION"]]
        v = j["bufferViews"][a["bufferView"]]
        struct.pack_into("<f", b.bin, v["byteOffset"] + 8, float("inf"))
    case("position-infinite.glb", edit(inf_position), "infinity", note="an infinite base position")

    case("position-nan-draco-bits.glb", edit(nan_position), "NaN or infinity", args="--draco-position-bits 12",
         note="a NaN base position with the Draco bits given (Draco is reached before the encoder's checks)")

    def nan_normal_static(j, b):
        p = prim(j)
        del p["targets"]
        a = j["accessors"][p["attributes"]["NORMAL"]]
        v = j["bufferViews"][a["bufferView"]]
        struct.pack_into("<f", b.bin, v["byteOffset"] + 20, float("nan"))
    case("draco-all-nan-normal.glb", edit(nan_normal_static, "normals"), "NORMAL contains NaN", args="--draco-all",
         note="a static mesh with a NaN normal, Draco-compressed with --draco-all (crashed Draco)")

    def nan_target(j, b):
        a = j["accessors"][prim(j)["targets"][2]["POSITION"]]
        v = j["bufferViews"][a["bufferView"]]
        struct.pack_into("<f", b.bin, v["byteOffset"] + 4, float("nan"))
    case("target-nan.glb", edit(nan_target), "NaN", note="a NaN target displacement")

    def huge_position(j, b):
        a = j["accessors"][prim(j)["attributes"]["POSITION"]]
        v = j["bufferViews"][a["bufferView"]]
        struct.pack_into("<f", b.bin, v["byteOffset"], 3e38)
        struct.pack_into("<f", b.bin, v["byteOffset"] + 12, -3e38)
    case("position-huge.glb", edit(huge_position), "more than Draco can quantise|outside what a stream can carry", note="positions of +-3e38 (finite, overflowing arithmetic)")

    def no_position(j, b):
        del prim(j)["attributes"]["POSITION"]
    case("no-position.glb", edit(no_position), "POSITION", note="a morph primitive without POSITION")

    def wrong_types(j, b):
        prim(j)["indices"] = "zero"
    case("indices-string.glb", edit(wrong_types), "malformed input", note="indices given as a string")


    def negative_accessor(j, b):
        prim(j)["targets"][0]["POSITION"] = -5
    case("target-accessor-negative.glb", edit(negative_accessor), "accessor", note="a target names accessor -5")

    # Broken dmc streams and extension data (decode and info).
    if dmc:
        tmp = tempfile.mkdtemp()
        src = os.path.join(tmp, "tiny.glb")
        with open(src, "wb") as f:
            f.write(good)
        for base in ("raw", "draco"):
            enc = os.path.join(tmp, "enc-%s.glb" % base)
            subprocess.check_call([dmc, "encode", src, "-o", enc, "--bits", "5", "--basis", "2", "--base", base, "-q"])
            data = bytearray(open(enc, "rb").read())
            jlen = struct.unpack_from("<I", data, 12)[0]
            j = json.loads(data[20:20 + jlen])
            view = j["bufferViews"][prim(j)["extensions"]["DMC_mesh_morph_compression"]["bufferView"]]
            at = 20 + jlen + 8 + view.get("byteOffset", 0)
            if base == "raw":
                flipped = bytearray(data)
                flipped[at + view["byteLength"] - 3] ^= 0x40
                case("dmc-stream-crc.glb", bytes(flipped), "checksum", command="decode",
                     note="a dmc stream with one byte changed")
                magic = bytearray(data)
                magic[at] = ord("X")
                case("dmc-stream-magic.glb", bytes(magic), "not a dmc stream", command="info",
                     note="a dmc stream without its magic")
                count = json.loads(json.dumps(j))
                prim(count)["targets"].pop()
                case("dmc-stream-target-count.glb", glb_with_json(json.dumps(count).encode(),
                                                                  bytes(data[20 + jlen + 8:])),
                     "targets", command="decode", note="a stream for 3 targets on a primitive with 2")
                noview = json.loads(json.dumps(j))
                prim(noview)["extensions"]["DMC_mesh_morph_compression"]["bufferView"] = 77
                case("dmc-stream-view-missing.glb", glb_with_json(json.dumps(noview).encode(),
                                                                  bytes(data[20 + jlen + 8:])),
                     "bufferView", command="decode", note="the extension names bufferView 77")
            else:
                draco = json.loads(json.dumps(j))
                dv = draco["bufferViews"][prim(draco)["extensions"]["KHR_draco_mesh_compression"]["bufferView"]]
                dat = bytearray(data)
                dat[20 + jlen + 8 + dv.get("byteOffset", 0) + 8:20 + jlen + 8 + dv.get("byteOffset", 0) + 24] = \
                    b"\xff" * 16
                case("draco-garbage.glb", bytes(dat), "Draco", command="decode",
                     note="a Draco buffer with garbage in it")
                far = json.loads(json.dumps(j))
                prim(far)["attributes"]["POSITION"] = 200000000
                case("draco-attribute-accessor-missing.glb",
                     glb_with_json(json.dumps(far).encode(), bytes(data[20 + jlen + 8:])), "names no accessor",
                     command="decode", note="a Draco primitive's POSITION names accessor 2e8 (grew the accessor "
                                            "array, then read past a table)")
                far = json.loads(json.dumps(j))
                prim(far)["indices"] = 300000000
                case("draco-indices-accessor-missing.glb",
                     glb_with_json(json.dumps(far).encode(), bytes(data[20 + jlen + 8:])), "accessor out of bounds|name no accessor",
                     command="decode", note="a Draco primitive's indices name accessor 3e8 (grew the accessor array)")

    with open(os.path.join(OUT, "manifest.json"), "w") as f:
        json.dump({"about": "Broken inputs for the dmc command: each must fail with exit status 1, one line "
                            "'dmc: error: ...' on stderr containing 'message' (or one of its '|'-separated alternatives), and no output file; 'args' are added to the command. Written by "
                            "make_cases.py.", "cases": CASES}, f, indent=1)
        f.write("\n")
    print(len(CASES), "cases")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Checks the expected codes of this directory's manifest.json (the 2.0
corpus) against the independent reference decoder
(tools/reference_decoder.py, written from the spec alone), so that the
expectations follow spec/bitstream.md rather than one implementation. Needs
numpy (Debian's /usr/bin/python3 has it):

    /usr/bin/python3 tests/malformed/v2.0/check_reference.py

Cases the reference decoder cannot express (a short output buffer,
dmc_read_info only) are skipped.
"""
import json
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tools"))
import reference_decoder as ref  # noqa: E402

LIMIT_KEYS = {"max_vertices": "V", "max_triangles": "M", "max_targets": "T", "max_basis_size": "N",
              "max_output_bytes": "output_bytes", "max_work_per_byte": "work_per_byte"}


def main():
    manifest = json.load(open(os.path.join(HERE, "manifest.json")))
    ctx = open(os.path.join(HERE, manifest["context"]), "rb").read()
    assert ctx[:4] == b"DMCX"
    V, n = struct.unpack_from("<II", ctx, 4)
    indices = list(struct.unpack_from("<%dI" % n, ctx, 12))
    floats = struct.unpack_from("<%df" % (3 * V), ctx, 12 + 4 * n)
    base = [tuple(floats[3 * v:3 * v + 3]) for v in range(V)]
    default_caps = dict(ref.CAPS)
    bad = checked = 0
    for c in manifest["cases"]:
        if c.get("targets") == "short" or c.get("info_only"):
            continue
        stream = open(os.path.join(HERE, c["file"]), "rb").read()
        mesh = c.get("mesh", True)
        idx = indices if mesh and c.get("indices", True) else []
        b = base if mesh and c.get("base", True) else None
        ref.CAPS.clear()
        ref.CAPS.update(default_caps)
        for k, v in c.get("limits", {}).items():
            ref.CAPS[LIMIT_KEYS[k]] = v
        if not stream:
            got = "DMC_ERR_INVALID_ARGUMENT"  # no stream: the C API's NULL check
        else:
            try:
                ref.decode_stream(stream, idx, b)
                got = "DMC_OK"
            except ref.DmcError as e:
                got = e.code
        checked += 1
        if got != c["expect"]:
            bad += 1
            print("%s: manifest says %s, reference decoder gives %s (%s)" % (c["file"], c["expect"], got, c["rule"]))
    print("%d cases checked against the reference decoder, %d disagree" % (checked, bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Slow, readable reference decoder for the dmc bitstream (spec/bitstream.md).

Written from the text of spec/bitstream.md and
spec/DMC_mesh_morph_compression/README.md only; section numbers in the
comments refer to spec/bitstream.md.

Decodes bitstream 1.x (binary range coder) and 2.x (rANS over adaptive
16-symbol models, per-vertex component groups) streams.

Usage:
  reference_decoder.py IN.glb [-o OUT.bin] [--compare DECODED.glb]
                              [--mesh-from PLAIN.glb] [--json OUT.json] [--stats]

  IN.glb        a GLB whose primitives carry DMC_mesh_morph_compression
  -o OUT.bin    write the decoded targets of every stream, one attribute
                after another in file order (mesh, then primitive, then
                POSITION, then the extension's `attributes` by name: NORMAL,
                TANGENT), each as T x V x 3 little-endian float32,
                target-major (section 11), its chunks concatenated
  --compare D   D is a plain GLB (e.g. from `dmc decode IN.glb -o D`); the
                decoded floats are compared bit for bit with the data of the
                same primitive's target accessors of each attribute in D
  --mesh-from P this decoder has no Draco decoder: for a primitive whose
                base is KHR_draco_mesh_compression, take the base positions
                and the triangle list from the same primitive of the plain
                GLB P (e.g. the output of `dmc decode`) instead; without it
                such a primitive is reported as not decodable
  --json J      write, per stream (chunk), its counts, version and the
                SHA-256 of its decoded T x V x 3 float32 output
  --stats       print, per stream, how often each path of the spec was
                taken (seeds, references, gates, flags, dropped triangles,
                edges of 3+ triangles, component groups, escapes, ...)

Exit status: 0 when everything decoded (and, with --compare, matched),
1 otherwise.  Needs numpy (Debian's /usr/bin/python3 has it).
"""

import argparse
import hashlib
import json
import math
import struct
import sys
import zlib

import numpy as np

EXTENSION = "DMC_mesh_morph_compression"

# How often each path of the spec was taken in the last stream decoded
# (--stats): shows which rules a test file exercises.  Not part of decoding.
STATS = {}


# For experiments (bench/predictor_potential.py), not for decoding: called
# with (apex, (v1, v2, v3), known) before each 2.x gate prediction, and with
# the feature vectors once a stream's features are decoded.
PREDICT_HOOK = None
FEATURES_HOOK = None


def stat(name, k=1):
    STATS[name] = STATS.get(name, 0) + k


class DmcError(Exception):
    """A stream rejected by a rule of the spec; `code` is the error name of
    section 12."""

    def __init__(self, code, message):
        super().__init__(f"{code}: {message}")
        self.code = code


# ---------------------------------------------------------------------------
# Small helpers (section 1)
# ---------------------------------------------------------------------------

def floor_div(x, y):
    """The largest integer not above x / y (y > 0).  Python's // is exactly
    this."""
    assert y > 0
    return x // y


def trunc_div(x, y):
    """`x / y` on integers: both operands are non-negative, rounds toward
    zero."""
    assert x >= 0 and y > 0
    return x // y


def f32(x):
    """Round a Python float (binary64) to the nearest binary32 value."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def read_f32(data, pos):
    return struct.unpack_from("<f", data, pos)[0]


def crc32(data):
    """CRC-32 of zlib and PNG (section 3)."""
    return zlib.crc32(data) & 0xFFFFFFFF


def fnv1a_indices(indices):
    """Connectivity hash (section 7.1): FNV-1a over each index as 4
    little-endian bytes."""
    h = 2166136261
    for index in indices:
        for byte in struct.pack("<I", index):
            h = ((h ^ byte) * 16777619) & 0xFFFFFFFF
    return h


# ---------------------------------------------------------------------------
# Entropy decoding (section 4)
# ---------------------------------------------------------------------------

class BitModel:
    """Section 4.2: two estimates of P(bit = 0) in units of 2^-15."""

    def __init__(self):
        self.fast = 16384
        self.slow = 16384

    def p0(self):
        return (self.fast + self.slow) >> 1

    def update(self, bit):
        if bit == 0:
            self.fast = self.fast + ((32768 - self.fast) >> 4)
            self.slow = self.slow + ((32768 - self.slow) >> 7)
        else:
            self.fast = self.fast - (self.fast >> 4)
            self.slow = self.slow - (self.slow >> 7)


class IntegerModel:
    """Section 4.3: nonzero, sign, prefix[0..25], top[0..26]."""

    def __init__(self):
        self.nonzero = BitModel()
        self.sign = BitModel()
        self.prefix = [BitModel() for _ in range(26)]
        self.top = [BitModel() for _ in range(27)]


class RangeDecoder:
    """Section 4.1."""

    def __init__(self, body, name):
        self.body = body
        self.name = name
        self.pos = 0
        self.overrun = False
        self.first = self.next_byte()          # always 0 in a valid stream
        self.code = 0
        for _ in range(4):
            self.code = ((self.code << 8) | self.next_byte()) & 0xFFFFFFFF
        self.range = 0xFFFFFFFF

    def next_byte(self):
        if self.pos < len(self.body):
            byte = self.body[self.pos]
        else:
            byte = 0
            self.overrun = True
        self.pos += 1
        return byte

    def normalise(self):
        while self.range < (1 << 24):
            self.range = (self.range << 8) & 0xFFFFFFFF
            self.code = ((self.code << 8) | self.next_byte()) & 0xFFFFFFFF

    def decode_bit(self, model):
        bound = (self.range >> 15) * model.p0()
        if self.code < bound:
            bit = 0
            self.range = bound
        else:
            bit = 1
            self.code = self.code - bound
            self.range = self.range - bound
        model.update(bit)
        self.normalise()
        return bit

    def decode_direct(self, n):
        value = 0
        for _ in range(n):
            self.range = self.range >> 1
            bit = 1 if self.code >= self.range else 0
            if bit:
                self.code = self.code - self.range
            value = (value << 1) | bit
            self.normalise()
        return value

    def decode_signed(self, m, s):
        """Section 4.3."""
        if self.decode_bit(m.nonzero) == 0:
            return 0
        negative = self.decode_bit(s)
        e = 0
        while e < 26 and self.decode_bit(m.prefix[e]) == 1:
            e = e + 1
        magnitude = 1 << e
        if e > 0:
            rest = self.decode_bit(m.top[e]) << (e - 1)
            if e > 1:
                rest = rest | self.decode_direct(e - 1)
            magnitude = magnitude + rest
        return -magnitude if negative else magnitude

    def finish(self):
        """Every byte of the body consumed, not one more; first byte 0."""
        if self.first != 0:
            raise DmcError("DMC_ERR_CORRUPT", f"{self.name}: first byte not 0")
        if self.overrun or self.pos != len(self.body):
            raise DmcError("DMC_ERR_CORRUPT",
                           f"{self.name}: consumed {self.pos} of "
                           f"{len(self.body)} bytes")


def bl(x):
    """Section 1: bit length of x >= 0."""
    assert x >= 0
    return x.bit_length()


class SymbolModel:
    """Section 4.6 (2.x): an adaptive distribution over 16 symbols, with 16
    fresh bit models top[0..15] for the first mantissa bit (section 4.7).
    centre=None starts it uniform, else centred at `centre`."""

    TOTAL = 32752

    def __init__(self, centre=None):
        if centre is None:
            self.cum = [trunc_div(i * self.TOTAL, 16) for i in range(17)]
        else:
            assert 0 <= centre <= 15
            w = [1 << (16 - abs(t - centre)) for t in range(16)]
            W = sum(w)
            self.cum = []
            partial = 0
            for i in range(16):
                self.cum.append(trunc_div(self.TOTAL * partial, W))
                partial += w[i]
            self.cum.append(self.TOTAL)
        assert self.cum[0] == 0 and self.cum[16] == self.TOTAL
        self.seen = 0
        self.nonzero = BitModel()
        self.top = [BitModel() for _ in range(16)]

    def start(self, s):
        return self.cum[s] + s

    def freq(self, s):
        return self.cum[s + 1] - self.cum[s] + 1

    def update(self, s):
        seen = self.seen
        r = 3 + (seen >= 8) + (seen >= 24) + (seen >= 64) + (seen >= 160)
        cum = self.cum
        for i in range(1, 16):
            if i > s:
                cum[i] = cum[i] + ((self.TOTAL - cum[i]) >> r)
            else:
                cum[i] = cum[i] - (cum[i] >> r)
        self.seen = min(seen + 1, 255)


class IntContext:
    """Section 4.7 (2.x): an integer context, a symbol model and a sign bit
    model."""

    def __init__(self, centre=None):
        self.model = SymbolModel(centre)
        self.sign = BitModel()


def centre(b):
    """Section 4.6: the centre of magnitude bucket b."""
    return 0 if b < 6 else trunc_div(b, 2) - 3


def count_class(x):
    """Section 4.7."""
    assert x >= 0
    if x < 4:
        return x
    if x >= 192:
        return 15
    e = bl(x) - 1
    return 2 * e + ((x >> (e - 1)) & 1)


class RansDecoder:
    """Section 4.5 (2.x): one rANS stream over a section body, 32-bit state,
    16-bit little-endian words."""

    def __init__(self, body, name):
        self.body = body
        self.name = name
        self.overrun = False
        if len(body) < 4:                 # section 3 makes this impossible
            raise DmcError("DMC_ERR_CORRUPT", f"{name}: body below 4 bytes")
        self.x = struct.unpack_from("<I", body, 0)[0]
        if self.x < (1 << 16):
            raise DmcError("DMC_ERR_CORRUPT", f"{name}: initial state below 2^16")
        self.pos = 4

    def next_word(self):
        if self.pos + 2 <= len(self.body):
            word = self.body[self.pos] | (self.body[self.pos + 1] << 8)
        else:
            word = 0
            self.overrun = True
        self.pos += 2
        return word

    def renormalise(self):
        if self.x < (1 << 16):
            self.x = ((self.x << 16) | self.next_word()) & 0xFFFFFFFF

    def decode_symbol(self, m):
        slot = self.x & 0x7FFF
        s = 0
        for i in range(1, 16):
            if m.start(i) <= slot:
                s += 1
        self.x = m.freq(s) * (self.x >> 15) + slot - m.start(s)
        self.renormalise()
        m.update(s)
        return s

    def decode_bit(self, b):
        slot = self.x & 0x7FFF
        p0 = b.p0()
        if slot < p0:
            bit = 0
            self.x = p0 * (self.x >> 15) + slot
        else:
            bit = 1
            self.x = ((1 << 15) - p0) * (self.x >> 15) + slot - p0
        self.renormalise()
        b.update(bit)
        return bit

    def decode_raw(self, n):
        assert 0 <= n <= 16
        v = self.x & ((1 << n) - 1)
        self.x = self.x >> n
        self.renormalise()
        return v

    def decode_wide(self, n):
        assert 0 <= n <= 26
        if n > 16:
            stat("4.5 decode_wide above 16 bits")
            hi = self.decode_raw(n - 16)
            return (hi << 16) | self.decode_raw(16)
        return self.decode_raw(n)

    def decode_int(self, m, s):
        """Section 4.7: m a symbol model, s a sign bit model."""
        if self.decode_bit(m.nonzero) == 0:
            return 0
        t = self.decode_symbol(m)
        e = t
        if t == 15:
            stat("4.7 escaped exponent")
            e = 15 + self.decode_raw(4)
            if e > 26:
                raise DmcError("DMC_ERR_CORRUPT",
                               f"{self.name}: escaped exponent {e} above 26")
        negative = self.decode_bit(s)
        if e == 0:
            magnitude = 1
        else:
            top = self.decode_bit(m.top[min(e, 15)])
            magnitude = ((2 + top) << (e - 1)) | self.decode_wide(e - 1)
        return -magnitude if negative else magnitude

    def finish(self):
        """Body read exactly, no overrun, state back at 2^16."""
        if self.overrun or self.pos != len(self.body):
            raise DmcError("DMC_ERR_CORRUPT",
                           f"{self.name}: read {self.pos} of "
                           f"{len(self.body)} bytes")
        if self.x != (1 << 16):
            raise DmcError("DMC_ERR_CORRUPT",
                           f"{self.name}: final state {self.x:#x}, not 2^16")


def bucket(x):
    """Section 4.4."""
    b = 0
    while x >= 2 and b < 22:
        x = (x * 181) >> 8
        b = b + 1
    return b


def update_mean(mean, r):
    """Section 4.4."""
    mean = mean + floor_div(16 * abs(r) - mean, 16)
    return max(mean, 1)


LIMIT = 1 << 24   # decoded integers stay within [-2^24, 2^24]


def check_value(v, what):
    if v < -LIMIT or v > LIMIT:
        raise DmcError("DMC_ERR_CORRUPT", f"{what} = {v} out of range")


# ---------------------------------------------------------------------------
# Temporal sequences (section 5.1)
# ---------------------------------------------------------------------------

class TemporalContext:
    """Section 5.1: 24 integer contexts and a running mean; 1.x integer
    models (4.3), 2.x symbol models centred at centre(b) with their own sign
    bit model (4.6, 4.7)."""

    def __init__(self, major):
        self.major = major
        if major == 1:
            self.bucket = [IntegerModel() for _ in range(24)]
        else:
            self.bucket = [IntContext(centre(b)) for b in range(24)]
        self.mean = 16

    def read(self, dec, b):
        if self.major == 1:
            model = self.bucket[b]
            return dec.decode_signed(model, model.sign)
        ctx = self.bucket[b]
        return dec.decode_int(ctx.model, ctx.sign)


def decode_temporal(rc, ctx, order, count):
    v = [0] * count
    last = [0, 0, 0]
    previous = 0
    for i in range(count):
        x = trunc_div(ctx.mean + 32 * abs(last[i % 3]) + 16 * abs(previous), 4)
        r = ctx.read(rc, bucket(x))
        if order == 0 or i < 3:
            p = 0
        elif order == 1 or i < 6:
            p = v[i - 3]
        else:
            p = 2 * v[i - 3] - v[i - 6]
        v[i] = p + r
        check_value(v[i], "temporal value")
        ctx.mean = update_mean(ctx.mean, r)
        last[i % 3] = r
        previous = r
    return v


def check_step(step, order, what):
    if not (math.isfinite(step) and 0 < step < 1e30):
        raise DmcError("DMC_ERR_CORRUPT", f"{what}: bad step {step!r}")
    if order > 2:
        raise DmcError("DMC_ERR_CORRUPT", f"{what}: bad order {order}")


# ---------------------------------------------------------------------------
# Header (section 3) and limits (section 12)
# ---------------------------------------------------------------------------

CAPS = {
    "V": 1 << 24,
    "M": 1 << 26,
    "T": 4096,
    "N": 1024,
    "output_bytes": 1 << 32,
    "work_per_byte": 1 << 22,
}


def read_varint(data, pos):
    value = 0
    for k in range(5):
        if pos >= len(data):
            raise DmcError("DMC_ERR_TRUNCATED", "varint cut short")
        byte = data[pos]
        pos += 1
        if k == 4 and byte > 0x0F:
            raise DmcError("DMC_ERR_TRUNCATED", "varint above 2^32")
        value |= (byte & 0x7F) << (7 * k)
        if byte & 0x80 == 0:
            if k > 0 and byte == 0:
                raise DmcError("DMC_ERR_TRUNCATED", "overlong varint")
            return value, pos
    raise DmcError("DMC_ERR_TRUNCATED", "varint longer than 5 bytes")


def parse_header(stream):
    if len(stream) < 4:
        raise DmcError("DMC_ERR_TRUNCATED", "fewer than 4 bytes")
    if stream[0:4] != b"DMCF":
        raise DmcError("DMC_ERR_BAD_MAGIC", "wrong magic")
    if len(stream) < 24:
        raise DmcError("DMC_ERR_TRUNCATED", "fewer than 24 bytes")
    h = {}
    h["major"], h["minor"], h["flags"], h["strategy"], h["cost"], \
        h["predictor"] = stream[4:10]
    h["quant_bits_q8"], = struct.unpack_from("<h", stream, 10)
    h["connectivity_hash"], h["base_hash"], h["crc32"] = \
        struct.unpack_from("<III", stream, 12)
    major, minor = h["major"], h["minor"]
    if major not in (1, 2):
        raise DmcError("DMC_ERR_UNSUPPORTED_VERSION", f"major {major}")
    if major == 1:
        # 1.x: in this order; an unknown predictor is unsupported, other
        # unknown values are corrupt (sections 3, 12, 13).
        if h["flags"] != 0:
            raise DmcError("DMC_ERR_CORRUPT", "flags not 0")
        if h["strategy"] > 3:
            raise DmcError("DMC_ERR_CORRUPT", "strategy above 3")
        if h["cost"] > 1:
            raise DmcError("DMC_ERR_CORRUPT", "cost above 1")
        if h["predictor"] > 1:
            raise DmcError("DMC_ERR_UNSUPPORTED_VERSION", "predictor above 1")
    else:
        # 2.x: the four together; unsupported when the stream's minor is
        # above the one implemented here (0), corrupt otherwise (section 13).
        if h["flags"] != 0 or h["strategy"] > 3 or h["cost"] > 1 \
                or h["predictor"] > 1:
            code = "DMC_ERR_UNSUPPORTED_VERSION" if minor > 0 else "DMC_ERR_CORRUPT"
            raise DmcError(code, f"flags/strategy/cost/predictor = "
                           f"{h['flags']}/{h['strategy']}/{h['cost']}/"
                           f"{h['predictor']} in a {major}.{minor} stream")

    pos = 24
    V, pos = read_varint(stream, pos)
    M, pos = read_varint(stream, pos)
    T, pos = read_varint(stream, pos)
    N, pos = read_varint(stream, pos)
    sizes = []
    for _ in range(4):
        s, pos = read_varint(stream, pos)
        sizes.append(s)
    h.update(V=V, M=M, T=T, N=N, section_size=sizes, header_size=pos)

    # limits (section 12)
    if V > CAPS["V"] or M > CAPS["M"] or T > CAPS["T"] or N > CAPS["N"]:
        raise DmcError("DMC_ERR_LIMIT", "a count above a cap")
    if 6 * M + 1 >= (1 << 32):
        raise DmcError("DMC_ERR_LIMIT", "6M + 1 >= 2^32")
    if 12 * V * T > CAPS["output_bytes"]:
        raise DmcError("DMC_ERR_LIMIT", "output too large")
    if 3 * V * T * N > CAPS["work_per_byte"] * len(stream):
        raise DmcError("DMC_ERR_LIMIT", "reconstruction work too large")
    # counts
    if T < 1 or N > 3 * T or (N > 0 and V == 0) or (major == 2 and N > 65535):
        raise DmcError("DMC_ERR_CORRUPT", "bad counts")
    # section sizes against the stream length
    after = len(stream) - pos
    if sum(sizes) > after:
        raise DmcError("DMC_ERR_TRUNCATED", "sections longer than the stream")
    if sum(sizes) < after:
        raise DmcError("DMC_ERR_TRAILING_DATA", "bytes after the last section")
    # CRC over bytes 0..19, four zero bytes, bytes 24..end
    if crc32(stream[0:20] + b"\0\0\0\0" + stream[24:]) != h["crc32"]:
        raise DmcError("DMC_ERR_CORRUPT", "CRC mismatch")
    # section size rules
    s0, s1, s2, s3 = sizes
    if major == 1:
        ok = s0 >= 5 and 3 * T <= 4096 * (s0 - 5 + 8)
        if N == 0:
            ok = ok and s1 == 0 and s2 == 0 and s3 == 0
        else:
            ok = ok and s1 >= 5 * N and 3 * T * N <= 4096 * (s1 - 5 * N + 8)
            ok = ok and V * N <= 4096 * (s3 + 8)
            if h["strategy"] == 0:
                ok = ok and s2 == 0
            else:
                ok = ok and s2 > 0
    else:
        ok = s0 >= 9 and (s0 - 5) % 2 == 0 and 3 * T <= 16384 * (s0 - 5 + 8)
        if N == 0:
            ok = ok and s1 == 0 and s2 == 0 and s3 == 0
        else:
            ok = ok and s1 >= 5 * N + 4 and (s1 - 5 * N) % 2 == 0
            ok = ok and 3 * T * N <= 16384 * (s1 - 5 * N + 8)
            ok = ok and s3 >= 4 and s3 % 2 == 0 and V <= 16384 * (s3 + 8)
            if h["strategy"] == 0:
                ok = ok and s2 == 0
            else:
                ok = ok and s2 >= 4 and s2 % 2 == 0
    if not ok:
        raise DmcError("DMC_ERR_CORRUPT", "a section size rule")
    return h


# ---------------------------------------------------------------------------
# Connectivity (section 7)
# ---------------------------------------------------------------------------

class Mesh:
    """Triangles without repeated index, edge slots and their neighbours
    (section 7.3)."""

    def __init__(self, indices):
        self.tris = []
        for k in range(0, len(indices), 3):
            t0, t1, t2 = indices[k], indices[k + 1], indices[k + 2]
            if t0 != t1 and t1 != t2 and t2 != t0:
                self.tris.append((t0, t1, t2))
            else:
                stat("7.3 triangle with a repeated index dropped")
        n_slots = 3 * len(self.tris)

        def key(s):
            a, b = self.edge(s)
            return (min(a, b), max(a, b), s)

        order = sorted(range(n_slots), key=key)
        # neighbour[s] = [slot before, slot after] in the same run, or None
        self.neighbour = [[None, None] for _ in range(n_slots)]
        for i in range(1, n_slots):
            s_prev, s = order[i - 1], order[i]
            if key(s_prev)[:2] == key(s)[:2]:
                self.neighbour[s][0] = s_prev
                self.neighbour[s_prev][1] = s
                if self.neighbour[s_prev][0] is not None:
                    stat("7.3 slot with two neighbours (edge of 3+ triangles)")

    def edge(self, s):
        """(a, b) of slot s."""
        t0, t1, t2 = self.tris[s // 3]
        return [(t0, t1), (t1, t2), (t2, t0)][s % 3]

    def opposite(self, s):
        t0, t1, t2 = self.tris[s // 3]
        return [t2, t0, t1][s % 3]


# ---------------------------------------------------------------------------
# Stream decoding (sections 5 to 11)
# ---------------------------------------------------------------------------

def decode_stream(stream, indices, base_positions, verbose=False):
    """Return (header, out) where out is a numpy float32 array of shape
    (T, V, 3).  indices: the triangle list (3M ints); base_positions: list of
    V (x, y, z) Python floats holding f32 values."""
    STATS.clear()
    h = parse_header(stream)
    V, M, T, N = h["V"], h["M"], h["T"], h["N"]
    stat(f"bitstream {h['major']}.x, strategy {h['strategy']}, predictor {h['predictor']}")
    if N == 0:
        stat("2 N = 0")
    predictor = h["predictor"]
    if verbose:
        print(f"  header: {h}")

    major = h["major"]
    if N > 0:
        # Section 3 / 7.1 / 7.2: the caller's mesh inputs, only when N > 0
        # (section 2: with N = 0 they are neither read nor checked).
        if indices is None or len(indices) != 3 * M \
                or fnv1a_indices(indices) != h["connectivity_hash"]:
            raise DmcError("DMC_ERR_CONNECTIVITY_MISMATCH", "index list differs")
        if predictor == 1:
            if base_positions is None or len(base_positions) != V:
                raise DmcError("DMC_ERR_INVALID_ARGUMENT",
                               "base positions missing or not V of them")
            raw = b"".join(struct.pack("<3f", *p) for p in base_positions)
            if crc32(raw) != h["base_hash"]:
                raise DmcError("DMC_ERR_BASE_MISMATCH", "base hash mismatch")

    # Split the sections.
    pos = h["header_size"]
    sections = []
    for size in h["section_size"]:
        sections.append(stream[pos:pos + size])
        pos += size
    avg_sec, basis_sec, flag_sec, res_sec = sections

    # 1.x: binary range coder (4.1); 2.x: rANS (4.5).
    Decoder = RangeDecoder if major == 1 else RansDecoder

    # ---- Section 5: average ------------------------------------------------
    step = read_f32(avg_sec, 0)
    order = avg_sec[4]
    check_step(step, order, "average")
    rc = Decoder(avg_sec[5:], "average")
    a = decode_temporal(rc, TemporalContext(major), order, 3 * T)
    rc.finish()
    A = [f32(float(a[r]) * step) for r in range(3 * T)]

    # ---- Section 6: basis --------------------------------------------------
    W = [[0.0] * N for _ in range(3 * T)]
    if N > 0:
        steps, orders = [], []
        for j in range(N):
            steps.append(read_f32(basis_sec, 5 * j))
            orders.append(basis_sec[5 * j + 4])
            check_step(steps[j], orders[j], f"basis {j}")
        rc = Decoder(basis_sec[5 * N:], "basis")
        ctx = TemporalContext(major)
        for j in range(N):
            b = decode_temporal(rc, ctx, orders[j], 3 * T)
            for r in range(3 * T):
                W[r][j] = f32(float(b[r]) * steps[j])
        rc.finish()

    # ---- Sections 7.3 to 10: adjacency, traversal, flags, residuals --------
    # Section 2: with N = 0 there is no traversal; the output is the average.
    c = [[0] * N for _ in range(V)]
    if N > 0:
        # Section 7.3: indices >= V are found after sections 5 and 6.
        if any(i >= V for i in indices):
            raise DmcError("DMC_ERR_INVALID_ARGUMENT", "index >= V")
        c = decode_features(h, indices, base_positions, flag_sec, res_sec)

    # ---- Section 11: reconstruction in float32 ----------------------------
    # Vectorised over the vertices only: every element is one IEEE binary32
    # multiply followed by one binary32 add, in the order of the spec.
    C = np.array(c, dtype=np.float64).reshape(V, N).astype(np.float32)
    out = np.zeros((T, V, 3), dtype=np.float32)
    for t in range(T):
        for i in range(3):
            acc = np.full(V, A[3 * t + i], dtype=np.float32)
            for j in range(N):
                term = C[:, j] * np.float32(W[3 * t + i][j])   # f32 multiply
                acc = acc + term                                # f32 add
            out[t, :, i] = acc
    return h, out


def reference_bits(V):
    n = 0
    while (1 << n) < V:
        n += 1
    return n


def group(j):
    return 0 if j < 4 else (1 if j < 16 else 2)


def gate_weights(x1, x2, x3, x4):
    """Section 10.2, predictor 1; x* are f32 triples held as Python floats
    (binary64, so double(x) is exact)."""
    e1 = [x1[k] - x3[k] for k in range(3)]
    e2 = [x2[k] - x3[k] for k in range(3)]
    d = [x4[k] - x3[k] for k in range(3)]
    g11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]
    g12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]
    g22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]
    b1 = e1[0] * d[0] + e1[1] * d[1] + e1[2] * d[2]
    b2 = e2[0] * d[0] + e2[1] * d[1] + e2[2] * d[2]
    det = g11 * g22 - g12 * g12
    if not (det > (1e-6 * g11) * g22):
        return 64, 64
    a = (b1 * g22 - b2 * g12) / det
    b = (b2 * g11 - b1 * g12) / det

    def weight(value):
        w = value * 64 + 0.5
        if math.isnan(w):
            return -128
        if w <= -128:
            return -128
        if w >= 192:
            return 192
        return int(math.floor(w))

    return weight(a), weight(b)


def decode_features(h, indices, base, flag_sec, res_sec):
    V, N = h["V"], h["N"]
    strategy, predictor = h["strategy"], h["predictor"]
    mesh = Mesh(indices)
    n_tris = len(mesh.tris)

    # Section 10 state (1.x: 10.1 to 10.3; 2.x: 10.4).
    major = h["major"]
    Decoder = RangeDecoder if major == 1 else RansDecoder
    rc = Decoder(res_sec, "residual")
    if major == 1:
        seed_model = [IntegerModel() for _ in range(N)]
        magnitude = [[IntegerModel() for _ in range(24)] for _ in range(3)]
    else:
        seed_ctx = [IntContext(None) for _ in range(N)]          # uniform
        magnitude = [[SymbolModel(centre(b)) for b in range(24)]
                     for _ in range(3)]
        count_ctx = [IntContext(1) for _ in range(16)]           # centred at 1
        groups = [0] * V
    sign = [[BitModel() for _ in range(3)] for _ in range(3)]
    reference = BitModel()
    mean = [16] * N
    c = [None] * V
    res = [None] * V

    # Section 9 state.
    frc = Decoder(flag_sec, "flag") if strategy != 0 else None
    flag_model = [BitModel() for _ in range(3)]
    offers = [0] * V

    # Section 8 state.
    done = [False] * n_tris
    known = [False] * V
    queue = []          # FIFO of gate codes; queue_head indexes the front
    queue_head = 0
    waiting = [[] for _ in range(V)]   # most recently added first

    def gate(g):
        s, d = g >> 1, g & 1
        s2 = mesh.neighbour[s][d]
        v1, v2 = mesh.edge(s)
        return s2 // 3, v1, v2, mesh.opposite(s), mesh.opposite(s2)

    def seed_vertex(v, seen):
        rows = [c[u] for u in seen]
        if len(seen) == 0 and rc.decode_bit(reference) == 1:
            if major == 1:
                ref = rc.decode_direct(reference_bits(V))
            else:
                ref = rc.decode_wide(reference_bits(V))   # 10.4
            if ref >= V or not known[ref]:
                raise DmcError("DMC_ERR_CORRUPT", f"bad reference {ref}")
            rows = [c[ref]]
            stat("10.1 reference vertex")
        stat(f"10.1 seed vertex with {len(rows)} row(s)")
        c[v] = [0] * N
        for j in range(N):
            if len(rows) == 0:
                p = 0
            elif len(rows) == 1:
                p = rows[0][j]
            else:
                p = floor_div(rows[0][j] + rows[1][j], 2)
            if major == 1:
                value = rc.decode_signed(seed_model[j], seed_model[j].sign)
            else:
                value = rc.decode_int(seed_ctx[j].model, seed_ctx[j].sign)
            c[v][j] = p + value
            check_value(c[v][j], "seed feature")
        res[v] = [0] * N
        if major != 1:
            groups[v] = 0

    def predict(g):
        t2, v1, v2, v3, v4 = gate(g)
        if predictor == 1:
            wa, wb = gate_weights(base[v1], base[v2], base[v3], base[v4])
        else:
            wa, wb = 64, 64
        r1, r2, r3 = res[v1], res[v2], res[v3]
        c[v4] = [0] * N
        res[v4] = [0] * N
        scaled = 0
        for j in range(N):
            n = abs(r1[j]) + abs(r2[j]) + abs(r3[j])
            x = trunc_div(mean[j] + 2 * trunc_div(16 * n, 3) + scaled, 4)
            s = r1[j] + r2[j] - r3[j]
            k = 1 if s > 0 else (2 if s < 0 else 0)
            r = rc.decode_signed(magnitude[group(j)][bucket(x)],
                                 sign[group(j)][k])
            if wa == 64 and wb == 64:
                p = c[v1][j] + c[v2][j] - c[v3][j]
            else:
                p = c[v3][j] + floor_div(wa * (c[v1][j] - c[v3][j])
                                         + wb * (c[v2][j] - c[v3][j]) + 32, 64)
            c[v4][j] = p + r
            check_value(c[v4][j], "predicted feature")
            res[v4][j] = r
            nxt = mean[j + 1] if j + 1 < N else mean[j]
            scaled = min(trunc_div(16 * abs(r) * nxt, mean[j]), 1 << 40)
            mean[j] = update_mean(mean[j], r)

    def predict2(g):
        """Section 10.4 (2.x)."""
        t2, v1, v2, v3, v4 = gate(g)
        if predictor == 1:
            wa, wb = gate_weights(base[v1], base[v2], base[v3], base[v4])
        else:
            wa, wb = 64, 64
        r1, r2, r3 = res[v1], res[v2], res[v3]
        q = trunc_div(groups[v1] + groups[v2] + groups[v3] + 1, 3)
        cc = count_class(q)
        G = q + rc.decode_int(count_ctx[cc].model, count_ctx[cc].sign)
        if G < 0 or G > trunc_div(N + 7, 8):
            raise DmcError("DMC_ERR_CORRUPT", f"group count {G} outside "
                           f"0..{trunc_div(N + 7, 8)}")
        groups[v4] = G
        if PREDICT_HOOK:
            PREDICT_HOOK(v4, (v1, v2, v3), known)
        stat("10.4 gate vertex, all components coded" if 8 * G >= N else
             ("10.4 gate vertex, no component coded" if G == 0 else
              "10.4 gate vertex, some components coded"))
        L = min(8 * G, N)
        res[v4] = [0] * N
        scaled = 0
        for j in range(L):
            n = abs(r1[j]) + abs(r2[j]) + abs(r3[j])
            x = trunc_div(mean[j] + 2 * trunc_div(16 * n, 3) + scaled, 4)
            s = r1[j] + r2[j] - r3[j]
            k = 1 if s > 0 else (2 if s < 0 else 0)
            r = rc.decode_int(magnitude[group(j)][bucket(x)],
                              sign[group(j)][k])
            res[v4][j] = r
            nxt = mean[j + 1] if j + 1 < L else mean[j]
            if r == 0:
                scaled = 0
            else:
                scaled = min(((16 * abs(r)) << bl(nxt)) >> bl(mean[j]), 1 << 40)
            mean[j] = update_mean(mean[j], r)
        c[v4] = [0] * N
        for j in range(N):
            if wa == 64 and wb == 64:
                p = c[v1][j] + c[v2][j] - c[v3][j]
            else:
                p = c[v3][j] + floor_div(wa * (c[v1][j] - c[v3][j])
                                         + wb * (c[v2][j] - c[v3][j]) + 32, 64)
            c[v4][j] = p + res[v4][j]
            check_value(c[v4][j], "predicted feature")

    def read_flag(g):
        if strategy == 0:
            return 1
        v4 = gate(g)[4]
        k = min(offers[v4], 2)
        bit = frc.decode_bit(flag_model[k])
        if bit == 0 and offers[v4] < 255:
            offers[v4] += 1
        return bit

    def make_known(v):
        known[v] = True
        queue.extend(waiting[v])       # in list order (most recent first)
        waiting[v] = []

    def seed_triangle(t):
        seen = []
        for v in mesh.tris[t]:
            if not known[v]:
                seed_vertex(v, seen)
                make_known(v)
            else:
                stat("8 seed triangle vertex already known")
            seen.append(v)

    def expand(t):
        done[t] = True
        for e in range(3):
            for d in range(2):
                s2 = mesh.neighbour[3 * t + e][d]
                if s2 is not None and not done[s2 // 3]:
                    queue.append(2 * (3 * t + e) + d)

    for t in range(n_tris):
        if done[t]:
            continue
        seed_triangle(t)
        expand(t)
        while queue_head < len(queue):
            g = queue[queue_head]
            queue_head += 1
            t2, v1, v2, v3, v4 = gate(g)
            if done[t2]:
                continue
            if known[v4]:
                stat("8 gate to a known apex")
                expand(t2)
                continue
            if read_flag(g) == 1:
                stat("8 gate predicted")
                if major == 1:
                    predict(g)
                else:
                    predict2(g)
                make_known(v4)
                expand(t2)
            else:
                waiting[v4].insert(0, g)
                stat("9 flag 0 (gate waits)")
    for v in range(V):                      # isolated vertices
        if not known[v]:
            stat("8 isolated vertex")
            seed_vertex(v, [])
            known[v] = True

    if frc is not None:
        frc.finish()
    rc.finish()
    if FEATURES_HOOK:
        FEATURES_HOOK(c)
    return c


# ---------------------------------------------------------------------------
# GLB access
# ---------------------------------------------------------------------------

def read_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67:
        raise ValueError(f"{path}: not a GLB")
    pos = 12
    gltf, bin_chunk = None, b""
    while pos + 8 <= min(length, len(data)):
        chunk_len, chunk_type = struct.unpack_from("<II", data, pos)
        chunk = data[pos + 8:pos + 8 + chunk_len]
        if chunk_type == 0x4E4F534A:      # JSON
            gltf = json.loads(chunk.decode("utf-8"))
        elif chunk_type == 0x004E4942:    # BIN
            bin_chunk = chunk
        pos += 8 + chunk_len
    return gltf, bin_chunk


def buffer_view_bytes(gltf, bin_chunk, index):
    view = gltf["bufferViews"][index]
    if view.get("buffer", 0) != 0:
        raise ValueError("only buffer 0 (the GLB BIN chunk) is supported")
    start = view.get("byteOffset", 0)
    return bin_chunk[start:start + view["byteLength"]], view


COMPONENT = {5121: ("B", 1), 5123: ("H", 2), 5125: ("I", 4), 5126: ("f", 4)}
NCOMP = {"SCALAR": 1, "VEC3": 3}


def read_accessor(gltf, bin_chunk, index, float_bits=False):
    """Return a list of tuples (one per element).  With float_bits, FLOAT
    components are returned as their uint32 bit patterns."""
    acc = gltf["accessors"][index]
    fmt, size = COMPONENT[acc["componentType"]]
    if float_bits and fmt == "f":
        fmt = "I"
    ncomp = NCOMP[acc["type"]]
    count = acc["count"]
    if "bufferView" not in acc:
        out = [tuple([0] * ncomp)] * count
    else:
        data, view = buffer_view_bytes(gltf, bin_chunk, acc["bufferView"])
        stride = view.get("byteStride", size * ncomp)
        offset = acc.get("byteOffset", 0)
        out = [struct.unpack_from("<" + fmt * ncomp, data, offset + k * stride)
               for k in range(count)]
    if "sparse" in acc:
        # glTF sparse storage: the listed elements replace those of the base.
        sp = acc["sparse"]
        ifmt, isize = COMPONENT[sp["indices"]["componentType"]]
        idata, _ = buffer_view_bytes(gltf, bin_chunk, sp["indices"]["bufferView"])
        vdata, _ = buffer_view_bytes(gltf, bin_chunk, sp["values"]["bufferView"])
        ioff, voff = sp["indices"].get("byteOffset", 0), sp["values"].get("byteOffset", 0)
        out = list(out)
        for k in range(sp["count"]):
            i = struct.unpack_from("<" + ifmt, idata, ioff + k * isize)[0]
            out[i] = struct.unpack_from("<" + fmt * ncomp, vdata, voff + k * size * ncomp)
    return out


def triangle_list(gltf, bin_chunk, prim, vertex_count):
    """glTF 2.0 section 3.7.2.1, as required by README.md validity rule 3."""
    if "indices" in prim:
        idx = [e[0] for e in read_accessor(gltf, bin_chunk, prim["indices"])]
    else:
        idx = list(range(vertex_count))
    mode = prim.get("mode", 4)
    tris = []
    if mode == 4:
        if len(idx) % 3:
            raise ValueError("TRIANGLES index count is not a multiple of 3")
        for k in range(0, len(idx), 3):
            tris += [idx[k], idx[k + 1], idx[k + 2]]
    elif mode == 5:      # strip: p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
        for i in range(len(idx) - 2):
            tris += [idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]]
    elif mode == 6:      # fan: p_i = {v_{i+1}, v_{i+2}, v_0}
        for i in range(len(idx) - 2):
            tris += [idx[i + 1], idx[i + 2], idx[0]]
    # modes 0..3 (points, lines): no triangles
    return tris


def compressed_primitives(gltf):
    for m, mesh in enumerate(gltf.get("meshes", [])):
        for p, prim in enumerate(mesh.get("primitives", [])):
            ext = prim.get("extensions", {}).get(EXTENSION)
            if ext is not None:
                yield m, p, prim, ext


# ---------------------------------------------------------------------------
# Main
# ---------------------------------------------------------------------------

def attribute_streams(ext):
    """(semantic, [bufferView, ...]) of every stream of a primitive's
    extension object, POSITION first, then the `attributes` in name order
    (README: "bufferView" and "chunks" for POSITION; an attribute is one
    bufferView, or an array of them when chunked)."""
    out = [("POSITION", [ext["bufferView"]] + list(ext.get("chunks", [])))]
    for sem in sorted(ext.get("attributes", {})):
        views = ext["attributes"][sem]
        out.append((sem, list(views) if isinstance(views, list) else [views]))
    return out


def base_mesh(gltf, bin_chunk, prim):
    """(base positions, unrolled triangle list) of a primitive as a loader
    has them, or None where the base is Draco-compressed (this decoder has no
    Draco decoder)."""
    if "KHR_draco_mesh_compression" in prim.get("extensions", {}):
        return None
    base = [tuple(float(x) for x in e) for e in
            read_accessor(gltf, bin_chunk, prim["attributes"]["POSITION"])]
    return base, triangle_list(gltf, bin_chunk, prim, len(base))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("input")
    ap.add_argument("-o", "--output")
    ap.add_argument("--compare")
    ap.add_argument("--mesh-from")
    ap.add_argument("--json")
    ap.add_argument("--stats", action="store_true")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()

    gltf, bin_chunk = read_glb(args.input)
    ref = read_glb(args.compare) if args.compare else None
    mesh_src = read_glb(args.mesh_from) if args.mesh_from else None
    out_file = open(args.output, "wb") if args.output else None
    failures = 0
    total_compared = total_mismatch = 0
    records = []
    for m, p, prim, ext in compressed_primitives(gltf):
        label = f"mesh {m} primitive {p}"
        mesh = base_mesh(gltf, bin_chunk, prim)
        if mesh is None and mesh_src is not None:
            mgltf, mbin = mesh_src
            mesh = base_mesh(mgltf, mbin, mgltf["meshes"][m]["primitives"][p])
        if mesh is None:
            print(f"{label}: rejected: Draco base mesh (this decoder cannot "
                  f"decode Draco; pass --mesh-from a plain copy)")
            failures += 1
            continue
        base, indices = mesh
        n_targets = len(prim.get("targets", []))
        for sem, views in attribute_streams(ext):
            slabel = f"{label} {sem}"
            # A long animation is split into chunks of consecutive targets.
            parts, headers = [], []
            try:
                for view in views:
                    stream, _ = buffer_view_bytes(gltf, bin_chunk, view)
                    h, part = decode_stream(stream, indices, base, args.verbose)
                    if h["V"] != len(base):
                        raise DmcError("DMC_ERR_INVALID_ARGUMENT",
                                       f"stream V = {h['V']} but POSITION "
                                       f"count = {len(base)} (section 12)")
                    parts.append(part)
                    headers.append(h)
                    if args.stats:
                        print(f"{slabel} chunk {len(parts) - 1} paths: " +
                              "; ".join(f"{k}: {v}" for k, v in sorted(STATS.items())))
            except DmcError as err:
                print(f"{slabel}: rejected: {err}")
                failures += 1
                continue
            out = np.concatenate(parts, axis=0)
            if out.shape[0] != n_targets:
                print(f"{slabel}: rejected: streams hold {out.shape[0]} "
                      f"targets, the primitive has {n_targets} (section 12)")
                failures += 1
                continue
            first = 0
            for k, (h, part) in enumerate(zip(headers, parts)):
                records.append({
                    "mesh": m, "primitive": p, "semantic": sem, "chunk": k,
                    "first_target": first, "vertices": h["V"],
                    "triangles": h["M"], "targets": h["T"],
                    "basis_size": h["N"],
                    "version": f"{h['major']}.{h['minor']}",
                    "strategy": h["strategy"], "predictor": h["predictor"],
                    "decoded_sha256": hashlib.sha256(
                        part.astype("<f4").tobytes()).hexdigest()})
                first += h["T"]
            h = headers[0]
            print(f"{slabel}: bitstream {h['major']}.{h['minor']} V={h['V']} "
                  f"M={h['M']} T={out.shape[0]} "
                  f"N={'/'.join(str(x['N']) for x in headers)} "
                  f"strategy={h['strategy']} predictor={h['predictor']} "
                  f"chunks={len(parts)} -> {out.size} floats")
            if out_file:
                out_file.write(out.astype("<f4").tobytes())
            if ref is not None:
                rgltf, rbin = ref
                rprim = rgltf["meshes"][m]["primitives"][p]
                mismatch = 0
                for t, target in enumerate(rprim["targets"]):
                    bits = np.array(read_accessor(rgltf, rbin, target[sem],
                                                  float_bits=True),
                                    dtype=np.uint32)
                    mismatch += int(np.count_nonzero(
                        bits.reshape(-1, 3) != out[t].view(np.uint32)))
                total_compared += out.size
                total_mismatch += mismatch
                print(f"{slabel}: compared {out.size} floats, "
                      f"{mismatch} mismatch")
                if mismatch:
                    failures += 1
    if out_file:
        out_file.close()
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"streams": records, "failures": failures}, f, indent=1)
            f.write("\n")
    if ref is not None:
        print(f"total: {total_compared} floats compared, "
              f"{total_mismatch} mismatching")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

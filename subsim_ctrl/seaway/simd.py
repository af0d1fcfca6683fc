"""Hand-written LLVM IR for the wave kernels: row-by-vector sums with the lane partial sums held
in vector registers, and an exact power of two that vectorises.

The strip wave loads spend most of their time in nine sums per station, each
``sum_i table[r, i] * v[i]`` over the wave components, split into ``LANES`` interleaved partial
sums in a fixed order (``seaway.loads.LANES``: component i goes to lane i mod LANES, each lane
in component order, then the lanes added in lane order). Written in numba, the partial sums
live in an array that LLVM keeps in memory: every multiply-add loads and stores its partial
sum. Here they are SSA values of ``<W x double>`` vectors (LANES / W per row), so they stay in
registers for the whole pass and each component costs only the loads of its table entries and
of v.

The arithmetic and its order are those of the numba loop it replaces: lane ln = fma(table,
v, lane ln) component after component (``llvm.fma``, what the loop's "contract" fastmath
compiled to on this machine), then 0 + lane 0 + lane 1 + ... + lane LANES-1. The plain
multiplies and adds carry a flag of their own (:func:`_exact`), so numba's fastmath pass
cannot make them fusable in a fastmath caller. The sums are bit-identical to the numba loop
(``tests/seaway/test_simd.py``) whatever vector width the machine has: the order is written
here, not chosen by the compiler. (On a CPU without FMA, ``llvm.fma`` is a library call: exact
still, but slow, and the numba loop there would not have fused.)

Safety: the loops take whole blocks of ``lanes`` (W for :func:`rotate`) up to m_pad, and m_pad
is cut to the arrays' lengths, so no argument can make them read or write past an array; a
table with too few rows or an ``out`` too short gives no read and no write at all. Arrays must
be C-contiguous float64, and the ones written writable (otherwise a typing error).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: Doubles per vector: one AVX-512 register, or two AVX2 ones (LLVM splits the type).
W = 8
#: Bytes: arrays the kernels read in vectors start on a cache line (a 64-byte load that
#: straddles two lines costs two).
ALIGN = 64


def aligned_zeros(shape) -> np.ndarray:
    """Zeros of float64 ``shape``, C-ordered, starting on an ALIGN-byte boundary."""
    n = int(np.prod(shape))
    buf = np.zeros(n + ALIGN // 8)
    start = (-buf.ctypes.data % ALIGN) // 8
    return buf[start:start + n].reshape(shape)


@intrinsic
def pow2(typingctx, n):
    """2.0 ** n for an integer -1022 <= n <= 1023 (a normal double), built from its exponent bits:
    exact, and it vectorises without the gather a table lookup needs."""
    if not isinstance(n, types.Integer):
        return None
    sig = types.float64(n)

    def codegen(context, builder, sig, args):
        i64 = ir.IntType(64)
        n64 = context.cast(builder, args[0], sig.args[0], types.int64)
        bits = builder.shl(builder.add(n64, ir.Constant(i64, 1023)), ir.Constant(i64, 52))
        return builder.bitcast(bits, ir.DoubleType())

    return sig, codegen


def lane_dots(rows: tuple[int, ...], lanes: int):
    """A compiled-code function ``f(table, v, m_pad, out)`` for numba kernels: out[j] = sum_i
    table[rows[j], i] * v[i] over i < m_pad, in the fixed lane order.

    table (n_rows, >= m_pad) C-ordered float64; v (>= m_pad,) and out (len(rows),) contiguous
    float64; m_pad a multiple of ``lanes`` (the padding entries of table are zero: entries past
    the last whole block are not read), ``lanes`` a multiple of W. m_pad < lanes writes zeros.
    """
    codegen = _codegen(rows, lanes, "plain")

    @intrinsic
    def dots(typingctx, table, v, m_pad, out):
        sig = _signature(table, (v,), m_pad, out)
        return None if sig is None else (sig, codegen)

    return dots


def lane_dots_rotating(rows: tuple[int, ...], lanes: int):
    """As :func:`lane_dots` over v = pi, then the complex vector (pr, pi) multiplied in place by
    (sr, si) element by element, as :func:`rotate` does it (the wave phasor stepped to the
    next station): ``f(table, pr, pi, sr, si, m_pad, out)``."""
    codegen = _codegen(rows, lanes, "rotate")

    @intrinsic
    def dots(typingctx, table, pr, pi, sr, si, m_pad, out):
        sig = _signature(table, (pr, pi, sr, si), m_pad, out, written=(0, 1))
        return None if sig is None else (sig, codegen)

    return dots


def lane_dots_scaled(cos_rows: tuple[int, ...], sin_rows: tuple[int, ...], lanes: int):
    """``f(table, pr, pi, fac, m_pad, out)``: the sums of :func:`lane_dots` over v = pr fac for
    ``cos_rows``, then over v = pi fac for ``sin_rows`` (the wave phasor at an appendage's
    height), into out (len(cos_rows) + len(sin_rows),). The products pr fac and pi fac are
    rounded before their multiply-add, as in the numba loop these replaced."""
    codegen = _codegen(cos_rows + sin_rows, lanes, "scaled", n_cos=len(cos_rows))

    @intrinsic
    def dots(typingctx, table, pr, pi, fac, m_pad, out):
        sig = _signature(table, (pr, pi, fac), m_pad, out)
        return None if sig is None else (sig, codegen)

    return dots


@intrinsic
def rotate(typingctx, pr, pi, sr, si, m_pad):
    """(pr, pi) *= (sr, si) element by element over i < m_pad (whole blocks of W), in place:
    pr' = fma(pr, sr, -(pi si)), pi' = fma(pi, sr, pr si), the roundings of the numba loop it
    replaced. Written here rather than left to the compiler: whether LLVM fuses a multiply
    into an add under "contract" depends on the code around it, and the stations the sums
    skip must step the phasor exactly as the ones they take (:func:`lane_dots_rotating`)."""
    if not (all(_vector(v) for v in (pr, pi, sr, si)) and pr.mutable and pi.mutable
            and isinstance(m_pad, types.Integer)):
        return None
    sig = types.void(pr, pi, sr, si, m_pad)

    def codegen(context, builder, sig, args):
        fma = _fma(builder, ir.VectorType(ir.DoubleType(), W))
        arrays = [context.make_array(sig.args[q])(context, builder, args[q]) for q in range(4)]
        data = [a.data for a in arrays]
        n = _clamped(builder, context.cast(builder, args[4], sig.args[4], types.int64), arrays)

        def body(i, carried):
            _rotate_block(builder, fma, data, i)
            return []

        _vector_loop(builder, n, W, [], body)
        return context.get_dummy_value()

    return sig, codegen


def _fma(builder, vec):
    return cgutils.get_or_insert_function(builder.module, ir.FunctionType(vec, [vec, vec, vec]),
                                          f"llvm.fma.v{vec.count}f64")


def _vector_at(builder, base, offset):
    vec = ir.VectorType(ir.DoubleType(), W)
    return builder.bitcast(builder.gep(base, [offset]), vec.as_pointer())


def _load(builder, base, offset):
    """The W doubles at ``offset`` of the double pointer ``base`` (no alignment assumed)."""
    return builder.load(_vector_at(builder, base, offset), align=8)


def _store(builder, value, base, offset):
    """Store the W doubles ``value`` at ``offset`` of ``base``."""
    builder.store(value, _vector_at(builder, base, offset), align=8)


def _rotate_block(builder, fma, data, offset, pi=None):
    """(pr, pi) *= (sr, si) for the W elements at ``offset`` of data = (pr, pi, sr, si) pointers;
    ``pi`` the block of pi when already loaded."""
    pr = _load(builder, data[0], offset)
    pi = _load(builder, data[1], offset) if pi is None else pi
    sr = _load(builder, data[2], offset)
    si = _load(builder, data[3], offset)
    re = builder.call(fma, [pr, sr, builder.fneg(_exact(builder.fmul(pi, si)))])
    im = builder.call(fma, [pi, sr, _exact(builder.fmul(pr, si))])
    _store(builder, re, data[0], offset)
    _store(builder, im, data[1], offset)


def _exact(instr):
    """Mark a float instruction with a flag of its own ("nsz", harmless here), so that numba's
    fastmath pass, which adds its flags to every float instruction that has none, leaves it
    alone: "contract" on it would let LLVM fuse it into an add and change the rounding."""
    instr.flags.append("nsz")
    return instr


def _clamped(builder, n, arrays, columns=None):
    """n limited to the length of every 1-d array of ``arrays`` (and to ``columns``): the loops
    never read or write past an array, whatever m_pad a caller passes."""
    for a in arrays:
        length = cgutils.unpack_tuple(builder, a.shape, 1)[0]
        n = builder.select(builder.icmp_signed("<", length, n), length, n)
    if columns is not None:
        n = builder.select(builder.icmp_signed("<", columns, n), columns, n)
    return n


def _vector_loop(builder, n, step: int, initial: list, body) -> list:
    """Emit ``for i in range(0, n - step + 1, step)``, whole blocks of ``step`` only (nothing for
    n < step), carrying the values ``initial`` from one pass to the next: body(i, carried)
    returns the next ones. Returns the values after the loop (``initial`` if it never ran); the
    builder is left after the loop."""
    i64 = ir.IntType(64)
    entry = builder.block
    loop = builder.append_basic_block("simd.loop")
    done = builder.append_basic_block("simd.done")
    builder.cbranch(builder.icmp_signed(">=", n, ir.Constant(i64, step)), loop, done)
    builder.position_at_end(loop)
    i = builder.phi(i64)
    carried = [builder.phi(v.type) for v in initial]
    new = body(i, carried)
    i_next = builder.add(i, ir.Constant(i64, step))
    tail = builder.block
    i.add_incoming(ir.Constant(i64, 0), entry)
    i.add_incoming(i_next, tail)
    for phi, first, nxt in zip(carried, initial, new):
        phi.add_incoming(first, entry)
        phi.add_incoming(nxt, tail)
    builder.cbranch(builder.icmp_signed("<=", builder.add(i_next, ir.Constant(i64, step)), n), loop, done)
    builder.position_at_end(done)
    final = [builder.phi(v.type) for v in initial]
    for phi, first, last in zip(final, initial, new):
        phi.add_incoming(first, entry)
        phi.add_incoming(last, tail)
    return final


def _vector(a) -> bool:
    return isinstance(a, types.Array) and a.ndim == 1 and a.dtype == types.float64 and a.layout == "C"


def _signature(table, vecs, m_pad, out, written=()):
    """The signature for these argument types, or None (numba then reports no matching
    definition); ``written`` the indices of the vectors written in place (and out) must be
    writable arrays."""
    if not (isinstance(table, types.Array) and table.ndim == 2 and table.dtype == types.float64
            and table.layout == "C" and all(_vector(v) for v in vecs) and _vector(out) and out.mutable
            and all(vecs[q].mutable for q in written) and isinstance(m_pad, types.Integer)):
        return None
    return types.void(table, *vecs, m_pad, out)


def _codegen(rows: tuple[int, ...], lanes: int, kind: str, n_cos: int = 0):
    """The IR builder of a lane_dots function (arguments: table, the vectors, m_pad, out):
    ``kind`` "plain" (v), "rotate" (pr, pi, sr, si) or "scaled" (pr, pi, fac; the first n_cos
    rows on pr fac, the others on pi fac)."""
    if lanes % W:
        raise ValueError(f"lanes must be a multiple of {W}")
    per_row = lanes // W
    n_vec = {"plain": 1, "rotate": 4, "scaled": 3}[kind]

    def codegen(context, builder, sig, args):
        dbl, i64, i32 = ir.DoubleType(), ir.IntType(64), ir.IntType(32)
        vec = ir.VectorType(dbl, W)
        fma = _fma(builder, vec)
        tab = context.make_array(sig.args[0])(context, builder, args[0])
        arrays = [context.make_array(sig.args[1 + q])(context, builder, args[1 + q]) for q in range(n_vec)]
        data = [a.data for a in arrays]
        res = context.make_array(sig.args[-1])(context, builder, args[-1])
        n_rows, n_cols = cgutils.unpack_tuple(builder, tab.shape, 2)
        # a table with too few rows or an out too short: nothing is read or written
        fits = builder.and_(builder.icmp_signed(">", n_rows, ir.Constant(i64, max(rows))),
                            builder.icmp_signed(">=", cgutils.unpack_tuple(builder, res.shape, 1)[0],
                                                ir.Constant(i64, len(rows))))
        n = _clamped(builder, context.cast(builder, args[-2], sig.args[-2], types.int64), arrays, n_cols)
        n = builder.select(fits, n, ir.Constant(i64, 0))
        row_stride = builder.sdiv(cgutils.unpack_tuple(builder, tab.strides, 2)[0], ir.Constant(i64, 8))
        row_ptr = [builder.gep(tab.data, [builder.mul(row_stride, ir.Constant(i64, r))]) for r in rows]
        zero = ir.Constant(vec, [0.0] * W)

        def body(i, acc):             # acc: the partial sums, row after row, per_row vectors each
            offsets = [builder.add(i, ir.Constant(i64, h * W)) for h in range(per_row)]
            if kind == "scaled":
                fac = [_load(builder, data[2], o) for o in offsets]
                on_cos = [_exact(builder.fmul(_load(builder, data[0], o), f)) for o, f in zip(offsets, fac)]
                on_sin = [_exact(builder.fmul(_load(builder, data[1], o), f)) for o, f in zip(offsets, fac)]
                source = [on_cos if r < n_cos else on_sin for r in range(len(rows))]
            else:
                vals = [_load(builder, data[1] if kind == "rotate" else data[0], o) for o in offsets]
                source = [vals] * len(rows)
            new = [builder.call(fma, [_load(builder, row_ptr[r], o), source[r][h], acc[r * per_row + h]])
                   for r in range(len(rows)) for h, o in enumerate(offsets)]
            if kind == "rotate":
                for h, o in enumerate(offsets):
                    _rotate_block(builder, fma, data, o, pi=vals[h])
            return new

        final = _vector_loop(builder, n, lanes, [zero] * (len(rows) * per_row), body)
        for r in range(len(rows)):
            total = ir.Constant(dbl, 0.0)
            for h in range(per_row):
                for ln in range(W):
                    lane = builder.extract_element(final[r * per_row + h], ir.Constant(i32, ln))
                    total = _exact(builder.fadd(total, lane))
            with builder.if_then(fits):
                builder.store(total, builder.gep(res.data, [ir.Constant(i64, r)]))
        return context.get_dummy_value()

    return codegen

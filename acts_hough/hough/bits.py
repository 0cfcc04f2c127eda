"""Bit kernels shared by the stages that count distinct layers as bit masks."""

from __future__ import annotations

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic


@intrinsic
def _ctpop(typingctx, value):
    """LLVM's ctpop: one POPCNT instruction (or a vectorized sequence) per word."""
    if not isinstance(value, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.ctpop(args[0])

    return value(value), codegen


@numba.njit(inline="always")
def popcount(v):
    """Set bits of an unsigned integer (a layer mask), as an int64."""
    return np.int64(_ctpop(v))


@numba.njit(inline="always")
def popcount_narrow(v):
    """Set bits of an unsigned integer, in its own width: a loop of these over a row of
    masks vectorizes, where popcount's widening to int64 does not."""
    return _ctpop(v)


def mask_dtype(n_bits: int):
    """The narrowest unsigned dtype with ``n_bits`` bits (at most 64)."""
    for dtype in (np.uint16, np.uint32, np.uint64):
        if n_bits <= np.iinfo(dtype).bits:
            return dtype
    raise ValueError(f"{n_bits} distinct layers in one eta slice do not fit the fill's 64-bit layer mask "
                     "(a detector with more needs narrower slices)")


@intrinsic
def _cttz(typingctx, value):
    """LLVM's cttz: the index of the lowest set bit (TZCNT)."""
    if not isinstance(value, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.cttz(args[0], context.get_constant(types.boolean, False))

    return value(value), codegen


@numba.njit(inline="always")
def lowest_bit(v):
    """Index of the lowest set bit of a nonzero unsigned integer."""
    return np.int64(_cttz(v))


@numba.njit(inline="always")
def bit_window(words, lo, hi):
    """Bits lo..hi (hi - lo < 64) of the bit array ``words`` as one word, bit 0 = lo.

    ``words`` needs one word past the last one ``hi`` falls in.
    """
    w = np.uint64(lo >> 6)  # unsigned: no negative-index wrap-around
    s = np.uint64(lo & 63)
    # (x << 1) << (63 - s): a shift by 64 is undefined, and s = 0 needs no high part
    window = (words[w] >> s) | ((words[w + np.uint64(1)] << np.uint64(1)) << (np.uint64(63) - s))
    return window & ((np.uint64(2) << np.uint64(hi - lo)) - np.uint64(1))


@numba.njit(inline="always")
def bits_between(lo, hi):
    """A word with bits lo..hi (0 <= lo <= hi <= 63) set."""
    return (~np.uint64(0) >> np.uint64(63 - hi + lo)) << np.uint64(lo)


@numba.njit(inline="always")
def _planes_of_few(masks, n_slots):
    """Each bit's count over fewer than 8 masks, bit-sliced: plane b holds bit b of
    every count (three planes)."""
    c0 = c1 = c2 = np.uint64(0)
    for q in range(n_slots):
        carry = masks[q]
        c0, carry = c0 ^ carry, c0 & carry
        c1, carry = c1 ^ carry, c1 & carry
        c2 ^= carry
    return c2, c1, c0


@numba.njit(inline="always")
def _planes_of_many(masks, n_slots):
    """_planes_of_few for up to 127 masks (seven planes)."""
    c0 = c1 = c2 = c3 = c4 = c5 = c6 = np.uint64(0)
    for q in range(n_slots):
        carry = masks[q]
        c0, carry = c0 ^ carry, c0 & carry
        c1, carry = c1 ^ carry, c1 & carry
        c2, carry = c2 ^ carry, c2 & carry
        c3, carry = c3 ^ carry, c3 & carry
        c4, carry = c4 ^ carry, c4 & carry
        c5, carry = c5 ^ carry, c5 & carry
        c6 ^= carry
    return c6, c5, c4, c3, c2, c1, c0


@numba.njit(inline="always")
def _highest(planes):
    """The largest count of bit-sliced planes (top plane first), kept from the top down."""
    cells = ~np.uint64(0)
    count = 0
    top = len(planes) - 1
    for b in range(len(planes)):
        both = cells & planes[b]
        if both:
            cells = both
            count |= 1 << (top - b)
    return count


@numba.njit(inline="always")
def _at_least(planes, enough):
    """The bits whose bit-sliced count (top plane first) reaches ``enough``: compared
    from the top plane down."""
    top = len(planes) - 1
    if enough >= 1 << (top + 1):
        return np.uint64(0)
    greater = np.uint64(0)
    equal = ~np.uint64(0)
    for b in range(len(planes)):
        if (enough >> (top - b)) & 1:
            equal &= planes[b]
        else:
            greater |= equal & planes[b]
            equal &= ~planes[b]
    return greater | equal


@numba.njit(inline="always")
def max_bit_count(masks, n_slots):
    """The most of the ``n_slots`` masks that share a bit: their per-bit count added up
    bit-sliced, then the highest count. As few planes as the count needs: three below
    8 masks (most peaks), seven for up to 127."""
    if n_slots < 8:
        return _highest(_planes_of_few(masks, n_slots))
    return _highest(_planes_of_many(masks, n_slots))


@numba.njit(inline="always")
def bits_reaching(masks, n_slots, enough):
    """The bits that at least ``enough`` of the ``n_slots`` masks (up to 127) share."""
    if n_slots < 8:
        return _at_least(_planes_of_few(masks, n_slots), enough)
    return _at_least(_planes_of_many(masks, n_slots), enough)


@intrinsic
def _read_cycle_counter(typingctx):
    """LLVM's readcyclecounter (RDTSC): a clock for the stages inside one compiled call."""
    from llvmlite import ir

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=ir.FunctionType(ir.IntType(64), []))
        return builder.call(fn, [])

    return types.int64(), codegen


@numba.njit(inline="always")
def cycles():
    """A monotonic tick count (the CPU's time stamp counter): for ratios of time spans
    within one call, which the caller scales by the call's wall time."""
    return _read_cycle_counter()


def _word_at(typingctx, array, index):
    """Whether an unaligned 64-bit access at element ``index`` of ``array`` types (None: no)."""
    if not isinstance(array, types.Array) or not isinstance(index, types.Integer):
        return None
    return array.dtype.bitwidth


@intrinsic
def load_word(typingctx, array, index):
    """The 64 bits from element ``index`` of a C-contiguous array on, at any alignment
    (several narrow elements in one load). The caller keeps index + 64 bits in bounds."""
    if _word_at(typingctx, array, index) is None:
        return None
    from llvmlite import ir

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, value=args[0])
        ptr = builder.gep(ary.data, [args[1]])
        return builder.load(builder.bitcast(ptr, ir.IntType(64).as_pointer()), align=1)

    return types.uint64(array, index), codegen


@intrinsic
def store_word(typingctx, array, index, value):
    """Store 64 bits at element ``index`` of a C-contiguous array on, at any alignment."""
    if _word_at(typingctx, array, index) is None or not isinstance(value, types.Integer):
        return None
    from llvmlite import ir

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, value=args[0])
        ptr = builder.gep(ary.data, [args[1]])
        builder.store(args[2], builder.bitcast(ptr, ir.IntType(64).as_pointer()), align=1)
        return context.get_dummy_value()

    return types.void(array, index, types.uint64), codegen

# gdb pretty printers for the CES runtime (docs/debugging.md, "Replaying a run").
#
#   (gdb) source <prefix>/share/ces/gdb/ces_printers.py
#   (gdb) print alpha
#   $1 = prob<double> sampled: 1000 samples, mean 1.5707..., sd 0.0123, ESS 1000,
#        first samples [1.56, 1.58, ...], first weights [uniform]
#
# ces::prob<T> holds its atoms or samples in values_ (std::vector<T>) and their probabilities in
# weights_ (std::vector<double>, normalised; empty: all equal), exact_ tells which of the two
# states it is in (runtime/include/ces/prob.hpp). The mean and the spread are computed in the
# runtime's order (prob<T>::expectation(), ces::variance()), so the printed mean is the one the
# program computes, to the last bit. Numbers are read from the inferior's memory in one block:
# a million samples print as fast as ten.
import math
import struct

import gdb
import gdb.printing

SHOWN = 5  # samples and weights shown

_FORMATS = {
    ("float", 4): "f", ("double", 8): "d", ("long double", 16): None,
    ("bool", 1): "?", ("char", 1): "b", ("signed char", 1): "b", ("unsigned char", 1): "B",
    ("short", 2): "h", ("unsigned short", 2): "H", ("int", 4): "i", ("unsigned int", 4): "I",
    ("long", 8): "q", ("unsigned long", 8): "Q", ("long long", 8): "q",
    ("unsigned long long", 8): "Q",
}


def _vector(v):
    """(first element's address, element count, element type) of a libstdc++ std::vector."""
    impl = v["_M_impl"]
    start, finish = impl["_M_start"], impl["_M_finish"]
    elem = start.type.strip_typedefs().target().strip_typedefs()
    return start, int(finish - start), elem


def _numbers(v):
    """The elements of a std::vector of a number type as Python numbers, or None."""
    start, n, elem = _vector(v)
    fmt = _FORMATS.get((str(elem.unqualified()), elem.sizeof))
    if fmt is None:
        return None
    if n == 0:
        return []
    mem = gdb.selected_inferior().read_memory(int(start), n * elem.sizeof)
    return [float(x) for x in struct.unpack("<%d%s" % (n, fmt), bytes(mem))]


def _short(xs):
    return "[" + ", ".join("%.6g" % x for x in xs[:SHOWN]) + (", ..." if len(xs) > SHOWN else "") + "]"


def _held(v, member, field):
    """The node pointer v.member.field of a prob (its form), or None when v has no such member
    (another T's layout) or the pointer is null."""
    try:
        ptr = v[member][field]
    except gdb.error:
        return None
    return ptr if int(ptr) != 0 else None


def _gaussian(v):
    """The Gaussian form of a prob<double> (docs/language.md, "Parametric form"): its mean and
    sd when the runtime was built with debug information, else what it is; None when v is not
    one."""
    ptr = _held(v, "gauss_", "g_")  # detail::gaussian_ptr, an intrusive counted pointer (prob.hpp)
    if ptr is None:
        return None
    try:
        g = ptr.dereference()
        mean, var, n = float(g["mean"]), float(g["variance"]), int(g["n"])
        return "prob<double> gaussian: mean %r, sd %.6g (%d samples when read)" % (
            mean, math.sqrt(var), n)
    except gdb.error:
        return ("prob<double> gaussian (its mean and variance are in the runtime, built without "
                "debug information: print ces::mean(x) or build it with -g)")


def _mixture(v):
    """The Gaussian-mixture form of a prob<double> (docs/language.md §3.7, "Mixed states"): its
    mean, sd and component count when the runtime has debug information; None when v is not
    one."""
    ptr = _held(v, "mix_", "_M_ptr")  # detail::mixture_ptr, a std::shared_ptr
    if ptr is None:
        return None
    try:
        g = ptr.dereference()
        mean, var, n = float(g["mean"]), float(g["variance"]), int(g["n"])
        k = _vector(g["c"])[1]
        return "prob<double> mixture of %d Gaussians: mean %r, sd %.6g (%d samples when read)" % (
            k, mean, math.sqrt(var), n)
    except gdb.error:
        return ("prob<double> mixture (its components are in the runtime, built without debug "
                "information: print ces::mean(x) or build it with -g)")


def _gaussian_nd(v):
    """The Gaussian form of a prob<vector<double>> (docs/language.md §3.7, "Vectors"): its
    dimension and sample count when the runtime has debug information; None when v is not one."""
    ptr = _held(v, "gauss_", "_M_ptr")  # detail::gaussian_nd_ptr, a std::shared_ptr (prob.hpp)
    if ptr is None:
        return None
    try:
        g = ptr.dereference()
        return ("prob<vector<double>> gaussian of dimension %d (%d samples when read; print "
                "ces::mean(x) and ces::covariance(x) for its parameters)" % (int(g["d"]), int(g["n"])))
    except gdb.error:
        return ("prob<vector<double>> gaussian (its parameters are in the runtime, built without "
                "debug information: print ces::mean(x) or build it with -g)")


class ProbPrinter:
    """ces::prob<T>: its state, size, mean, sd, effective sample size, first samples/weights."""

    def __init__(self, val):
        self.val = val

    def to_string(self):
        v = self.val
        t = v.type.strip_typedefs().template_argument(0)
        gauss = _gaussian(v)
        if gauss is not None:
            return gauss
        mix = _mixture(v)
        if mix is not None:
            return mix
        gauss_nd = _gaussian_nd(v)
        if gauss_nd is not None:
            return gauss_nd
        exact = bool(v["exact_"])
        kind = "exact" if exact else "sampled"
        noun = "atoms" if exact else "samples"
        values = _numbers(v["values_"])
        weights = _numbers(v["weights_"]) or []
        n = _vector(v["values_"])[1]
        head = "prob<%s> %s: %d %s" % (t, kind, n, noun)
        if values is None:  # not a number type (e.g. std::vector<double>): the first samples
            start, n, _ = _vector(v["values_"])
            first = ", ".join(str((start + k).dereference()) for k in range(min(n, 2)))
            return head + ", first %s [%s%s]" % (noun, first, ", ..." if n > 2 else "")
        if n == 0:
            return head
        if weights:
            mean = 0.0
            for w, x in zip(weights, values):
                mean += w * x
        else:
            mean = 0.0
            for x in values:
                mean += x
            mean /= n
        var = 0.0
        for k, x in enumerate(values):
            w = weights[k] if weights else 1.0 / n
            var += w * (x - mean) * (x - mean)
        s = sum(weights)
        ess = (s * s / sum(w * w for w in weights)) if weights else float(n)
        return "%s, mean %r, sd %.6g, ESS %.6g, first %s %s, first weights %s" % (
            head, mean, math.sqrt(var), ess, noun, _short(values),
            _short(weights) if weights else "[uniform]")


def build():
    pp = gdb.printing.RegexpCollectionPrettyPrinter("ces")
    pp.add_printer("prob", r"^ces::prob<.*>$", ProbPrinter)
    return pp


gdb.printing.register_pretty_printer(gdb.current_objfile(), build(), replace=True)

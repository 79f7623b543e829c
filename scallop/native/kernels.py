"""Traced functions as native kernels: one LLVM module, compiled to object code, loaded.

Every kernel has one calling convention, ``void name(double t, double *y, void **inputs,
double *out)``: the traced function's arguments are (t, y, *inputs), ``inputs`` the
addresses of its input arrays (row-major, float64 or int64), and its outputs are written
one after another, as float64, into ``out``. A kernel is pure: it reads its arguments,
writes ``out`` and nothing else, and allocates nothing.

Object code is what is cached: loading it is a relocation of a few kilobytes (a few
milliseconds), where optimising the IR again takes most of a compile.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from llvmlite import ir

from .lower import F64, I8, I64, Emitter, Input, Load, Tensor, evaluate, ir_type

#: LLVM's optimisation level for the kernels (the O2 pipeline, with loop and SLP
#: vectorisation; O3 adds nothing measurable to straight-line code).
SPEED_LEVEL = 2


class Traced(NamedTuple):
    """A function traced for a kernel: its jaxpr and the sizes of its outputs."""

    name: str
    closed: object  #: jax ClosedJaxpr of (t, y, *inputs)
    out_sizes: tuple[int, ...]  #: elements of each output, in order

    @property
    def out_size(self) -> int:
        return int(sum(self.out_sizes))


def trace(name: str, fn: Callable, t, y, inputs: Sequence) -> Traced:
    """Trace ``fn(t, y, *inputs)`` (arrays of the example's shapes and dtypes)."""
    import jax

    closed = jax.make_jaxpr(fn)(t, y, *inputs)
    sizes = tuple(int(np.prod(v.aval.shape, dtype=int)) for v in closed.jaxpr.outvars)
    return Traced(name, closed, sizes)


def define(module: ir.Module, traced: Traced) -> set[str]:
    """Add ``traced`` to ``module`` as a kernel; returns the primitives it used."""
    ptr = F64.as_pointer()
    fnty = ir.FunctionType(ir.VoidType(), [F64, ptr, I8.as_pointer().as_pointer(), ptr])
    fn = ir.Function(module, fnty, name=traced.name)
    fn.attributes.add("nounwind")
    for arg in fn.args[1:]:
        arg.add_attribute("noalias")
    t_arg, y_arg, inputs_arg, out_arg = fn.args
    builder = ir.IRBuilder(fn.append_basic_block("entry"))
    em = Emitter(module, builder)
    jaxpr = traced.closed.jaxpr
    t_var, y_var, *input_vars = jaxpr.invars
    args = [Tensor(np.float64, _scalar_elems(t_arg)), _input(y_arg, y_var.aval)]
    for i, var in enumerate(input_vars):
        raw = builder.load(builder.gep(inputs_arg, [ir.Constant(I64, i)], inbounds=True))
        elem_t = ir_type(var.aval.dtype) if var.aval.dtype != np.bool_ else I8
        args.append(_input(builder.bitcast(raw, elem_t.as_pointer()), var.aval))
    outs = evaluate(em, jaxpr, traced.closed.consts, args)
    offset = 0
    for out in outs:
        for s in out.elems.reshape(-1):
            value = em.value(em.convert(s, out.dtype, np.float64), np.float64)
            builder.store(value, builder.gep(out_arg, [ir.Constant(I64, offset)], inbounds=True))
            offset += 1
    builder.ret_void()
    return em.used


def _scalar_elems(value) -> np.ndarray:
    elems = np.empty((), dtype=object)
    elems[()] = value
    return elems


def _input(pointer, aval) -> Tensor:
    source = Input(pointer, aval.dtype, aval.shape)
    elems = np.empty(tuple(aval.shape), dtype=object)
    flat = elems.reshape(-1)
    for i in range(flat.size):
        flat[i] = Load(source, i)
    return Tensor(aval.dtype, elems, source)


class Built(NamedTuple):
    """A compiled module: its object code and what it took."""

    object_code: bytes
    primitives: frozenset[str]  #: the primitives its kernels used
    instructions: int  #: LLVM instructions before optimisation
    lower_s: float  #: translating the jaxprs to IR [s]
    optimise_s: float  #: LLVM's optimisation and code generation [s]


def build(traced: Sequence[Traced]) -> Built:
    """Translate and compile ``traced`` into one module of object code."""
    start = time.perf_counter()
    module = ir.Module(name="scallop_native")
    module.triple = _binding().get_process_triple()
    used: set[str] = set()
    for t in traced:
        used |= define(module, t)
    text = str(module)
    lowered = time.perf_counter()
    obj = _optimise_and_emit(text)
    return Built(obj, frozenset(used), text.count("\n  %") + text.count("\n  store"),
                 lowered - start, time.perf_counter() - lowered)


def _binding():
    import llvmlite.binding as llvm

    if not getattr(_binding, "ready", False):
        llvm.initialize_native_target()
        llvm.initialize_native_asmprinter()
        _binding.ready = True
    return llvm


def _target_machine():
    llvm = _binding()
    target = llvm.Target.from_triple(llvm.get_process_triple())
    return target.create_target_machine(cpu=llvm.get_host_cpu_name(),
                                        features=llvm.get_host_cpu_features().flatten(),
                                        opt=SPEED_LEVEL, reloc="pic", codemodel="jitdefault")


def host_description() -> tuple[str, str]:
    """(CPU name, CPU features): object code is only valid on a matching host."""
    llvm = _binding()
    return llvm.get_host_cpu_name(), llvm.get_host_cpu_features().flatten()


def _optimise_and_emit(text: str) -> bytes:
    llvm = _binding()
    mod = llvm.parse_assembly(text)
    mod.verify()
    tm = _target_machine()
    pto = llvm.create_pipeline_tuning_options(speed_level=SPEED_LEVEL)
    pb = llvm.create_pass_builder(tm, pto)
    pb.getModulePassManager().run(mod, pb)
    return tm.emit_object(mod)


class Library:
    """Loaded object code: the kernels' addresses, valid while the library lives."""

    def __init__(self, object_code: bytes, names: Sequence[str]):
        llvm = _binding()
        tm = _target_machine()
        self._engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), tm)
        self._engine.add_object_file(llvm.ObjectFileRef.from_data(object_code))
        self._engine.finalize_object()
        self.addresses = {name: self._engine.get_function_address(name) for name in names}
        missing = [n for n, a in self.addresses.items() if not a]
        if missing:
            raise RuntimeError(f"native backend: kernels {missing} missing from the object code")

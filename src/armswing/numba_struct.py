"""A named structure's fields as one numba StructRef, for the calls of a control tick.

numba types every argument of a call from Python, each array of a tuple apart (about
0.1 us an array: the QP core's 50 arrays cost 5 us a tick), while a StructRef is typed as
one object whatever it holds (about 0.7 us). :func:`struct_mirror` defines, for a
``NamedTuple`` class, the StructRef type with the same field names, so compiled code reads
``s.field`` alike from either; a structure built once (a task table's buffers and
constants) is handed to every tick's call as one argument.

A StructRef's constructor is compiled on first use (about 0.5 s a type, in every process);
each mirror therefore comes with a cached maker, a compiled function in the mirror's module
that calls the constructor (``cache=True``), so that a process loads it from disk.
"""

from __future__ import annotations

from typing import Any

from numba.core import types
from numba.experimental import structref


def struct_mirror(named: type, namespace: dict[str, Any]) -> type[structref.StructRefProxy]:
    """Define the StructRef mirror of the ``NamedTuple`` class ``named`` in ``namespace``.

    Adds ``<Name>Type`` (the numba type) and ``<Name>Struct`` (the Python proxy, whose
    constructor takes the fields in order) to ``namespace`` (the calling module's
    ``globals()``: numba's cache pickles the type by its module and name) and returns the
    proxy class.
    """
    name = named.__name__
    module = namespace["__name__"]

    def preprocess_fields(self: types.StructRef, fields: Any) -> tuple:
        return tuple((field, types.unliteral(typ)) for field, typ in fields)

    type_class = type(
        f"{name}Type",
        (types.StructRef,),
        {"preprocess_fields": preprocess_fields, "__module__": module},
    )
    structref.register(type_class)
    proxy = type(
        f"{name}Struct",
        (structref.StructRefProxy,),
        {"__module__": module, "__doc__": f"{name}'s fields as a numba StructRef."},
    )
    structref.define_proxy(proxy, type_class, list(named._fields))  # type: ignore[attr-defined]
    namespace[type_class.__name__] = type_class
    namespace[proxy.__name__] = proxy
    return proxy

"""The binding's C declarations against include/*.h, mechanically.

Every NPGPE_API function of the headers has a ctypes prototype with the
header's C types, and every prototype names a header function; every public
enum has an IntEnum with the same enumerators and values. The header is read
with tests/abi/header_api.py ($NPGPE_HEADER_API), from $NPGPE_INCLUDE_DIR.
"""

import ctypes
import os
import sys
import unittest

sys.path.insert(0, os.environ['NPGPE_HEADER_API'])
import header_api  # noqa: E402

import npgpe  # noqa: E402
from npgpe import _lib  # noqa: E402

API = header_api.load(os.environ['NPGPE_INCLUDE_DIR'])

# (ctypes type, C types it passes). A list, not a dict: on LP64 c_size_t and
# c_uint64 are the same class (c_ulong), which then passes both.
_SCALARS = [
    (ctypes.c_int, {'int', 'enum'}),
    (ctypes.c_uint, {'unsigned int'}),
    (ctypes.c_double, {'double'}),
    (ctypes.c_size_t, {'size_t'}),
    (ctypes.c_uint64, {'uint64_t'}),
]


def _c_names(ct):
    names = set()
    for k, v in _SCALARS:
        if ct is k:
            names |= v
    return names


def matches(py, c):
    """Whether the ctypes type py passes the C type c (a header_api.CType)."""
    if py is None:
        return c.base == 'void' and c.depth == 0
    if c.kind == 'callback':  # a ctypes.CFUNCTYPE of the typedef's signature
        cb = API.callbacks[c.base]
        return (isinstance(py, type) and issubclass(py, ctypes._CFuncPtr) and
                matches(py._restype_, cb.ret) and len(py._argtypes_) == len(cb.params) and
                all(matches(a, p) for a, (p, _) in zip(py._argtypes_, cb.params)))
    if py is ctypes.c_char_p:
        return c.base == 'char' and c.depth == 1
    if py is ctypes.c_void_p:
        return c.depth == 1 and (c.kind == 'opaque' or c.base == 'void')
    if isinstance(py, type) and issubclass(py, ctypes._Pointer):
        if c.depth == 0:
            return False
        inner = py._type_
        if inner is ctypes.c_void_p:
            return c.depth == 2 and c.kind == 'opaque'
        return matches(inner, c.pointee())
    if c.depth != 0:
        return False
    kind = 'enum' if c.kind == 'enum' else c.base
    return kind in _c_names(py)


def camel(name):
    return ''.join(w.capitalize() for w in name[len('npgpe_'):].split('_'))


def member_prefix(names):
    prefix = os.path.commonprefix(names)
    return prefix[:prefix.rfind('_') + 1]


class PrototypesMatchTheHeader(unittest.TestCase):
    def test_every_header_function_has_a_prototype(self):
        missing = sorted(set(API.functions) - set(_lib.PROTOTYPES))
        self.assertEqual(missing, [], 'add these to PROTOTYPES in npgpe/_lib.py (and wrap them)')

    def test_every_prototype_names_a_header_function(self):
        stale = sorted(set(_lib.PROTOTYPES) - set(API.functions))
        self.assertEqual(stale, [], 'declared in the binding but in no public header')

    def test_argument_and_return_types_match(self):
        for name, (restype, argtypes) in sorted(_lib.PROTOTYPES.items()):
            f = API.functions.get(name)
            if f is None:
                continue
            with self.subTest(function=name):
                self.assertEqual(len(argtypes), len(f.params),
                                 '%s: %d ctypes arguments, header %s' % (name, len(argtypes), f))
                self.assertTrue(matches(restype, f.ret),
                                '%s returns %r, prototype says %r' % (name, f.ret, restype))
                for i, (py, (c, pname)) in enumerate(zip(argtypes, f.params)):
                    self.assertTrue(matches(py, c), '%s argument %d (%r %s): prototype says %r'
                                    % (name, i + 1, c, pname, py))

    def test_every_public_enum_has_an_intenum_with_the_same_values(self):
        for e in API.enums.values():
            with self.subTest(enum=e.name):
                cls = getattr(npgpe, camel(e.name), None)
                self.assertIsNotNone(cls, 'npgpe.%s for %s' % (camel(e.name), e.name))
                prefix = member_prefix([n for n, _ in e.enumerators])
                expected = {n[len(prefix):]: v for n, v in e.enumerators}
                self.assertEqual({m.name: m.value for m in cls}, expected)

    def test_step_flags_match_the_flag_macros(self):
        flags = {n[len('NPGPE_FLAG_'):]: v for n, v in API.defines.items()
                 if n.startswith('NPGPE_FLAG_')}
        self.assertEqual({m.name: m.value for m in npgpe.StepFlags}, flags)

    def test_trajectory_columns_match_the_macro(self):
        from npgpe import models
        self.assertEqual(models.TRAJECTORY_COLUMNS, API.defines['NPGPE_QUADROTOR_TRAJECTORY_COLUMNS'])

    def test_library_version_matches_the_header_macros(self):
        self.assertEqual(npgpe.library_version(),
                         (API.defines['NPGPE_VERSION_MAJOR'], API.defines['NPGPE_VERSION_MINOR'],
                          API.defines['NPGPE_VERSION_PATCH']))
        self.assertEqual(npgpe.version_string(), '%d.%d.%d' % npgpe.library_version())


if __name__ == '__main__':
    unittest.main()

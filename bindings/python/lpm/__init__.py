"""Python bindings of the lumped particle model library (ctypes, standard library only).

    import lpm
    with lpm.Scene({"lattice.nx": 64, "lattice.ny": 64, "lattice.dx": 0.01, "lattice.dy": 0.01,
                    "time.dt": 0.01, "particle.diameter": 1e-3, "particle.density": 2500,
                    "drag": "stokes"}) as scene, lpm.Simulation(scene) as sim:
        sim.add_particles(x, y, vx, vy)
        sim.step(10)
        count = sim.field("count")        # numpy array of shape (ny, nx) when NumPy is present

A scene with lattice.nz (and lattice.dz) is 3-D: add_particles(x, y, vx, vy, z=z, vz=vz) and
set_fluid_velocity(ux, uy, uz) then need the z components (the library refuses them in 2-D), and
fields are (nz, ny, nx) arrays.

Every failing call raises lpm.LpmError carrying the status and lpm_last_error()'s message; the
simulation or scene is unchanged after a failed call. With NumPy, float64 C-contiguous arrays
are passed to the library without a copy, and fields are written straight into the returned
array (or into `out=`). NumPy arrays of one value per cell are (ny, nx), x fastest (cell (i, j)
is element [j, i]), in 3-D (nz, ny, nx) (cell (i, j, k) is element [k, j, i]), or flat with ncells
values; any other shape, an (nx, ny) one included, is refused rather than read the wrong way round.

Over MPI (docs/mpi.md), with an mpi4py communicator, each rank makes the simulation of its own box
of the global lattice:

    from mpi4py import MPI
    sim = lpm.Simulation(scene, comm=MPI.COMM_WORLD, box=((0, j0), (nx, j1)))  # or box=None
    sim.box                      # ((x0, y0), (x1, y1)): cells x0 <= i < x1, y0 <= j < y1
    sim.set_fluid_velocity(u[sim.slices], v[sim.slices])   # this box's part of (ny, nx) arrays
    count = sim.field("count")   # (y1 - y0, x1 - x0), in 3-D (z1 - z0, y1 - y0, x1 - x0)

box=None on every rank asks for a balanced tiling. Creating, add_particles, step, get, save,
set_field("solid", ...) and close are collective (every rank calls them, in the same order);
field and set_fluid_velocity are this rank's own. save() returns the whole checkpoint on rank 0 (b"" elsewhere), and
Simulation.load(data, comm=, box=) / load_file(path, comm=, box=) restart one on any tiling (rank
0's data is read). Close such a simulation on every rank before MPI is finalized.

The shared library: the path in the LPM_LIBRARY environment variable when it is set (and nothing
else then); else the liblpm.so.0 installed with this package (`cmake --install` records its
directory in lpm/_install.py, relative to the package), else liblpm.so.0 by the system's loader.
The MPI library, loaded on the first comm=: the path in LPM_MPI_LIBRARY when it is set (and nothing
else then); else liblpm_mpi.so.0 in the directory liblpm came from, else by the system's loader.
"""

import array
import ctypes
import enum
import operator
import os

try:  # NumPy is optional
    import numpy as _np
except ImportError:  # pragma: no cover - exercised where NumPy is absent
    _np = None

__all__ = ["Scene", "Simulation", "LpmError", "Status", "version", "HAVE_NUMPY"]
HAVE_NUMPY = _np is not None


class Status(enum.IntEnum):
    OK = 0
    ERROR_NULL_ARGUMENT = 1
    ERROR_INVALID_VALUE = 2
    ERROR_UNKNOWN_NAME = 3
    ERROR_PARSE = 4
    ERROR_MISSING_PARAMETER = 5
    ERROR_INCOMPATIBLE = 6
    ERROR_UNSTABLE = 7
    ERROR_SIZE_MISMATCH = 8
    ERROR_OUTSIDE_LATTICE = 9
    ERROR_NUMERICAL = 10
    ERROR_IO = 11
    ERROR_OUT_OF_MEMORY = 12
    ERROR_CORRUPT = 13
    ERROR_VERSION = 14
    ERROR_UNSUPPORTED = 15
    ERROR_INTERNAL = 16


class LpmError(Exception):
    """A failed library call: `status` (a Status) and the library's `message`."""

    def __init__(self, status, message):
        try:
            self.status = Status(status)
        except ValueError:
            self.status = status
        self.message = message
        super().__init__("%s: %s" % (getattr(self.status, "name", status), message))


_SONAME = "liblpm.so.0"


def _library_candidates():
    """Where to look for the library, in order: the installed one beside this package, then the
    loader's own search (a bare name: RUNPATH, LD_LIBRARY_PATH, ld.so.cache, /lib, /usr/lib)."""
    candidates = []
    try:
        from . import _install  # written by `cmake --install`; absent in the source tree
    except ImportError:
        _install = None
    if _install is not None:
        directory = _install.LIBRARY_DIR
        if _install.RELATIVE_TO_PACKAGE:
            here = os.path.dirname(os.path.realpath(__file__))
            directory = os.path.normpath(os.path.join(here, directory))
        candidates.append(os.path.join(directory, _SONAME))
    candidates.append(_SONAME)
    return candidates


def _load_library():
    override = os.environ.get("LPM_LIBRARY")
    if override:
        try:
            return ctypes.CDLL(override)
        except OSError as error:
            raise OSError("lpm: cannot load the library named by LPM_LIBRARY=%s: %s" % (override, error)) from None
    failures = []
    for candidate in _library_candidates():
        try:
            return ctypes.CDLL(candidate)
        except OSError as error:
            reason = str(error)
            if reason.startswith(candidate + ": "):  # dlerror() names the file itself
                reason = reason[len(candidate) + 2:]
            where = candidate if os.path.isabs(candidate) else "%s (the loader's search path)" % candidate
            failures.append("  %s: %s" % (where, reason))
    raise OSError("lpm: cannot load the lumped library %s; tried:\n%s\n"
                  "Set LPM_LIBRARY to the library's path (e.g. <prefix>/lib/%s), or install it where "
                  "the loader finds it (then run ldconfig)." % (_SONAME, "\n".join(failures), _SONAME))


_lib = _load_library()
_double_p = ctypes.POINTER(ctypes.c_double)
_handle = ctypes.c_void_p
_size = ctypes.c_size_t
_long3 = ctypes.c_long * 3


def _declare(name, restype, *argtypes):
    function = getattr(_lib, name)
    function.restype = restype
    function.argtypes = list(argtypes)
    return function


_version_string = _declare("lpm_version_string", ctypes.c_char_p)
_last_error = _declare("lpm_last_error", ctypes.c_char_p)
_scene_create = _declare("lpm_scene_create", ctypes.c_int, ctypes.POINTER(_handle))
_scene_destroy = _declare("lpm_scene_destroy", None, _handle)
_scene_set = _declare("lpm_scene_set", ctypes.c_int, _handle, ctypes.c_char_p, ctypes.c_char_p)
_scene_set_real = _declare("lpm_scene_set_real", ctypes.c_int, _handle, ctypes.c_char_p, ctypes.c_double)
_scene_get = _declare("lpm_scene_get", ctypes.c_int, _handle, ctypes.c_char_p, ctypes.c_char_p, _size,
                      ctypes.POINTER(_size))
_scene_load = _declare("lpm_scene_load", ctypes.c_int, _handle, ctypes.c_char_p)
_sim_create = _declare("lpm_sim_create", ctypes.c_int, _handle, ctypes.POINTER(_handle))
_sim_destroy = _declare("lpm_sim_destroy", None, _handle)
_sim_add_particles = _declare("lpm_sim_add_particles", ctypes.c_int, _handle, _size, _double_p, _double_p,
                              _double_p, _double_p, _double_p, _double_p)
_sim_add_parcels = _declare("lpm_sim_add_parcels", ctypes.c_int, _handle, _size, _double_p, _double_p,
                            _double_p, _double_p, _double_p, _double_p, _double_p)
_sim_set_fluid_velocity = _declare("lpm_sim_set_fluid_velocity", ctypes.c_int, _handle, _size, _double_p,
                                   _double_p, _double_p)
_sim_set_field = _declare("lpm_sim_set_field", ctypes.c_int, _handle, ctypes.c_char_p, _size, _double_p)
_sim_step = _declare("lpm_sim_step", ctypes.c_int, _handle, ctypes.c_int)
_sim_get_field = _declare("lpm_sim_get_field", ctypes.c_int, _handle, ctypes.c_char_p, _size, _double_p)
_sim_get_real = _declare("lpm_sim_get_real", ctypes.c_int, _handle, ctypes.c_char_p, _double_p)
_sim_save = _declare("lpm_sim_save", ctypes.c_int, _handle, ctypes.c_void_p, _size, ctypes.POINTER(_size))
_sim_load = _declare("lpm_sim_load", ctypes.c_int, ctypes.c_void_p, _size, ctypes.POINTER(_handle))
_sim_save_file = _declare("lpm_sim_save_file", ctypes.c_int, _handle, ctypes.c_char_p)
_sim_load_file = _declare("lpm_sim_load_file", ctypes.c_int, ctypes.c_char_p, ctypes.POINTER(_handle))
_sim_get_box = _declare("lpm_sim_get_box", ctypes.c_int, _handle, _long3, _long3)

# --- liblpm_mpi (lpm/lpm_mpi.h), loaded on the first comm= -------------------------------------
_MPI_SONAME = "liblpm_mpi.so.0"
_mpi = None


class _Mpi:
    """liblpm_mpi's entry points. lpm_sim_create_mpi_f takes the communicator's Fortran handle (an
    MPI_Fint, a C int: mpi4py's comm.py2f()); the loads take a C MPI_Comm, read from the mpi4py
    object itself (its size says whether it is an int, as in MPICH, or a pointer, as in Open MPI)."""

    def __init__(self, library):
        self.library = library
        function = library.lpm_sim_create_mpi_f
        function.restype = ctypes.c_int
        function.argtypes = [_handle, ctypes.c_int, ctypes.POINTER(ctypes.c_long), ctypes.POINTER(ctypes.c_long),
                             ctypes.POINTER(_handle)]
        self.create_f = function
        self.comm_type = None

    def c_comm(self, comm):
        """The C MPI_Comm of an mpi4py communicator (and the loads declared for its type)."""
        from mpi4py import MPI
        if self.comm_type is None:
            self.comm_type = ctypes.c_int if MPI._sizeof(MPI.Comm) == ctypes.sizeof(ctypes.c_int) else ctypes.c_void_p
            long_p = ctypes.POINTER(ctypes.c_long)
            self.load = self.library.lpm_sim_load_mpi
            self.load.restype = ctypes.c_int
            self.load.argtypes = [ctypes.c_void_p, _size, self.comm_type, long_p, long_p, ctypes.POINTER(_handle)]
            self.load_file = self.library.lpm_sim_load_file_mpi
            self.load_file.restype = ctypes.c_int
            self.load_file.argtypes = [ctypes.c_char_p, self.comm_type, long_p, long_p, ctypes.POINTER(_handle)]
        return self.comm_type.from_address(MPI._addressof(comm))


def _mpi_library():
    """liblpm_mpi, loaded once: LPM_MPI_LIBRARY when set; else beside the liblpm in use, then the
    loader's search. It needs liblpm.so.0, which the loader finds already loaded (by its SONAME)."""
    global _mpi
    if _mpi is not None:
        return _mpi
    override = os.environ.get("LPM_MPI_LIBRARY")
    if override:
        candidates = [override]
    else:
        candidates = []
        if os.sep in _lib._name:
            candidates.append(os.path.join(os.path.dirname(_lib._name), _MPI_SONAME))
        candidates.append(_MPI_SONAME)
    failures = []
    for candidate in candidates:
        try:
            _mpi = _Mpi(ctypes.CDLL(candidate))
            return _mpi
        except (OSError, AttributeError) as error:
            failures.append("  %s: %s" % (candidate, error))
    raise OSError("lpm: comm= needs lumped's MPI library %s (built where CMake finds MPI), which could not be "
                  "loaded; tried:\n%s\nSet LPM_MPI_LIBRARY to its path, or use a build of lumped with MPI."
                  % (_MPI_SONAME, "\n".join(failures)))


def _box_arrays(box):
    """box=((x0, y0[, z0]), (x1, y1[, z1])) as C's lo and hi (2-D: the third entries 0 and 1), None
    for none (a balanced tiling where every rank gives none). A malformed box is passed on as one
    with hi < lo, which every rank then refuses: raising here, on this rank alone, would leave the
    other ranks waiting in the collective call. Returns (lo, hi, malformed)."""
    if box is None:
        return None, None, False
    try:
        lo, hi = box
        lo, hi = [operator.index(v) for v in lo], [operator.index(v) for v in hi]
        if len(lo) != len(hi) or len(lo) not in (2, 3):
            raise ValueError
    except (TypeError, ValueError):
        return _long3(1, 1, 1), _long3(0, 0, 0), True
    if len(lo) == 2:
        lo, hi = lo + [0], hi + [1]
    return _long3(*lo), _long3(*hi), False



def _check(status, method=None):
    """Raises LpmError for a failed call; with `method`, the message names that method instead of
    the C function behind it ('lpm_sim_add_parcels: x[3] ...' -> 'add_particles: x[3] ...')."""
    if status != 0:
        message = _last_error().decode("utf-8", "replace")
        if method is not None:
            function, colon, rest = message.partition(": ")
            message = "%s: %s" % (method, rest if colon and function.startswith("lpm_") else message)
        raise LpmError(status, message)


def _text(value):
    if not isinstance(value, str):
        raise TypeError("expected a str, got %r" % (value,))
    return value.encode("utf-8")


def version():
    """The version of the linked library, e.g. '0.1.0'."""
    return _version_string().decode()


class _Doubles:
    """A read-only view of a sequence as a C double array: zero-copy for float64 C-contiguous
    NumPy arrays (and array('d')), a copy otherwise. Keeps what it points to alive. With `cells`
    (a Simulation), a NumPy array must be flat or of the lattice's shape, (ny, nx) or (nz, ny, nx).
    With `optional`, None stays None (NULL): the library says whether that argument may be absent."""

    def __init__(self, values, name, cells=None, optional=False):
        self.keep = None
        if values is None and optional:
            self.length = None
            self.pointer = None
            return
        if _np is not None and isinstance(values, _np.ndarray):
            if cells is not None:
                cells._require_cell_shape(values, name)
            if values.dtype == _np.float64 and values.flags["C_CONTIGUOUS"]:
                self.keep = values  # zero-copy
            else:
                self.keep = _np.ascontiguousarray(values, dtype=_np.float64)
            self.length = self.keep.size
            self.pointer = self.keep.ctypes.data_as(_double_p)
            return
        if isinstance(values, array.array) and values.typecode == "d":
            self.keep = values
        else:
            try:
                self.keep = array.array("d", values)
            except TypeError:
                raise TypeError("%s must be a sequence of numbers" % name) from None
        self.length = len(self.keep)
        address, _ = self.keep.buffer_info()
        self.pointer = ctypes.cast(address, _double_p) if self.length else _double_p()


class _Handle:
    """Lifetime of a library object: close() (or the end of a with-block, or garbage collection)
    destroys it; using it afterwards raises ValueError."""

    _destroy = None  # the library's destroy function
    _what = "object"

    def close(self):
        if getattr(self, "_handle", None):
            type(self)._destroy(self._handle)
            self._handle = None

    def _require(self):
        if not getattr(self, "_handle", None):
            raise ValueError("the %s is closed" % self._what)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()


# The integer parameters, from the library's own table (lpm_scene_parameter_info, read once):
# Scene.get returns these as int, every other numeric parameter as float.
_integer_parameters_cache = []


def _integer_parameters():
    if not _integer_parameters_cache:
        _integer_parameters_cache.append(frozenset(p.name for p in parameters() if p.kind == "integer"))
    return _integer_parameters_cache[0]


class Scene(_Handle):
    """What to simulate: parameters by name (see docs/parameters.md)."""

    _destroy = staticmethod(_scene_destroy)
    _what = "scene"

    def __init__(self, parameters=None, **more):
        handle = _handle()
        _check(_scene_create(ctypes.byref(handle)))
        self._handle = handle
        try:
            for name, value in dict(parameters or {}, **more).items():
                self.set(name, value)
        except BaseException:
            self.close()
            raise

    def set(self, name, value):
        """Sets one parameter: text (e.g. 'stokes') or a number."""
        self._require()
        if isinstance(value, str):
            _check(_scene_set(self._handle, _text(name), _text(value)))
        elif isinstance(value, bool):
            _check(_scene_set(self._handle, _text(name), b"on" if value else b"off"))
        elif isinstance(value, (int, float)):
            _check(_scene_set_real(self._handle, _text(name), float(value)))
        else:
            raise TypeError("parameter %r: expected a str or a number, got %r" % (name, value))
        return self

    def get(self, name):
        """The parameter's value: a number for a numeric parameter (an int for an integer one such
        as lattice.nx, else a float), the text for a choice ('stokes', 'on'); None for a parameter
        that was never set and has no default."""
        self._require()
        buffer = ctypes.create_string_buffer(256)
        _check(_scene_get(self._handle, _text(name), buffer, len(buffer), None))
        text = buffer.value.decode()
        if not text:
            return None
        try:  # the library writes a number as %.17g, which float() reads back exactly
            value = float(text)
        except ValueError:  # a choice: its values are never numbers
            return text
        return int(value) if name in _integer_parameters() else value

    def load(self, path):
        """Applies a file of 'name = value' lines (all of them, or none)."""
        self._require()
        _check(_scene_load(self._handle, os.fsencode(path)))
        return self


class Simulation(_Handle):
    """The state of one lattice, created from a Scene (which is copied). With comm= (an mpi4py
    communicator) this rank's box of a distributed lattice: box=((x0, y0[, z0]), (x1, y1[, z1]))
    (cells x0 <= i < x1, ...; the boxes of all ranks tile the lattice), or None on every rank for
    a balanced tiling; `box` then holds it, and fields are the box's."""

    _destroy = staticmethod(_sim_destroy)
    _what = "simulation"

    def __init__(self, scene=None, *, comm=None, box=None, _handle_from=None):
        self._comm = comm
        if _handle_from is not None:
            self._handle = _handle_from
        else:
            if not isinstance(scene, Scene):
                raise TypeError("Simulation needs a Scene")
            if comm is None and box is not None:
                raise TypeError("box= is this rank's part of a distributed lattice: it needs comm=")
            scene._require()
            handle = _handle()
            if comm is None:
                _check(_sim_create(scene._handle, ctypes.byref(handle)))
            else:
                mpi = _mpi_library()
                lo, hi, malformed = _box_arrays(box)
                _check_box(mpi.create_f(scene._handle, comm.py2f(), lo, hi, ctypes.byref(handle)), box, malformed)
            self._handle = handle
        self.nx = int(self.get("nx"))
        self.ny = int(self.get("ny"))
        try:  # the scalar nz exists on a 3-D lattice only
            self.nz = int(self.get("nz"))
        except LpmError:
            self.nz = None
        self.dimension = 2 if self.nz is None else 3
        lo, hi = _long3(), _long3()
        _check(_sim_get_box(self._handle, lo, hi))
        self.box = (tuple(lo[: self.dimension]), tuple(hi[: self.dimension]))
        # this rank's cells of a global (ny, nx) or (nz, ny, nx) array: u[sim.slices]
        self.slices = tuple(slice(lo[a], hi[a]) for a in reversed(range(self.dimension)))
        self.shape = tuple(hi[a] - lo[a] for a in reversed(range(self.dimension)))
        self.ncells = 1
        for extent in self.shape:
            self.ncells *= extent

    def close(self):
        """Destroys the simulation; for one made with comm= this is collective, and after MPI is
        finalized the handle is only dropped (MPI can free nothing then)."""
        if getattr(self, "_handle", None) and getattr(self, "_comm", None) is not None:
            try:
                from mpi4py import MPI
                finalized = MPI.Is_finalized()
            except Exception:  # interpreter shutdown: nothing to free with
                finalized = True
            if finalized:
                self._handle = None
                return
        super().close()

    def _require_cell_shape(self, values, name):
        """A NumPy array of one value per cell is flat or (ny, nx), in 3-D (nz, ny, nx) (of this
        rank's box, with comm=): an (nx, ny) array would be read the wrong way round."""
        if values.ndim != 1 and values.shape != self.shape:
            axes = "(ny, nx)" if self.nz is None else "(nz, ny, nx)"
            if self._comm is not None:
                axes += " of this rank's box %s" % (self.box,)
            raise LpmError(Status.ERROR_SIZE_MISMATCH,
                           "%s: expected an array of shape %s = %s (x fastest, C order) or a flat one of %d values, "
                           "got shape %s" % (name, axes, self.shape, self.ncells, values.shape))

    # --- input ---------------------------------------------------------------------------
    def add_particles(self, x, y, vx, vy, weight=None, *, z=None, vz=None):
        """Bins particles at (x, y) with velocities (vx, vy) into lumps; with `weight`, parcel p
        stands for weight[p] > 0 real particles (lpm_sim_add_parcels). On a 3-D lattice z and vz
        are required (and refused on a 2-D one, by the library). Errors name add_particles."""
        self._require()
        named = [(x, "x"), (y, "y"), (z, "z"), (vx, "vx"), (vy, "vy"), (vz, "vz"), (weight, "weight")]
        arrays = dict((n, _Doubles(v, "add_particles: " + n, optional=n in ("z", "vz", "weight"))) for v, n in named)
        given = [n for _, n in named if arrays[n].length is not None]
        count = arrays["x"].length
        if any(arrays[n].length != count for n in given):
            raise LpmError(Status.ERROR_SIZE_MISMATCH, "add_particles: %s must have the same length, got %s"
                           % (", ".join(given), ", ".join(str(arrays[n].length) for n in given)))
        x_, y_, z_, vx_, vy_, vz_ = (arrays[n].pointer for n in ("x", "y", "z", "vx", "vy", "vz"))
        if weight is None:
            status = _sim_add_particles(self._handle, count, x_, y_, z_, vx_, vy_, vz_)
        else:
            status = _sim_add_parcels(self._handle, count, x_, y_, z_, vx_, vy_, vz_, arrays["weight"].pointer)
        _check(status, "add_particles")

    def set_fluid_velocity(self, ux, uy, uz=None):
        """The fluid velocity per cell (ncells values each, element i + nx*j (+ nx*ny*k); arrays of
        the lattice's shape, with comm= of this rank's box: sim.shape, e.g. u[sim.slices]). uz is
        required on a 3-D lattice and refused on a 2-D one."""
        self._require()
        names = ("ux", "uy", "uz")
        components = [_Doubles(v, "set_fluid_velocity: " + n, self, optional=n == "uz") for v, n in zip((ux, uy, uz), names)]
        given = [(n, c) for n, c in zip(names, components) if c.length is not None]
        if any(c.length != components[0].length for _, c in given):
            raise LpmError(Status.ERROR_SIZE_MISMATCH, "set_fluid_velocity: %s have %s values"
                           % (", ".join(n for n, _ in given), ", ".join(str(c.length) for _, c in given)))
        _check(_sim_set_fluid_velocity(self._handle, components[0].length, *(c.pointer for c in components)))

    def set_field(self, name, values):
        """A host-given field: 'solid', 'fluid_velocity_x', 'fluid_velocity_y' ('fluid_velocity_z'
        in 3-D)."""
        self._require()
        v = _Doubles(values, "set_field: %s" % name, self)
        _check(_sim_set_field(self._handle, _text(name), v.length, v.pointer))

    # --- stepping ------------------------------------------------------------------------
    def step(self, nsteps=1):
        """Advances nsteps; on failure the state is as before the call."""
        self._require()
        _check(_sim_step(self._handle, int(nsteps)))

    # --- output --------------------------------------------------------------------------
    def field(self, name, out=None):
        """A field: with NumPy an (ny, nx) float64 array ((nz, ny, nx) in 3-D; with comm= this
        rank's box, sim.shape) written by the library in place (or into `out`, a float64 C-contiguous array of that shape or ncells
        flat); else an array('d')."""
        self._require()
        if out is None:
            out = _np.empty(self.shape) if _np is not None else array.array("d", bytes(8 * self.ncells))
        if _np is not None and isinstance(out, _np.ndarray):
            if out.dtype != _np.float64 or not out.flags["C_CONTIGUOUS"] or not out.flags["WRITEABLE"]:
                raise TypeError("out must be a writeable, C-contiguous float64 array")
            self._require_cell_shape(out, "field: out")
            _check(_sim_get_field(self._handle, _text(name), out.size, out.ctypes.data_as(_double_p)))
            return out
        address, length = out.buffer_info()
        _check(_sim_get_field(self._handle, _text(name), length, ctypes.cast(address, _double_p)))
        return out

    def get(self, name):
        """A scalar: time, steps, particles, particles_out, kinetic_energy, ..."""
        self._require()
        value = ctypes.c_double()
        _check(_sim_get_real(self._handle, _text(name), ctypes.byref(value)))
        return value.value

    # --- checkpoints ---------------------------------------------------------------------
    def save(self):
        """The checkpoint (scene and whole state) as bytes. With comm=: collective, the whole
        checkpoint on rank 0 (the serial library's bytes for the same state), b"" elsewhere."""
        self._require()
        size = _size()
        _check(_sim_save(self._handle, None, 0, ctypes.byref(size)))
        buffer = ctypes.create_string_buffer(size.value)
        _check(_sim_save(self._handle, buffer, size.value, ctypes.byref(size)))
        return buffer.raw[: size.value]

    @classmethod
    def load(cls, data, *, comm=None, box=None):
        """A new simulation from checkpoint bytes; with comm= (and box=, as for Simulation) restarted
        on that communicator and tiling from rank 0's data (other ranks may pass None)."""
        handle = _handle()
        if comm is None:
            if box is not None:
                raise TypeError("box= needs comm=")
            data = bytes(data)
            _check(_sim_load(data, len(data), ctypes.byref(handle)))
        else:
            data = b"" if data is None else bytes(data)
            mpi = _mpi_library()
            c_comm = mpi.c_comm(comm)
            lo, hi, malformed = _box_arrays(box)
            _check_box(mpi.load(data or None, len(data), c_comm, lo, hi, ctypes.byref(handle)), box, malformed)
        return cls(_handle_from=handle, comm=comm)

    def save_file(self, path):
        self._require()
        _check(_sim_save_file(self._handle, os.fsencode(path)))

    @classmethod
    def load_file(cls, path, *, comm=None, box=None):
        """load() from a file; with comm= rank 0 reads it."""
        handle = _handle()
        if comm is None:
            if box is not None:
                raise TypeError("box= needs comm=")
            _check(_sim_load_file(os.fsencode(path), ctypes.byref(handle)))
        else:
            mpi = _mpi_library()
            c_comm = mpi.c_comm(comm)
            lo, hi, malformed = _box_arrays(box)
            _check_box(mpi.load_file(os.fsencode(path), c_comm, lo, hi, ctypes.byref(handle)), box, malformed)
        return cls(_handle_from=handle, comm=comm)


def _check_box(status, box, malformed):
    """_check, where this rank's box was malformed: its own error says what a box is."""
    if status != 0 and malformed:
        message = _last_error().decode("utf-8", "replace")
        raise LpmError(status, "box=%r on this rank: expected ((x0, y0[, z0]), (x1, y1[, z1])) of integers, "
                       "refused on every rank (%s)" % (box, message))
    _check(status)


# --- the parameters a scene knows (lpm_scene_parameter_count, lpm_scene_parameter_info) --------
import collections  # noqa: E402  (kept with the function that uses it)

_scene_parameter_count = _declare("lpm_scene_parameter_count", _size)
_char_pp = ctypes.POINTER(ctypes.c_char_p)
_scene_parameter_info = _declare("lpm_scene_parameter_info", ctypes.c_int, _size, _char_pp, _char_pp, _char_pp,
                                 _char_pp, _char_pp)

Parameter = collections.namedtuple("Parameter", "name kind default choices range description")
Parameter.__doc__ = """One scene parameter: `kind` is 'real', 'integer' or 'choice'; `default` its default as
the text Scene.get reads ('' when it has none); `choices` the allowed texts of a choice (default first,
() for a number); `range` a number's allowed range as text ('> 0', '[0, 1]', 'finite'; '' for a
choice); `description` its meaning and unit."""


def parameters():
    """Every scene parameter the library knows, in the order of docs/parameters.md, as Parameter
    tuples (name, kind, default, choices, range, description)."""
    listed = []
    for index in range(_scene_parameter_count()):
        texts = [ctypes.c_char_p() for _ in range(5)]
        _check(_scene_parameter_info(index, *(ctypes.byref(t) for t in texts)))
        name, kind, default, allowed, description = (t.value.decode() for t in texts)
        choices = tuple(allowed.split("|")) if kind == "choice" else ()
        listed.append(Parameter(name, kind, default, choices, "" if kind == "choice" else allowed, description))
    return listed


def print_parameters(file=None):
    """Prints every scene parameter, one a line (name, kind, default, allowed, meaning): what the
    example programs' --list-parameters shows."""
    import sys
    out = file if file is not None else sys.stdout
    print("%-34s %-8s %-20s %-28s %s" % ("parameter", "kind", "default", "allowed", "meaning"), file=out)
    for p in parameters():
        allowed = "|".join(p.choices) if p.kind == "choice" else p.range
        print("%-34s %-8s %-20s %-28s %s" % (p.name, p.kind, p.default or "-", allowed, p.description), file=out)


__all__ += ["Parameter", "parameters", "print_parameters"]

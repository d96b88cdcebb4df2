"""lpm.Simulation(scene, comm=, box=) under MPI (ctest python_mpi_np2: `mpirun -np 2 python3 -m
mpi4py mpi_simulation.py`; not a test_*.py, so the serial unittest run leaves it alone).

Every rank steps the serial Simulation and its box of the distributed one side by side and
compares, byte for byte, every field of its box with the serial run's same cells (sim.slices) and
every scalar, on a 2-D scene with uneven slabs along x given as box=, with the balanced tiling
(box=None, whose boxes must tile the lattice) and with an empty box, and on a 3-D scene (fields of shape
(nz_box, ny_box, nx_box)). Checkpoints: save() on all ranks gives rank 0 the serial bytes, and
Simulation.load(comm=, box=) and load_file(comm=) restart them on another tiling and step on to
the serial bits. A malformed box on one rank is refused on every rank (nobody waits). Each rank
counts its failures; the exit status is 1 on every rank when any rank had one (`-m mpi4py` aborts
the job on an uncaught exception, so a failure cannot hang it).
"""
import os
import sys
import tempfile

import numpy as np
from mpi4py import MPI

import lpm

comm = MPI.COMM_WORLD
rank, ranks = comm.Get_rank(), comm.Get_size()
failures = []

FIELDS_2D = ["count", "velocity_x", "velocity_y", "volume_fraction", "kinetic_energy", "sigma_x", "fluid_force_x"]
FIELDS_3D = FIELDS_2D + ["velocity_z", "sigma_z"]
SCALARS_2D = ["time", "steps", "particles", "particles_out", "kinetic_energy", "momentum_x", "momentum_y",
              "drag_work_total", "collision_work_total"]
SCALARS_3D = SCALARS_2D + ["momentum_z"]


def fail(what):
    failures.append(what)
    print("mpi_simulation: rank %d: FAILED: %s" % (rank, what), flush=True)


def scene_of(dimension):
    parameters = {"lattice.nx": 12, "lattice.ny": 9, "lattice.dx": 0.01, "lattice.dy": 0.01, "time.dt": 2e-3,
                  "particle.diameter": 1e-4, "particle.density": 2500, "drag": "stokes", "collisions": "on",
                  "gravity": "on", "boundary.ylo": "wall", "boundary.xlo": "periodic", "boundary.xhi": "periodic"}
    if dimension == 3:
        parameters.update({"lattice.nx": 6, "lattice.ny": 5, "lattice.nz": 4, "lattice.dz": 0.01,
                           "boundary.ylo": "open", "boundary.zlo": "wall"})
    return lpm.Scene(parameters)


def particles(dimension, owner, count=300):
    """The particles of rank `owner` (all of them, in rank order, for None): p % ranks == owner."""
    p = np.arange(count, dtype=np.float64)
    owners = np.arange(count) % ranks
    order = np.argsort(owners, kind="stable")  # rank order: the serial run gets the concatenation
    if owner is not None:
        order = order[owners[order] == owner]
    p = p[order]
    frac = lambda a: a - np.floor(a)  # noqa: E731
    x = 0.12 * frac(0.6180339887498949 * p)
    y = 0.02 + 0.06 * frac(0.7548776662466927 * p)
    vx = 0.2 * (frac(0.5698402909980532 * p) - 0.5)
    vy = 0.2 * (frac(0.3819660112501051 * p) - 0.5)
    if dimension == 2:
        return (x, y, vx, vy), {}
    x, y = 0.06 * frac(0.6180339887498949 * p), 0.05 * frac(0.7548776662466927 * p)
    z = 0.005 + 0.03 * frac(0.2451223337533073 * p)
    vz = 0.2 * (frac(0.1458980337503155 * p) - 0.5)
    return (x, y, vx, vy), {"z": z, "vz": vz}


def flow(sim, step):
    """A cellular flow over the whole lattice at this step: (ny, nx) or (nz, ny, nx) arrays."""
    shape = (sim.ny, sim.nx) if sim.dimension == 2 else (sim.nz, sim.ny, sim.nx)
    grid = np.meshgrid(*[(np.arange(n) + 0.5) / n for n in shape], indexing="ij")
    a = 0.05 * (1 + 0.1 * step)
    if sim.dimension == 2:
        y, x = grid
        return [a * np.sin(2 * np.pi * x) * np.cos(np.pi * y), -2 * a * np.cos(2 * np.pi * x) * np.sin(np.pi * y)]
    z, y, x = grid
    return [a * np.sin(2 * np.pi * x) * np.cos(2 * np.pi * y), -a * np.cos(2 * np.pi * x) * np.sin(2 * np.pi * y),
            a * np.sin(np.pi * z) * np.cos(2 * np.pi * x)]


def step_both(serial, sim, nsteps):
    for step in range(nsteps):
        u = flow(serial, step)
        serial.set_fluid_velocity(*u)
        sim.set_fluid_velocity(*[np.ascontiguousarray(c[sim.slices]) for c in u])  # this box's part
        serial.step()
        sim.step()


def compare(serial, sim, what):
    fields, scalars = (FIELDS_2D, SCALARS_2D) if sim.dimension == 2 else (FIELDS_3D, SCALARS_3D)
    expected_shape = tuple(h - l for l, h in zip(*sim.box))[::-1]
    if sim.shape != expected_shape:
        fail("%s: sim.shape %s is not the box's %s" % (what, sim.shape, expected_shape))
    for name in fields:
        mine, whole = sim.field(name), serial.field(name)
        if mine.shape != sim.shape:
            fail("%s: field %s has shape %s, not the box's %s" % (what, name, mine.shape, sim.shape))
        elif mine.tobytes() != np.ascontiguousarray(whole[sim.slices]).tobytes():
            fail("%s: field %s differs from the serial run's cells" % (what, name))
    for name in scalars:
        a, b = serial.get(name), sim.get(name)
        if np.float64(a).tobytes() != np.float64(b).tobytes():
            fail("%s: scalar %s = %r, serial %r" % (what, name, b, a))
    if serial.get("particles") < 250:
        fail("%s: particles were lost, the scene proves little" % what)


def tiles(sim, what):
    """The boxes of all ranks cover the lattice once."""
    cover = np.zeros((sim.nz or 1, sim.ny, sim.nx), dtype=int)
    for lo, hi in comm.allgather(sim.box):
        lo, hi = tuple(lo) + (0,) * (3 - len(lo)), tuple(hi) + (1,) * (3 - len(hi))
        cover[lo[2]:hi[2], lo[1]:hi[1], lo[0]:hi[0]] += 1
    if not (cover == 1).all():
        fail("%s: the boxes %s do not tile the lattice" % (what, comm.allgather(sim.box)))


def run(dimension, box, restart_box):
    what = "%d-D, box=%s" % (dimension, box)
    with scene_of(dimension) as scene, lpm.Simulation(scene) as serial, \
            lpm.Simulation(scene, comm=comm, box=box) as sim:
        if box is not None and sim.box != tuple(map(tuple, box)):
            fail("%s: sim.box is %s" % (what, sim.box))
        tiles(sim, what)
        args, more = particles(dimension, None)
        serial.add_particles(*args, **more)
        args, more = particles(dimension, rank)
        sim.add_particles(*args, **more)
        step_both(serial, sim, 5)
        compare(serial, sim, what)

        # checkpoints: rank 0 holds the serial bytes; restarted on another tiling from memory ...
        data, expected = sim.save(), serial.save()
        if rank == 0 and data != expected:
            fail("%s: the checkpoint differs from the serial one (%d bytes, serial %d)" % (what, len(data),
                                                                                          len(expected)))
        if rank != 0 and data != b"":
            fail("%s: rank %d got %d checkpoint bytes" % (what, rank, len(data)))
        with lpm.Simulation.load(data if rank == 0 else None, comm=comm, box=restart_box) as restarted:
            tiles(restarted, what + ", restarted")
            step_both(serial, restarted, 3)
            compare(serial, restarted, what + ", restarted from memory on box=%s" % (restart_box,))
        # ... and from a serial checkpoint file, on the balanced tiling
        directory = comm.bcast(tempfile.mkdtemp() if rank == 0 else None)
        path = os.path.join(directory, "serial.lpmc")
        if rank == 0:
            serial.save_file(path)
        comm.Barrier()
        with lpm.Simulation.load_file(path, comm=comm) as restarted:
            step_both(serial, restarted, 2)
            compare(serial, restarted, what + ", restarted from a serial file")
        comm.Barrier()
        if rank == 0:
            os.remove(path)
            os.rmdir(directory)


def refusals():
    """A malformed box on the last rank: LpmError on every rank, the last one saying what a box is."""
    with scene_of(2) as scene:
        nx, ny = 12, 9
        good = ((0, rank * ny // ranks), (nx, (rank + 1) * ny // ranks))
        box = ((0, 0, 0, 0), (1, 1, 1, 1)) if rank == ranks - 1 else good
        try:
            lpm.Simulation(scene, comm=comm, box=box).close()
            fail("a four-entry box on the last rank was accepted")
        except lpm.LpmError as error:
            if error.status != lpm.Status.ERROR_INVALID_VALUE:
                fail("a malformed box: status %s" % error.status)
            if rank == ranks - 1 and "expected ((x0, y0[, z0]), (x1, y1[, z1]))" not in error.message:
                fail("a malformed box: message %r" % error.message)
        try:
            lpm.Simulation(scene, box=good)
            fail("box= without comm= was accepted")
        except TypeError:
            pass


nx = 12
split = 5 if ranks == 2 else None  # uneven slabs along x on 2 ranks, else the balanced tiling
slabs = None if split is None else [((0, 0), (split, 9)), ((split, 0), (nx, 9))][rank]
rows = ((0, rank * 9 // ranks), (nx, (rank + 1) * 9 // ranks))
run(2, slabs, rows)
run(2, None, slabs)
if ranks == 2:  # an empty box on rank 0 (fields of shape (9, 0)), restarted on the slabs
    run(2, [((0, 0), (0, 9)), ((0, 0), (nx, 9))][rank], slabs)
run(3, None, ((0, 0, rank * 4 // ranks), (6, 5, (rank + 1) * 4 // ranks)))
refusals()

total = comm.allreduce(len(failures))
if rank == 0:
    print("mpi_simulation: %d ranks, %d failures" % (ranks, total), flush=True)
sys.exit(1 if total else 0)

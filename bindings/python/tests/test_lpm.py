"""Tests of the Python bindings (standard unittest; run by ctest with LPM_LIBRARY set)."""
import array
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import lpm

try:
    import numpy as np
except ImportError:  # the bindings work without NumPy; some tests need it
    np = None

# The parameter table, the library's source of truth (absent where only the package is installed).
PARAMETERS_CPP = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "src", "scene",
                              "parameters.cpp")

BASE = {"lattice.nx": 12, "lattice.ny": 8, "lattice.dx": 0.1, "lattice.dy": 0.1, "time.dt": 0.05,
        "particle.diameter": 1e-3, "particle.density": 2500}


def cloud(count=200):
    x = [0.05 + 1.1 * ((p * 0.6180339887498949) % 1.0) for p in range(count)]
    y = [0.05 + 0.7 * ((p * 0.7548776662466927) % 1.0) for p in range(count)]
    vx = [0.2 * (((p * 0.5698402909980532) % 1.0) - 0.5) for p in range(count)]
    vy = [0.2 * (((p * 0.3819660112501051) % 1.0) - 0.5) for p in range(count)]
    return x, y, vx, vy


class SceneTest(unittest.TestCase):
    def test_version(self):
        self.assertRegex(lpm.version(), r"^\d+\.\d+\.\d+$")

    def test_set_and_get(self):
        with lpm.Scene(BASE, drag="stokes") as scene:
            self.assertEqual(scene.get("drag"), "stokes")
            self.assertEqual(scene.get("lattice.nx"), 12)
            self.assertEqual(scene.get("fluid.density"), 1000.0)
            scene.set("gravity", True)
            self.assertEqual(scene.get("gravity"), "on")

    def test_refusals_carry_status_and_message(self):
        with lpm.Scene(BASE) as scene:
            with self.assertRaises(lpm.LpmError) as caught:
                scene.set("time.dt", -1.0)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_INVALID_VALUE)
            self.assertIn("time.dt", caught.exception.message)
            with self.assertRaises(lpm.LpmError) as caught:
                scene.set("lattice.nw", 3)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_UNKNOWN_NAME)
            self.assertEqual(scene.get("time.dt"), 0.05)  # unchanged
            with self.assertRaises(TypeError):
                scene.set("time.dt", [1])

    def test_get_gives_numbers_for_numeric_parameters(self):
        with lpm.Scene(BASE, drag="stokes") as scene:
            for name, expected in [("gravity.y", -9.81), ("time.dt", 0.05), ("fluid.density", 1000.0),
                                   ("collision.restitution", 0.8), ("lattice.dx", 0.1)]:
                value = scene.get(name)
                self.assertIs(type(value), float, name)
                self.assertEqual(value, expected, name)  # exactly: %.17g reads back as the same double
            for name, expected in [("lattice.nx", 12), ("lattice.ny", 8), ("threads", 0), ("seed", 0)]:
                value = scene.get(name)
                self.assertIs(type(value), int, name)
                self.assertEqual(value, expected, name)
            scene.set("seed", 2 ** 53)
            self.assertEqual(scene.get("seed"), 2 ** 53)
            for name, expected in [("drag", "stokes"), ("gravity", "off"), ("collision.radial", "g0_a"),
                                   ("boundary.xlo", "open")]:
                self.assertEqual(scene.get(name), expected, name)
            self.assertIsNone(scene.get("drag.tau"))  # never set, no default

    @unittest.skipUnless(os.path.exists(PARAMETERS_CPP), "the library's source is not here")
    def test_get_kind_matches_the_parameter_table(self):
        with open(PARAMETERS_CPP) as f:
            table = f.read()
        kinds = dict((name, kind) for kind, name in re.findall(r'\b(real|integer|choice)\("([a-z_.0-9]+)"', table))
        self.assertGreater(len(kinds), 30)
        # choice values are never numbers: that is how get tells the kinds apart
        for values in re.findall(r"\{([^{}]*)\}", table):
            for value in re.findall(r'"([^"]*)"', values):
                with self.assertRaises(ValueError, msg=value):
                    float(value)
        with lpm.Scene(BASE, **{"lattice.nz": 2}) as scene:  # lattice.nz has no default
            for name, kind in kinds.items():
                value = scene.get(name)
                if kind == "integer":
                    self.assertIs(type(value), int, name)
                elif kind == "real":
                    self.assertIn(type(value), (float, type(None)), name)
                else:
                    self.assertIs(type(value), str, name)

    def test_load_file(self):
        with tempfile.NamedTemporaryFile("w", suffix=".scene", delete=False) as f:
            f.write("# a scene\ndrag = schiller-naumann\n")
        try:
            with lpm.Scene(BASE) as scene:
                scene.load(f.name)
                self.assertEqual(scene.get("drag"), "schiller-naumann")
        finally:
            os.unlink(f.name)

    def test_closed_scene(self):
        scene = lpm.Scene(BASE)
        scene.close()
        with self.assertRaises(ValueError):
            scene.set("drag", "stokes")


class SimulationTest(unittest.TestCase):
    def make(self, **more):
        with lpm.Scene(dict(BASE, **more)) as scene:
            return lpm.Simulation(scene)

    def test_step_and_read(self):
        with self.make(drag="stokes", gravity="on") as sim:
            self.assertEqual((sim.nx, sim.ny, sim.ncells), (12, 8, 96))
            sim.add_particles(*cloud())
            self.assertAlmostEqual(sim.get("particles"), 200, places=9)
            sim.step(5)
            self.assertEqual(sim.get("steps"), 5)
            count = sim.field("count")
            self.assertAlmostEqual(sum(count.ravel() if np is not None else count), sim.get("particles"), places=9)

    def test_memory_scalars_and_refusal(self):
        with self.make(**{"memory.limit": 1 << 30}) as sim:
            self.assertEqual(sim.get("memory_limit"), 1 << 30)
            empty = sim.get("memory_bound")
            sim.add_particles(*cloud())
            self.assertGreater(sim.get("memory_bound"), empty)
        with self.assertRaises(lpm.LpmError) as caught:
            self.make(**{"memory.limit": 1024})
        self.assertEqual(caught.exception.status, lpm.Status.ERROR_OUT_OF_MEMORY)
        self.assertIn("memory.limit", caught.exception.message)

    def test_failed_call_changes_nothing(self):
        with self.make() as sim:
            sim.add_particles(*cloud())
            before = bytes(sim.field("count"))
            x, y, vx, vy = cloud(10)
            x[9] = 99.0  # outside: the whole call fails
            with self.assertRaises(lpm.LpmError) as caught:
                sim.add_particles(x, y, vx, vy)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_OUTSIDE_LATTICE)
            self.assertTrue(caught.exception.message.startswith("add_particles: "), caught.exception.message)
            self.assertNotIn("lpm_sim_add_parcels", caught.exception.message)
            self.assertEqual(bytes(sim.field("count")), before)
            with self.assertRaises(lpm.LpmError) as caught:
                sim.field("no_such_field")
            self.assertIn("no_such_field", str(caught.exception))
            with self.assertRaises(lpm.LpmError) as caught:
                sim.add_particles([0.1], [0.1, 0.2], [0.0], [0.0])
            self.assertTrue(caught.exception.message.startswith("add_particles: "), caught.exception.message)
            with self.assertRaises(TypeError) as caught:
                sim.add_particles(["a"], [0.1], [0.0], [0.0])
            self.assertIn("add_particles", str(caught.exception))

    def test_weighted_parcels(self):
        with self.make() as sim:
            x, y, vx, vy = cloud(3)
            sim.add_particles(x, y, vx, vy, weight=[1e-12, 2.5, 1e12])
            self.assertAlmostEqual(sim.get("particles_added") / (1e12 + 2.5 + 1e-12), 1.0, places=14)
            with self.assertRaises(lpm.LpmError) as caught:
                sim.add_particles(x, y, vx, vy, weight=[1.0, -1.0, 1.0])
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_INVALID_VALUE)
            self.assertIn("weight", caught.exception.message)
            self.assertTrue(caught.exception.message.startswith("add_particles: "), caught.exception.message)
            self.assertNotIn("parcels", caught.exception.message)

    def test_without_numpy_types(self):
        with self.make() as sim:
            x, y, vx, vy = (array.array("d", v) for v in cloud())
            sim.add_particles(x, y, vx, vy)
            out = array.array("d", bytes(8 * sim.ncells))
            self.assertIs(sim.field("count", out=out), out)
            self.assertAlmostEqual(sum(out), 200, places=9)

    @unittest.skipIf(np is None, "NumPy is not installed")
    def test_numpy_zero_copy(self):
        with self.make(drag="stokes") as sim:
            x, y, vx, vy = (np.array(v) for v in cloud())
            sim.add_particles(x, y, vx, vy)
            u = np.full((sim.ny, sim.nx), 0.1)
            sim.set_fluid_velocity(u, np.zeros_like(u))
            sim.step(3)
            out = np.zeros((sim.ny, sim.nx))
            result = sim.field("velocity_x", out=out)
            self.assertIs(result, out)  # written in place
            self.assertTrue(np.any(out != 0))
            self.assertEqual(sim.field("fluid_velocity_x")[3, 5], 0.1)
            # a strided input is copied, not refused
            wide = np.zeros((sim.ny, 2 * sim.nx))
            sim.set_field("fluid_velocity_y", wide[:, ::2])
            with self.assertRaises(TypeError):
                sim.field("count", out=np.zeros((sim.ny, sim.nx), dtype=np.float32))

    @unittest.skipIf(np is None, "NumPy is not installed")
    def test_numpy_cell_arrays_of_the_wrong_shape_refused(self):
        with self.make(drag="stokes") as sim:  # 12 x 8: arrays are (ny, nx) = (8, 12)
            sim.add_particles(*cloud())
            before = bytes(sim.field("fluid_velocity_x"))
            transposed = np.full((sim.nx, sim.ny), 0.1)  # (12, 8): as many values, the wrong way round
            for call in (lambda: sim.set_fluid_velocity(transposed, np.zeros((sim.ny, sim.nx))),
                         lambda: sim.set_fluid_velocity(np.zeros((sim.ny, sim.nx)), transposed),
                         lambda: sim.set_field("fluid_velocity_x", transposed),
                         lambda: sim.set_field("fluid_velocity_x", np.zeros((1, sim.ny, sim.nx))),
                         lambda: sim.field("count", out=np.zeros((sim.nx, sim.ny)))):
                with self.assertRaises(lpm.LpmError) as caught:
                    call()
                self.assertEqual(caught.exception.status, lpm.Status.ERROR_SIZE_MISMATCH)
                self.assertIn("(8, 12)", caught.exception.message)
                self.assertIn("(ny, nx)", caught.exception.message)
            self.assertEqual(bytes(sim.field("fluid_velocity_x")), before)
            # flat arrays of nx*ny values, (ny, nx) arrays in any memory order, are read as meant
            sim.set_field("fluid_velocity_x", np.full(sim.ncells, 0.2))
            self.assertEqual(sim.field("fluid_velocity_x")[7, 11], 0.2)
            u = np.asfortranarray(np.arange(sim.ncells, dtype=float).reshape(sim.ny, sim.nx))
            sim.set_fluid_velocity(u, np.zeros((sim.ny, sim.nx)))
            self.assertEqual(sim.field("fluid_velocity_x")[2, 5], 2 * sim.nx + 5)
            flat = np.zeros(sim.ncells)
            self.assertIs(sim.field("count", out=flat), flat)

    def test_checkpoint_round_trip(self):
        with self.make(collisions="on") as sim:
            sim.add_particles(*cloud())
            sim.step(2)
            data = sim.save()
            with lpm.Simulation.load(data) as copy:
                sim.step(3)
                copy.step(3)
                self.assertEqual(bytes(copy.field("count")), bytes(sim.field("count")))
            with self.assertRaises(lpm.LpmError) as caught:
                lpm.Simulation.load(data[:-1])
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_CORRUPT)

    def test_unstable_scene_refused(self):
        with lpm.Scene(dict(BASE, drag="stokes", integrator="euler", **{"time.dt": 100.0})) as scene:
            with self.assertRaises(lpm.LpmError) as caught:
                lpm.Simulation(scene)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_UNSTABLE)
            self.assertIn("unstable", caught.exception.message)


BASE_3D = dict(BASE, **{"lattice.nz": 5, "lattice.dz": 0.1})  # 12 x 8 x 5 cells: arrays are (5, 8, 12)


def cloud_3d(count=200):
    x, y, vx, vy = cloud(count)
    z = [0.05 + 0.4 * ((p * 0.4142135623730950) % 1.0) for p in range(count)]
    vz = [0.2 * (((p * 0.2360679774997897) % 1.0) - 0.5) for p in range(count)]
    return x, y, z, vx, vy, vz


class ThreeDTest(unittest.TestCase):
    def make(self, base=BASE_3D, **more):
        with lpm.Scene(dict(base, **more)) as scene:
            return lpm.Simulation(scene)

    def test_lattice_shape(self):
        with self.make() as sim:
            self.assertEqual((sim.nx, sim.ny, sim.nz, sim.ncells, sim.dimension), (12, 8, 5, 480, 3))
            self.assertEqual(sim.shape, (5, 8, 12))
        with self.make(BASE) as flat:
            self.assertEqual((flat.nz, flat.dimension, flat.shape, flat.ncells), (None, 2, (8, 12), 96))

    def test_particle_lands_in_its_cell(self):
        with self.make() as sim:
            sim.add_particles([0.15], [0.25], [0.0], [0.0], z=[0.35], vz=[0.0])  # cell (1, 2, 3)
            count = sim.field("count")
            flat = count.ravel() if np is not None else count
            self.assertEqual(flat[1 + 12 * (2 + 8 * 3)], 1.0)
            self.assertEqual(sum(flat), 1.0)
            if np is not None:
                self.assertEqual(count.shape, (5, 8, 12))
                self.assertEqual(count[3, 2, 1], 1.0)

    def test_z_components_required_in_3d_refused_in_2d(self):
        x, y, z, vx, vy, vz = cloud_3d(3)
        with self.make() as sim:
            for call, missing in ((lambda: sim.add_particles(x, y, vx, vy), "z"),
                                  (lambda: sim.add_particles(x, y, vx, vy, z=z), "vz"),
                                  (lambda: sim.add_particles(x, y, vx, vy, weight=[1.0] * 3, vz=vz), "z")):
                with self.assertRaises(lpm.LpmError) as caught:
                    call()
                self.assertEqual(caught.exception.status, lpm.Status.ERROR_NULL_ARGUMENT)
                self.assertTrue(caught.exception.message.startswith("add_particles: "), caught.exception.message)
                self.assertIn(missing, caught.exception.message)
            with self.assertRaises(lpm.LpmError) as caught:
                sim.set_fluid_velocity([0.0] * 480, [0.0] * 480)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_NULL_ARGUMENT)
            self.assertIn("uz", caught.exception.message)
            with self.assertRaises(lpm.LpmError) as caught:
                sim.add_particles(x, y, vx, vy, z=z, vz=vz[:2])
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_SIZE_MISMATCH)
            self.assertIn("x, y, z, vx, vy, vz", caught.exception.message)
            self.assertEqual(sim.get("particles_added"), 0)
        with self.make(BASE) as flat:
            with self.assertRaises(lpm.LpmError) as caught:
                flat.add_particles(x, y, vx, vy, z=z, vz=vz)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_INVALID_VALUE)
            self.assertIn("must be NULL on a 2-D lattice", caught.exception.message)
            with self.assertRaises(lpm.LpmError) as caught:
                flat.set_fluid_velocity([0.0] * 96, [0.0] * 96, [0.0] * 96)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_INVALID_VALUE)
            self.assertEqual(flat.get("particles_added"), 0)

    def test_settling_weights_and_checkpoint(self):
        with self.make(drag="stokes", gravity="on", **{"boundary.zlo": "wall"}) as sim:
            x, y, z, vx, vy, vz = cloud_3d()
            sim.add_particles(x, y, vx, vy, weight=[2.0] * len(x), z=z, vz=vz)
            self.assertAlmostEqual(sim.get("particles"), 400, places=9)
            sim.set_fluid_velocity([0.0] * 480, [0.0] * 480, [0.01] * 480)
            sim.step(4)
            self.assertLess(sim.get("momentum_z"), 0)  # gravity is (0, 0, -9.81) in 3-D
            with lpm.Simulation.load(sim.save()) as copy:
                self.assertEqual(copy.shape, (5, 8, 12))
                sim.step(3)
                copy.step(3)
                for name in ("count", "velocity_z", "offset_z", "fluid_velocity_z"):
                    self.assertEqual(bytes(copy.field(name)), bytes(sim.field(name)), name)

    @unittest.skipIf(np is None, "NumPy is not installed")
    def test_numpy_arrays_are_nz_ny_nx(self):
        with self.make(drag="stokes") as sim:
            k, j, i = np.meshgrid(np.arange(5), np.arange(8), np.arange(12), indexing="ij")
            ux, uy, uz = 0.01 * i, 0.01 * j, 0.01 * k + 0.001 * i
            self.assertIs(lpm._Doubles(uz, "uz", sim).keep, uz)  # float64, C order: not copied
            sim.set_fluid_velocity(ux, uy, uz)
            self.assertTrue(np.array_equal(sim.field("fluid_velocity_z"), uz))
            self.assertEqual(sim.field("fluid_velocity_z")[4, 7, 11], 0.01 * 4 + 0.001 * 11)
            out = np.zeros(sim.shape)
            self.assertIs(sim.field("fluid_velocity_x", out=out), out)
            self.assertTrue(np.array_equal(out, ux))
            solid = np.zeros(sim.shape)
            solid[4, 0, 3] = 1  # cell (3, 0, 4)
            sim.set_field("solid", solid)
            self.assertEqual(sim.field("solid").ravel()[3 + 12 * (0 + 8 * 4)], 1.0)
            with self.assertRaises(lpm.LpmError) as caught:
                sim.add_particles(np.array([0.35]), np.array([0.05]), np.zeros(1), np.zeros(1),
                                  z=np.array([0.45]), vz=np.zeros(1))
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_OUTSIDE_LATTICE)
            before = bytes(sim.field("fluid_velocity_x"))
            for call in (lambda: sim.set_fluid_velocity(np.zeros((12, 8, 5)), uy, uz),
                         lambda: sim.set_fluid_velocity(ux, uy, np.zeros((8, 12))),
                         lambda: sim.set_field("fluid_velocity_z", np.zeros((1, 5, 8, 12))),
                         lambda: sim.field("count", out=np.zeros((12, 8, 5)))):
                with self.assertRaises(lpm.LpmError) as caught:
                    call()
                self.assertEqual(caught.exception.status, lpm.Status.ERROR_SIZE_MISMATCH)
                self.assertIn("(nz, ny, nx) = (5, 8, 12)", caught.exception.message)
            self.assertEqual(bytes(sim.field("fluid_velocity_x")), before)
            flat = np.zeros(sim.ncells)
            self.assertIs(sim.field("fluid_velocity_z", out=flat), flat)
            self.assertTrue(np.array_equal(flat, uz.ravel()))


class LoaderTest(unittest.TestCase):
    """How the package finds liblpm.so.0 (each case in a fresh interpreter, in a copy of the package
    with its own lpm/_install.py, as `cmake --install` writes it)."""

    def run_copy(self, install_py, environment):
        with tempfile.TemporaryDirectory() as work:
            package = os.path.join(work, "lpm")
            os.mkdir(package)
            shutil.copy(lpm.__file__, os.path.join(package, "__init__.py"))
            with open(os.path.join(package, "_install.py"), "w") as out:
                out.write(install_py(package) if callable(install_py) else install_py)
            env = {k: v for k, v in os.environ.items() if k not in ("LPM_LIBRARY", "LD_LIBRARY_PATH", "PYTHONPATH")}
            env.update(environment, PYTHONDONTWRITEBYTECODE="1")
            return subprocess.run([sys.executable, "-c", "import lpm; print(lpm.version())"], cwd=work,
                                  env=env, capture_output=True, text=True)

    def test_beside_the_package(self):
        # ctest's LPM_LIBRARY is the library just built; liblpm.so.0 lies beside it
        directory = os.path.dirname(os.path.abspath(os.environ["LPM_LIBRARY"]))
        if not os.path.exists(os.path.join(directory, "liblpm.so.0")):
            self.skipTest("no liblpm.so.0 in %s" % directory)
        result = self.run_copy(lambda package: "LIBRARY_DIR = %r\nRELATIVE_TO_PACKAGE = True\n"
                               % os.path.relpath(directory, package), {})
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(result.stdout.strip(), lpm.version())

    def test_failure_names_every_path_and_LPM_LIBRARY(self):
        result = self.run_copy("LIBRARY_DIR = '../nowhere'\nRELATIVE_TO_PACKAGE = True\n", {})
        if result.returncode == 0:
            self.skipTest("a liblpm.so.0 is installed where the loader finds it")
        self.assertIn("OSError", result.stderr)
        self.assertRegex(result.stderr, r"/nowhere/liblpm\.so\.0: ")  # resolved against the package
        self.assertIn("liblpm.so.0 (the loader's search path)", result.stderr)
        self.assertIn("LPM_LIBRARY", result.stderr)

    def test_LPM_LIBRARY_overrides(self):
        result = self.run_copy("LIBRARY_DIR = %r\nRELATIVE_TO_PACKAGE = False\n" % os.path.dirname(
            os.path.realpath(os.environ["LPM_LIBRARY"])), {"LPM_LIBRARY": "/nonexistent/liblpm.so"})
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("LPM_LIBRARY=/nonexistent/liblpm.so", result.stderr)


class DistributedOptionsTest(unittest.TestCase):
    """comm= and box= where they need no MPI (the MPI runs: mpi_simulation.py, ctest python_mpi_np2)."""

    def test_serial_box_is_the_whole_lattice(self):
        with lpm.Scene(BASE) as scene, lpm.Simulation(scene) as sim:
            self.assertEqual(sim.box, ((0, 0), (12, 8)))
            self.assertEqual(sim.slices, (slice(0, 8), slice(0, 12)))
        with lpm.Scene(BASE_3D) as scene, lpm.Simulation(scene) as sim:
            self.assertEqual(sim.box, ((0, 0, 0), (12, 8, 5)))
            self.assertEqual(sim.slices, (slice(0, 5), slice(0, 8), slice(0, 12)))

    def test_box_needs_comm(self):
        with lpm.Scene(BASE) as scene:
            with self.assertRaisesRegex(TypeError, "needs comm="):
                lpm.Simulation(scene, box=((0, 0), (12, 8)))
            with lpm.Simulation(scene) as sim:
                data = sim.save()
        with self.assertRaisesRegex(TypeError, "needs comm="):
            lpm.Simulation.load(data, box=((0, 0), (12, 8)))

    def test_comm_without_the_mpi_library(self):
        code = ("import lpm\n"
                "class Comm:\n"
                "    def py2f(self):\n"
                "        return 0\n"
                "lpm.Simulation(lpm.Scene(%r), comm=Comm())\n" % (BASE,))
        env = dict(os.environ, LPM_MPI_LIBRARY="/nonexistent/liblpm_mpi.so.0", PYTHONDONTWRITEBYTECODE="1")
        result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("OSError: lpm: comm= needs lumped's MPI library liblpm_mpi.so.0", result.stderr)
        self.assertIn("/nonexistent/liblpm_mpi.so.0: ", result.stderr)
        self.assertIn("Set LPM_MPI_LIBRARY", result.stderr)


if __name__ == "__main__":
    unittest.main()

"""lpm.parameters(): the library's own list of scene parameters, and the hint for a near miss."""
import unittest

import lpm

BASE = {"lattice.nx": 12, "lattice.ny": 8, "lattice.dx": 0.1, "lattice.dy": 0.1, "time.dt": 0.05,
        "particle.diameter": 1e-3, "particle.density": 2500}


class ParametersTest(unittest.TestCase):
    def test_list(self):
        listed = lpm.parameters()
        names = [p.name for p in listed]
        self.assertEqual(names[0], "lattice.nx")
        self.assertEqual(len(names), len(set(names)))
        self.assertTrue(set(BASE) <= set(names))
        by_name = {p.name: p for p in listed}
        self.assertEqual(by_name["gravity"], lpm.Parameter("gravity", "choice", "off", ("off", "on"), "",
                                                           "gravity and buoyancy"))
        self.assertEqual(by_name["time.dt"], lpm.Parameter("time.dt", "real", "", (), "> 0", "time step, s"))
        self.assertEqual(by_name["collision.max_packing"].range, "(0, 1]")
        self.assertEqual(by_name["lattice.nx"].kind, "integer")
        self.assertEqual(by_name["boundary.xlo"].choices, ("open", "wall", "periodic"))

    def test_defaults_are_what_a_new_scene_reads(self):
        with lpm.Scene() as scene:
            for p in lpm.parameters():
                self.assertIn(p.kind, ("real", "integer", "choice"))
                self.assertTrue(p.description)
                # Scene.get gives numbers for numeric parameters, None where there is no default;
                # parameters() gives the default as the library's text
                if p.default == "":
                    expected = None
                elif p.kind == "integer":
                    expected = int(float(p.default))
                elif p.kind == "real":
                    expected = float(p.default)
                else:
                    expected = p.default
                self.assertEqual(scene.get(p.name), expected, p.name)
                if p.kind == "choice":
                    self.assertEqual(p.choices[0], p.default)
                    self.assertEqual(p.range, "")
                    for choice in p.choices:
                        scene.set(p.name, choice)
                else:
                    self.assertEqual(p.choices, ())
                    self.assertTrue(p.range)

    def test_a_near_miss_names_the_parameter(self):
        with lpm.Scene(BASE) as scene:
            with self.assertRaises(lpm.LpmError) as caught:
                scene.set("lattice.nxx", 3)
            self.assertEqual(caught.exception.status, lpm.Status.ERROR_UNKNOWN_NAME)
            self.assertIn("(did you mean 'lattice.nx'?)", caught.exception.message)
            with lpm.Simulation(scene) as sim:
                with self.assertRaises(lpm.LpmError) as caught:
                    sim.field("velocty_x")
                self.assertIn("(did you mean 'velocity_x'?)", caught.exception.message)


if __name__ == "__main__":
    unittest.main()

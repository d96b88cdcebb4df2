"""A Python host with its own fluid: the rotating-flow scene of examples/rotating_flow.c.

3000 particles with Stokes drag and collisions in a walled box, stepped 100 times through a
rotating flow whose rate changes every step. Writes the count and velocity_x fields after the last
step to OUTPUT_FILE as raw doubles (the same as rotating_flow and rotating_flow_f).
Usage: python3 rotating_flow.py OUTPUT_FILE   (LPM_LIBRARY=path/to/liblpm.so if not installed)
"""
import math

NX, NY, PARTICLES, STEPS = 40, 30, 3000, 100
DX, XC, YC = 0.05, 1.0, 0.75


def frac(a):
    return a - math.floor(a)


def main(path):
    import lpm  # here, so that --help works without the library

    scene = lpm.Scene({"lattice.nx": NX, "lattice.ny": NY, "lattice.dx": DX, "lattice.dy": DX, "time.dt": 0.02,
                       "particle.diameter": 1e-3, "particle.density": 2500, "drag": "stokes", "collisions": "on",
                       "boundary.xlo": "wall", "boundary.xhi": "wall", "boundary.ylo": "wall",
                       "boundary.yhi": "wall"})
    with scene, lpm.Simulation(scene) as sim:
        x = [0.2 + 1.6 * frac(p * 0.6180339887498949) for p in range(PARTICLES)]
        y = [0.2 + 1.1 * frac(p * 0.7548776662466927) for p in range(PARTICLES)]
        vx = [0.3 * (frac(p * 0.5698402909980532) - 0.5) for p in range(PARTICLES)]
        vy = [0.3 * (frac(p * 0.3819660112501051) - 0.5) for p in range(PARTICLES)]
        sim.add_particles(x, y, vx, vy)
        for step in range(STEPS):
            omega = 2.0 * (1.0 + 0.5 * step / STEPS)
            u = [-omega * ((j + 0.5) * DX - YC) for j in range(NY) for i in range(NX)]
            w = [omega * ((i + 0.5) * DX - XC) for j in range(NY) for i in range(NX)]
            sim.set_fluid_velocity(u, w)
            sim.step()
        with open(path, "wb") as out:
            out.write(bytes(sim.field("count")))
            out.write(bytes(sim.field("velocity_x")))
        print("rotating_flow (Python): %d steps, %.6f particles in the box" % (STEPS, sim.get("particles")))


if __name__ == "__main__":
    import example_host  # beside this file

    example_host.run(__doc__, main)

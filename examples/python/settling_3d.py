"""A 3-D Python host: the settling scene of examples/settling_3d.c.

4000 particles settling from rest through a steady ABC flow in a 16^3 box, periodic in x and y,
a wall below and open above, with Schiller-Naumann drag and gravity, 160 steps. Writes the count
and velocity_z fields after the last step to OUTPUT_FILE as raw doubles (the same as
settling_3d --fields and settling_3d_f).
Usage: python3 settling_3d.py OUTPUT_FILE   (LPM_LIBRARY=path/to/liblpm.so if not installed)
"""
import math

N, PARTICLES, STEPS = 16, 4000, 160
SIDE, DT, AMPLITUDE, WAVENUMBER = 1.0, 0.05, 0.05, 6.283185307179586  # 2 pi / SIDE


def frac(a):
    return a - math.floor(a)


def abc_flow():
    """The ABC flow at the cell centres, flat (x fastest), from the C host's tables along one axis."""
    h = SIDE / N
    s = [math.sin(WAVENUMBER * ((i + 0.5) * h)) for i in range(N)]
    c = [math.cos(WAVENUMBER * ((i + 0.5) * h)) for i in range(N)]
    cells = [(i, j, k) for k in range(N) for j in range(N) for i in range(N)]
    ux = [AMPLITUDE * s[k] + AMPLITUDE * c[j] for i, j, k in cells]
    uy = [AMPLITUDE * s[i] + AMPLITUDE * c[k] for i, j, k in cells]
    uz = [AMPLITUDE * s[j] + AMPLITUDE * c[i] for i, j, k in cells]
    return ux, uy, uz


def main(path):
    import lpm  # here, so that --help works without the library

    h = SIDE / N
    scene = lpm.Scene({"lattice.nx": N, "lattice.ny": N, "lattice.nz": N, "lattice.dx": h, "lattice.dy": h,
                       "lattice.dz": h, "time.dt": DT, "particle.diameter": 5e-4, "particle.density": 2500,
                       "drag": "schiller-naumann", "gravity": "on", "boundary.xlo": "periodic",
                       "boundary.xhi": "periodic", "boundary.ylo": "periodic", "boundary.yhi": "periodic",
                       "boundary.zlo": "wall", "boundary.zhi": "open", "boundary.restitution": 0.2})
    with scene, lpm.Simulation(scene) as sim:
        sim.set_fluid_velocity(*abc_flow())
        x = [SIDE * frac(p * 0.6180339887498949) for p in range(PARTICLES)]
        y = [SIDE * frac(p * 0.7548776662466927) for p in range(PARTICLES)]
        z = [SIDE * (0.5 + 0.45 * frac(p * 0.5698402909980532)) for p in range(PARTICLES)]
        rest = [0.0] * PARTICLES
        sim.add_particles(x, y, rest, rest, z=z, vz=rest)
        sim.step(STEPS)
        with open(path, "wb") as out:
            out.write(bytes(sim.field("count")))
            out.write(bytes(sim.field("velocity_z")))
        print("settling_3d (Python): %d steps; %.3f particles in the box, %.3f out through the top"
              % (STEPS, sim.get("particles"), sim.get("particles_out_zhi")))


if __name__ == "__main__":
    import example_host  # beside this file

    example_host.run(__doc__, main)

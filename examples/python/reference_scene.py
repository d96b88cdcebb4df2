# %% [markdown]
# # The paper's hindered-settling experiment from Python
#
# docs/model.md §7: 28 900 particles in [1, 2]^2 on 151 x 151 cells over 5 m, one step with
# collisions; in every cell where a collision occurred, C_D/C'_D = 1 + |W_c|/|W|, averaged over
# 15 classes of volume fraction and fitted to log(C_D/C'_D) = log C - n log eps_3D.
# This is the same experiment as examples/hindered/experiment.c (same random numbers), so the
# same seed gives the same n. Run: `python3 reference_scene.py [--seed S] [--realisations R]
# [--plot FILE.png]` (with LPM_LIBRARY=path/to/liblpm.so if the library is not installed).

# %%
import argparse
import math

import lpm

CELLS, PARTICLES, CLASSES = 151, 28900, 15
MASK = (1 << 64) - 1


def splitmix64(state):
    """The example's generator: returns (new state, uniform number in [0, 1))."""
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    z ^= z >> 31
    return state, (z >> 11) * 2.0 ** -53


# %% The scene
def scene(e=0.8, beta=0.1, mu=0.1, radial="g0_a"):
    return lpm.Scene({
        "lattice.nx": CELLS, "lattice.ny": CELLS, "lattice.dx": 5.0 / CELLS, "lattice.dy": 5.0 / CELLS,
        "time.dt": 1.0, "particle.diameter": 0.004, "particle.density": 2630, "drag.tau": 2.34,
        "collision.max_packing": 0.64, "collision.restitution": e, "collision.tangential_restitution": beta,
        "collision.friction": mu, "drag": "stokes", "integrator": "euler", "drag.basis": "lump",
        "gravity": "off", "collisions": "on", "collision.radial": radial})


# %% One realisation
def realisation(the_scene, seed):
    x, y, vx, vy = [], [], [], []
    state = seed
    for _ in range(PARTICLES):
        state, a = splitmix64(state)
        state, b = splitmix64(state)
        state, c = splitmix64(state)
        psi = (2.0 * c - 1.0) * math.pi / 3.0
        x.append(1.0 + a)
        y.append(1.0 + b)
        vx.append(0.1 * math.cos(psi))
        vy.append(0.1 * math.sin(psi))
    with lpm.Simulation(the_scene) as sim:
        sim.add_particles(x, y, vx, vy)
        phi = list(sim.field("volume_fraction").ravel()) if lpm.HAVE_NUMPY else list(sim.field("volume_fraction"))
        sim.step(1)
        fields = [sim.field(name) for name in ("collision_count", "collision_work", "drag_work")]
        colliding, wc, w = (list(f.ravel()) if lpm.HAVE_NUMPY else list(f) for f in fields)
    cells = [c for c in range(CELLS * CELLS) if colliding[c] > 0 and w[c] != 0]
    lo, hi = min(phi[c] for c in cells), max(phi[c] for c in cells)
    width = (hi - lo) / CLASSES
    sums, members = [0.0] * CLASSES, [0] * CLASSES
    for c in cells:
        k = min(int((phi[c] - lo) / width), CLASSES - 1) if width > 0 else 0
        sums[k] += 1.0 + abs(wc[c]) / abs(w[c])
        members[k] += 1
    points = [(math.log(1.0 - (2.0 / 3.0) * (lo + (k + 0.5) * width)), math.log(sums[k] / members[k]))
              for k in range(CLASSES) if members[k]]
    n = len(points)
    mx = sum(p[0] for p in points) / n
    my = sum(p[1] for p in points) / n
    sxx = sum((p[0] - mx) ** 2 for p in points)
    syy = sum((p[1] - my) ** 2 for p in points)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in points)
    slope = sxy / sxx
    return {"n": -slope, "C": math.exp(my - slope * mx), "r": sxy / math.sqrt(sxx * syy), "points": points}


# %% Run, report and plot
def main():
    parser = argparse.ArgumentParser(
        description="The paper's hindered-settling experiment (the one of examples/hindered/experiment.c, the same "
                    "random numbers): prints the fitted n of the first realisation and the mean over all of them. "
                    "Writes no file unless --plot is given.")
    parser.add_argument("--seed", type=int, default=1, help="seed of the first realisation (default 1)")
    parser.add_argument("--realisations", type=int, default=5, help="how many, seeds S, S+1, ... (default 5)")
    parser.add_argument("--plot", default=None, help="PNG file for the plot (needs matplotlib)")
    parser.add_argument("--list-parameters", action="store_true",
                        help="list every scene parameter the library knows, then exit")
    args = parser.parse_args()
    if args.list_parameters:
        lpm.print_parameters()
        return
    with scene() as the_scene:
        results = [realisation(the_scene, args.seed + i) for i in range(args.realisations)]
    ns = [r["n"] for r in results]
    mean = sum(ns) / len(ns)
    sd = math.sqrt(sum((v - mean) ** 2 for v in ns) / (len(ns) - 1)) if len(ns) > 1 else 0.0
    print("seed %d: n = %.17g" % (args.seed, results[0]["n"]))
    print("%d realisations: n = %.4f +- %.4f, C = %.4f, r = %.4f" % (len(ns), mean, sd, results[0]["C"], results[0]["r"]))
    if args.plot:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed (apt-get install python3-matplotlib): no plot")
            return
        for r in results:
            plt.plot([p[0] for p in r["points"]], [p[1] for p in r["points"]], "o", ms=3, color="#6090c0")
        xs = [p[0] for p in results[0]["points"]]
        c = math.exp(sum(math.log(r["C"]) for r in results) / len(results))
        plt.plot(xs, [math.log(c) - mean * v for v in xs], "-", color="#c03020", label="n = %.3f" % mean)
        plt.xlabel("log eps_3D")
        plt.ylabel("log(C_D / C'_D)")
        plt.legend()
        plt.savefig(args.plot, dpi=100)
        print("plot:", args.plot)


if __name__ == "__main__":
    main()

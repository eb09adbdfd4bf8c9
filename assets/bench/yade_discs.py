# YADE script of `crumble bench pile --yade` (src/cli/bench/yade.rs): N discs (spheres held in
# the xy plane) settled under gravity in a box, then STEPS steps timed on one thread each time
# a line `time` arrives on stdin, so that Crumble can take turns with it (its own rounds run
# while YADE waits, idle, for the next line); any other line ends it.
# Run as `yade -j1 -n -x yade_discs.py N STEPS`; prints a line starting CRUMBLE-YADE-SETTLED,
# then one starting CRUMBLE-YADE-ROUND per round.
import time, sys
from yade import pack, utils
n = int(sys.argv[1]); steps = int(sys.argv[2])
O.materials.append(FrictMat(young=1e8, poisson=0.3, frictionAngle=0.5, density=2650))
width = (n ** 0.5) * 0.019 * 1.2
sp = pack.SpherePack()
sp.makeCloud((0, 0, 0), (width, 2.5 * width, 0), rMean=0.0095, rRelFuzz=0.15, num=n, seed=1)
sp.toSimulation()
for b in O.bodies:
    b.state.blockedDOFs = 'zXY'
O.bodies.append(utils.wall(0, axis=1, sense=1))
O.bodies.append(utils.wall(0, axis=0, sense=1))
O.bodies.append(utils.wall(width, axis=0, sense=-1))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(gravity=(0, -9.81, 0), damping=0.3),
]
O.dt = 0.5 * PWaveTimeStep()
real_contacts = lambda: sum(1 for i in O.interactions if i.isReal)
for _ in range(400):
    O.run(1000, True)
    if real_contacts() > n and unbalancedForce() < 0.02:
        break
contacts = real_contacts()
print("CRUMBLE-YADE-SETTLED bodies=%d steps=%d settle_steps=%d contacts=%d" % (len(O.bodies) - 3, steps, O.iter, contacts), flush=True)
while sys.stdin.readline().strip() == "time":
    start = time.time()
    O.run(steps, True)
    print("CRUMBLE-YADE-ROUND us_per_step=%.3f" % ((time.time() - start) / steps * 1e6), flush=True)
